#pragma once
// The store's plain values (store/store.hpp uses them, store/values.cpp names them): run and
// campaign states, what a campaign, a run, a claim, a checkpoint, a provenance record, a
// refinement decision, a machine calibration and an archive are, the store's options.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>
#include "engine/parameters.hpp"
#include "engine/results.hpp"
#include "engine/schema/run_statuses.hpp"
#include "sched/planner.hpp"
#include "store/errors.hpp"

namespace granular::store {

// The life of a run in the store: its names, meanings and kinds are the rows of the run status
// table (engine/schema/run_statuses.hpp). Terminal: converged, unconverged, unstable,
// overlap_bound (a physical validity bound, statistics kept, not retried), failed, cancelled.
using RunState = engine::schema::RunState;
const char* to_string(RunState state);
RunState run_state_from_string(std::string_view text);  // throws StoreError on an unknown name
bool is_terminal(RunState state);
// The store state of a finished run's engine status; std::invalid_argument for a running one.
RunState state_of(engine::RunStatus status);

enum class CampaignStatus { active, cancelled, done };
const char* to_string(CampaignStatus status);

// Counts of a campaign's runs by state, in the words the CLI, the API and the dashboard all use:
// finished = ended in a final status of its own (converged + unconverged + overlap_bound +
// failed); converged = finished within rel_tol; failed = unstable + failed; overlap_bound on its
// own (finished at the validity bound, not a failure); cancelled = never to run. total =
// pending + running + finished + cancelled. ("done" is only a campaign status: nothing left to
// run.)
struct CampaignProgress {
  int total = 0, pending = 0, running = 0, converged = 0, unconverged = 0, failed = 0, cancelled = 0;
  int overlap_bound = 0;
  int finished() const { return converged + unconverged + overlap_bound + failed; }
};

struct Campaign {
  std::int64_t id = 0;
  std::string name;
  std::string definition;  // the sweep text exactly as given to create_campaign
  CampaignStatus status = CampaignStatus::active;
  std::int64_t created_ms = 0, updated_ms = 0;
  CampaignProgress progress;
  // Change counters, kept by triggers (schema version 5): `revision` grows on any change a
  // campaign page shows (a run's row or statistics, the campaign's status); `results_revision`
  // only on what the analysis reads (statistics, Γ̇ histograms, run states, the set of runs).
  std::int64_t revision = 0, results_revision = 0;
  // The thread CPU seconds its runs measured (RunRecord::cpu_seconds), over the runs that have one.
  double cpu_seconds = 0;
  int cpu_measured_runs = 0;
};

struct CampaignCreated {
  std::int64_t id = 0;
  int runs = 0;         // distinct runs linked to the campaign (duplicates in the list count once)
  int new_runs = 0;     // runs that did not exist in the store before
  bool resumed = false; // the campaign existed with the same name and definition
};

// One run as stored. `parameters.convergence.max_strain` is the run's current max_strain (it
// only grows: extend, or a campaign asking for more).
struct RunRecord {
  std::string run_id;
  engine::RunParameters parameters;
  RunState state = RunState::pending;
  int attempts = 0;                        // how many times the run was claimed
  std::string message;                     // why it ended, failed or was reset
  std::string worker;                      // who holds or last held it
  std::int64_t lease_id = 0;               // grows by one per claim (see LeaseRef)
  std::optional<std::int64_t> lease_expires_ms;  // none: a local run (never expires)
  std::int64_t created_ms = 0, updated_ms = 0;
  std::optional<std::int64_t> started_ms, finished_ms;
  double strain = 0;                       // latest known: checkpoint or result
  // The strain of its checkpoint, where it goes on from when claimed (none: it has none, and a
  // pending run starts from the beginning).
  std::optional<double> checkpoint_strain;
  int priority = 0;                        // higher first in the claim order
  double cost = 0;                         // its scheduling cost (StoreOptions::run_cost)
  // The running run's latest estimate of μ and its error (report_progress); NaN before one.
  double live_mu = std::numeric_limits<double>::quiet_NaN();
  double live_mu_err = std::numeric_limits<double>::quiet_NaN();
  // Warm start along I: the run whose sheared end state this one starts from ("" for a cold start).
  std::string warm_start_from;
  // The thread CPU seconds its simulation used, over every claim (checkpoints and the result add
  // theirs: a claim's work after its last checkpoint that ends without a result is not counted);
  // none: not measured (an older build or worker).
  std::optional<double> cpu_seconds;
  // The statistics of the latest result, without series and gamma_pdf (load_results has them).
  // Kept when an unconverged run is extended, until the new result replaces them.
  std::optional<engine::RunResults> statistics;
};

// A campaign's change counters alone (see Campaign): a cheap look-up, without the progress
// counts, for answering "unchanged" (HTTP 304) without reading the runs.
struct CampaignRevisions {
  std::int64_t id = 0;
  std::int64_t revision = 0, results_revision = 0;
};

struct CampaignAnalysisInputs {
  std::int64_t results_revision = 0;
  std::vector<RunRecord> runs;
  std::map<std::string, engine::GammaHistogram> gamma_pdfs;
};

// The handle a claim gives out. Every later write about the run (checkpoint, result, failure,
// release, renew) carries it; a write whose lease_id is not the run's current one comes from a
// worker that lost the run (lease expired and re-claimed) and is refused.
struct LeaseRef {
  std::string run_id;
  std::int64_t lease_id = 0;
};

struct Checkpoint {
  double strain = 0;             // shear strain the state was taken at
  std::vector<std::byte> data;   // engine::Simulation::checkpoint()
  std::int64_t saved_ms = 0;
};

struct ClaimedRun {
  LeaseRef lease;
  engine::RunParameters parameters;
  std::optional<std::int64_t> lease_expires_ms;
  int attempts = 0;                       // including this claim
  std::optional<Checkpoint> checkpoint;   // continue from here if present
};

// The one scheduling order, sched::claim_order: the order claim_next_run takes ready runs in,
// for every claimer (local threads, remote workers), and the order `granular run`'s plan starts
// them in (runs_of_campaign with by_claim): higher priority first, then lower cost, then run_id.
enum class RunListing {
  by_point,  // by (S, I, μp), then run_id: tables and the dashboard
  by_claim,  // the claim order
};

struct ClaimRequest {
  std::string worker;                      // e.g. "local-1" or "node12:4711/2"
  // Lease length. Zero: a local run that never expires (reset_interrupted_runs at start-up
  // hands it out again after a crash). Positive: a remote worker that must renew in time.
  std::chrono::milliseconds lease{0};
  std::optional<std::int64_t> campaign;    // only this campaign's runs (`granular run`)
  // Only this run (`granular run` claims the run its plan scheduled: with several jobs, "the
  // next ready run" would race between its threads).
  std::optional<std::string> run_id = std::nullopt;
};

// A warm-started run's first state, handed over by its source when the source finishes.
struct StartState {
  std::string run_id;
  std::vector<std::byte> state;  // engine::Simulation::warm_start(...).checkpoint(), at strain 0
  std::string note;              // provenance note, e.g. "warm start from run 3f2a… (I 0.03 -> 0.01)"
  std::uint64_t seed = 0;
};

// A run waiting for its source's end state, and the max_strain its identity names for the source.
struct WarmStartDependent {
  std::string run_id;
  engine::RunParameters parameters;
  double source_max_strain = 0;
};

// What a write from a worker did. Anything but `stored` changed nothing.
enum class WriteOutcome {
  stored,
  duplicate,      // already stored (same or newer checkpoint, result already in): idempotent
  stale_lease,    // the lease is not the run's current one (the worker lost the run)
  run_finished,   // the run is terminal: a checkpoint/renew/release arrives too late
};
const char* to_string(WriteOutcome outcome);

// Cache key of a prepared packing: the engine's preparation text (engine/identity.hpp), i.e.
// every parameter the table (engine/schema/parameter_fields.hpp) marks `preparation`, so two
// runs share a packing exactly when the engine would accept it for both.
struct PackingKey {
  std::string preparation;
};
PackingKey packing_key(const engine::RunParameters& parameters);

// Where a run's numbers came from. One run may have several records (resumed on another host,
// with another build); they are kept in order.
struct Provenance {
  std::string code_version;    // git describe at build time (store/build_info.hpp)
  std::string compiler_flags;  // compiler, build type and the engine's flags
  std::string host;
  std::uint64_t seed = 0;
  std::string note;            // free text, e.g. "started from packing 3f2a…" or "resumed at 12.5"
  std::int64_t recorded_ms = 0;
};
// This build on this host: code version, compiler flags, host name; seed and note as given.
Provenance local_provenance(std::uint64_t seed, std::string note);

// A run a campaign's refinement adds (issue 25), and why: the target, the bracket and the
// predicted cost, in words (the provenance note).
struct RefinedRun {
  engine::RunParameters parameters;
  std::string why;
  // A warm start (README, "Warm start"): the run whose end state it starts from ("": cold) and
  // that run's max_strain; its id is then engine::warm_start_identity.
  std::string warm_start_from = "";
  double source_max_strain = 0;
  // More strain on a run the campaign has, not a new run: that run's id (`parameters` are then
  // not used) and the max_strain it goes on to.
  std::string continue_run_id = "";
  double max_strain = 0;
};
// The id a RefinedRun is stored under.
std::string refined_run_identity(const RefinedRun& run);
struct RefinedRunsAdded {
  int new_runs = 0;                  // of which did not exist in the store before
  std::vector<std::string> run_ids;  // linked to the campaign by this call, in the order given
};
// A refinement decision as recorded: the run it added and why.
struct RefinementRecord {
  std::string run_id;
  std::string why;
  std::int64_t recorded_ms = 0;
};

// The machine a rate probe measured (sweeps/rate_probe.hpp): a calibration holds for this host,
// this CPU and this engine only.
struct MachineIdentity {
  std::string host;
  std::string cpu_model;       // "model name" of /proc/cpuinfo
  std::string engine_version;  // engine::kEngineVersion
};
// One scene of a rate probe: particle-steps of the shear phase, the thread's CPU seconds and the
// wall seconds they took (wall/CPU > 1: the core was shared).
struct RateMeasurement {
  double mu_p = 0, S = 0, I = 0;
  int grains = 0;
  double particle_steps = 0, cpu_seconds = 0, wall_seconds = 0;
};
struct RateProbeRecord {
  MachineIdentity machine;
  std::int64_t measured_ms = 0;  // 0 when recording: now
  std::vector<RateMeasurement> measurements;
};
// What a machine's calibration is computed from, in a few numbers: a change of any says it may
// differ (a new probe, a run finished or finished again); Store::calibration_stamp.
struct CalibrationStamp {
  std::int64_t newest_probe_ms = 0;
  std::int64_t finished_runs = 0, last_finished_ms = 0;
  bool operator==(const CalibrationStamp&) const = default;
};
// What write_archive wrote.
struct ArchiveSummary {
  std::int64_t dropped_checkpoints = 0, dropped_packings = 0;
  std::int64_t dropped_series = 0;   // sample rows, when written without the series
  std::int64_t unfinished_runs = 0;  // pending or running: would start over from an archive
  std::int64_t kept_checkpoints = 0;  // resumable: the unfinished runs' checkpoints kept
  std::int64_t bytes = 0;            // the archive's size
};

// A finished run as the cost model's refinement reads it: what it did, how long its claim
// lasted (started_ms → finished_ms), the CPU time it measured and on which host (its first
// provenance record).
struct FinishedRunTiming {
  std::string run_id;
  engine::RunParameters parameters;
  RunState state = RunState::converged;
  double strain = 0;
  double measuring_start_strain = 0;  // NaN: it never measured
  std::uint64_t steps = 0, preparation_steps = 0;
  bool warm_started = false;
  std::int64_t started_ms = 0, finished_ms = 0;
  std::optional<double> cpu_seconds;    // RunRecord::cpu_seconds; none: not measured
  std::vector<std::int64_t> campaigns;  // the campaigns that hold it
};

struct SlurmJob {
  std::string job_id;           // as printed by sbatch (an array job id)
  int workers = 0;
  std::string state;            // the service's own view, e.g. "submitted", "running", "done"
  std::string detail;           // free text: partition, time limit, last squeue line
  std::int64_t submitted_ms = 0, updated_ms = 0;
};

struct StoreOptions {
  std::function<std::int64_t()> clock;  // Unix ms; empty: the system clock
  // A run's scheduling cost, the claim order's second key (lower first, after priority): the
  // caller's policy (sweeps::scheduling_cost), asked when a run is added or its max_strain
  // grows; the store only keeps the number. Empty: every run costs 0 (priority, then run id).
  std::function<double(const engine::RunParameters&)> run_cost;
  std::chrono::milliseconds busy_timeout{5000};
};

// The series kept per run: at most this many samples (see finish_run / append_series).
inline constexpr int kMaxSeriesSamples = 2000;

std::string iso8601_utc(std::int64_t unix_ms);  // "2026-12-15T02:13:04.250Z"

// The schema version this build writes (and the newest it can open).
int latest_schema_version();

}  // namespace granular::store
