#pragma once
// The project's persistence: campaigns, runs, statistics, series, checkpoints, packings,
// provenance, Slurm jobs and worker leases in one SQLite file. Nothing else talks SQL.
//
// Threads and connections
// - A Store is one SQLite connection. Use it from one thread at a time. SharedStore (below) is
//   a Store behind a mutex for callers that share the writer between threads.
// - The service is the only writer (one read-write Store). Readers (HTTP handlers) open their
//   own read-only Store with Store::open_read_only; the file is in WAL mode, so readers never
//   block the writer and the writer never blocks readers. busy_timeout (5 s) covers the rare
//   second writer (e.g. `granular campaigns` next to a running `granular run`).
// - Every logical write is one transaction (BEGIN IMMEDIATE ... COMMIT); on an exception it is
//   rolled back and the file is as before.
//
// Time: every timestamp is Unix time in milliseconds (UTC), from StoreOptions::clock (tests
// inject a fake clock to expire leases without sleeping); iso8601_utc() formats one.
//
// Doubles are stored bit-exactly (finite values, ±0, ±inf and NaN payloads): a RunResults read
// back equals the one written, bit for bit, except that the time series is decimated to at most
// kMaxSeriesSamples (see finish_run).
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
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
#include "store/values.hpp"

namespace granular::store {

// ---------------------------------------------------------------------------------------------
// The store.

class Store {
 public:
  // Opens or creates the file read-write: WAL, foreign keys, busy_timeout; creates the schema in
  // a new file and migrates an older one (each step in its own transaction). Throws
  // BadFileError for a file that is not a SQLite database, a SQLite database that is not a
  // granular one, or one written by a newer build.
  static Store open(const std::string& path, StoreOptions options = {});
  // A reader's connection: never writes, never migrates; refuses a file whose schema is not
  // latest_schema_version() (BadFileError; the writer migrates it on its next start).
  static Store open_read_only(const std::string& path, StoreOptions options = {});

  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;
  ~Store();

  const std::string& path() const;
  int schema_version() const;

  // --- campaigns -----------------------------------------------------------------------------

  // One transaction: the campaign row and its runs. A run whose run_identity already exists is
  // linked, not duplicated; if this campaign asks for a larger max_strain the run's max_strain is
  // raised and, if it was unconverged or cancelled, it becomes pending again. Same name and the
  // same definition text: resumes (returns the existing id, links any missing runs, reactivates
  // a cancelled campaign and its cancelled runs). Same name, different definition: ConflictError.
  // Pass a canonical definition text (e.g. the parsed sweep dumped again) if whitespace should
  // not matter. `priority` is given to new runs and raises that of existing ones.
  // `warm_start_sources`, if not empty, has one entry per run: the index in `runs` of the run it
  // warm-starts from (no cycles), or none; such a run's id is engine::warm_start_identity of its
  // source's, and claim_next_run holds it back until its source has handed it a starting state
  // (finish_run) or ended unstable (then it starts cold).
  // `on_other_definition` replace: the same name with a different definition resumes and the
  // stored definition becomes this one (in the same transaction; both change counters grow), for
  // a change the caller's policy allows (sweeps::submit_campaign: a refined campaign's budget).
  enum class OtherDefinition { conflict, replace };
  CampaignCreated create_campaign(
      const std::string& name, const std::string& definition,
      std::span<const engine::RunParameters> runs, int priority = 0,
      std::span<const std::optional<std::size_t>> warm_start_sources = {},
      OtherDefinition on_other_definition = OtherDefinition::conflict);

  std::optional<Campaign> find_campaign(std::int64_t id) const;
  // By exact name first; otherwise, if the text is a decimal number, by id.
  std::optional<Campaign> find_campaign(std::string_view id_or_name) const;
  std::vector<Campaign> list_campaigns() const;  // by id, each with progress

  // What each campaign action may do from each status, and which run states it moves, is the
  // table in store/transitions.hpp; an action it refuses throws TransitionError (a
  // ConflictError: HTTP 409) with the reason and changes nothing.
  //
  // Pending runs of the campaign that no other active campaign wants become cancelled; the
  // campaign becomes cancelled. Running runs finish (see run_wanted). Returns the runs
  // cancelled. NotFoundError for an unknown id; refused for a done or cancelled campaign.
  int cancel_campaign(std::int64_t id);
  // Raises max_strain to `max_strain` for the campaign's unconverged and pending runs whose
  // max_strain is lower and makes them pending (their checkpoints are kept, so they continue);
  // a running run keeps the max_strain its worker runs to. The campaign becomes active. Returns
  // the runs reopened or raised. NotFoundError for an unknown id; StoreError if
  // max_strain is not a positive finite number; refused for a cancelled campaign (its runs
  // would stay pending: resume it first).
  int extend_campaign(std::int64_t id, double max_strain);
  // Makes the campaign's unstable and failed runs pending again (retry only when asked). Runs at
  // the overlap bound stay: the same run would cross it again (it is the physics, not a fault).
  int retry_failed_runs(std::int64_t id);

  // --- runs ----------------------------------------------------------------------------------

  std::optional<RunRecord> find_run(const std::string& run_id) const;
  // The campaign's runs with parameters, state and statistics, by (S, I, μp) or in the claim
  // order (RunListing).
  std::vector<RunRecord> runs_of_campaign(std::int64_t campaign_id,
                                          RunListing listing = RunListing::by_point) const;
  std::vector<std::int64_t> campaigns_of_run(const std::string& run_id) const;
  // False once every campaign of the run is cancelled: a running run may stop early.
  bool run_wanted(const std::string& run_id) const;

  // By exact name first, otherwise by a decimal id, as find_campaign.
  std::optional<CampaignRevisions> find_campaign_revisions(std::string_view id_or_name) const;
  // What the campaign's analysis reads, from one snapshot, without any series: the runs as
  // runs_of_campaign gives them, the Γ̇ histograms of those that have one (by run id, one
  // query for the whole campaign) and the campaign's results_revision they correspond to.
  // NotFoundError for an unknown id.
  CampaignAnalysisInputs analysis_inputs_of_campaign(std::int64_t campaign_id) const;
  // The campaign's Γ̇ histograms by run id (runs without one are absent), in one query.
  std::map<std::string, engine::GammaHistogram> gamma_pdfs_of_campaign(std::int64_t campaign_id) const;

  // The full latest result: statistics, gamma_pdf and the (decimated) series.
  std::optional<engine::RunResults> load_results(const std::string& run_id) const;
  std::vector<engine::Sample> load_series(const std::string& run_id) const;

  // --- claiming and leases (local scheduler and remote workers alike) -------------------------

  // Atomically takes the next ready run in the claim order, as the one planner
  // (sched/planner.hpp) chooses it from the store's candidates (claim_candidates, within the
  // request's campaign and run): wanted by an active campaign; pending, or running with an
  // expired lease (its worker vanished); a warm start once its source handed it over or ended
  // unstable. Choice and take are one transaction. It becomes running for request.worker with a
  // new lease_id and attempts + 1; the latest checkpoint comes with it. None if nothing is ready.
  std::optional<ClaimedRun> claim_next_run(const ClaimRequest& request);
  // The planner's snapshot: every pending or running run (of `campaign`, if given) with what the
  // readiness rule and the claim order read. What a claim chooses from; a policy that adds runs
  // (issue 25) reads it too.
  std::vector<sched::Candidate> claim_candidates(std::optional<std::int64_t> campaign = std::nullopt) const;
  // Local service start-up: runs left `running` without a lease expiry (local runs of a process
  // that died) become pending again; remote leases are left to expire. Returns how many.
  int reset_interrupted_runs();
  // Extends the lease to now + duration (zero: never expires).
  WriteOutcome renew_lease(const LeaseRef& lease, std::chrono::milliseconds duration);
  // Live progress between checkpoints (for the dashboard): the run's strain, if larger, and its
  // current estimate of μ (NaN: none yet). One row update; duplicate if the strain did not grow.
  WriteOutcome report_progress(const LeaseRef& lease, double strain, double mu, double mu_err);
  // Gives the run back (worker stopping, or the run no longer wanted): pending again with its
  // checkpoint kept, or cancelled if no active campaign wants it any more.
  WriteOutcome release_run(const LeaseRef& lease);

  // Replaces the run's checkpoint (one per run) and records its strain. A checkpoint at a
  // strain not above the stored one is a duplicate (sent twice or out of order) and ignored.
  // `cpu_seconds`: the thread CPU seconds the holder's simulation used since its previous
  // recorded write, added to the run's (RunRecord::cpu_seconds) when stored; 0: not measured.
  WriteOutcome save_checkpoint(const LeaseRef& lease, double strain,
                               std::span<const std::byte> data, double cpu_seconds = 0);
  std::optional<Checkpoint> load_checkpoint(const std::string& run_id) const;
  // Drops the run's checkpoint (it failed to restore): the run starts over from its packing.
  WriteOutcome discard_checkpoint(const LeaseRef& lease);

  // Appends live samples for the run page; `first_index` is the index of samples[0] in the run's
  // series (RunResults::series), so a batch sent twice is stored once. The stored series keeps
  // every stride-th sample; when it would exceed kMaxSeriesSamples the stride doubles and every
  // other stored sample is dropped.
  WriteOutcome append_series(const LeaseRef& lease, std::uint64_t first_index,
                             std::span<const engine::Sample> samples);

  // One transaction: state from results.status (converged/unconverged/unstable; `running` is
  // refused with std::invalid_argument), message, strain, statistics, gamma_pdf
  // (edges.size() == density.size() + 1, or both empty) and the series, decimated with the same
  // rule as append_series to at most kMaxSeriesSamples. Campaigns whose runs are then all
  // terminal become done. A result sent twice is a duplicate. `start_states`: the starting
  // states this run's end state gives the runs that warm-start from it
  // (sweeps/warm_start_handover.hpp), each stored in the same transaction as that run's first
  // checkpoint (only for a pending run without one) with a provenance record. `cpu_seconds` as
  // save_checkpoint's (a duplicate adds nothing).
  WriteOutcome finish_run(const LeaseRef& lease, const engine::RunResults& results,
                          std::span<const StartState> start_states = {}, double cpu_seconds = 0);
  // The runs that warm-start from `source_run_id` and still wait for a starting state: pending,
  // without a checkpoint.
  std::vector<WarmStartDependent> warm_start_dependents(const std::string& source_run_id) const;
  // The sources (run ids) of the campaign's waiting warm starts that have finished (converged or
  // unconverged): their end states are their checkpoints (every finished run keeps its last state).
  std::vector<std::string> finished_warm_start_sources(std::int64_t campaign_id) const;
  // The same hand-over as finish_run's, for sources that finished before their dependents
  // existed (a line head shared with an earlier campaign). One transaction.
  void save_start_states(std::span<const StartState> start_states);
  // The run failed outside the physics (exception, lost checkpoint...): state failed + message.
  WriteOutcome fail_run(const LeaseRef& lease, const std::string& message);

  // --- refinement (issue 25) -----------------------------------------------------------------

  // One transaction: each run (a cold start, its id engine::run_identity, or a warm start from a
  // run of the store, its id engine::warm_start_identity: refined_run_identity) created if new
  // and linked to the campaign, with a provenance record of why; the campaign becomes active.
  // A warm start waits for its source's end state (hand_over_finished_sources gives it). A run
  // already in the campaign changes nothing, so a decision replayed from the same state adds
  // nothing twice. Refused (TransitionError) for a cancelled campaign, as extend is.
  RefinedRunsAdded add_refined_runs(std::int64_t campaign_id, std::span<const RefinedRun> runs, int priority = 0);
  // The active and done campaigns (not cancelled) whose definition contains `text` (e.g. the
  // key of a section), with their name, definition and change counters but without the progress
  // counts: a cheap poll (no join over the runs) for an idle claimer looking for a campaign to
  // refine (a column of it may be decided while another's runs go on).
  struct RefinableCampaign {
    std::int64_t id = 0;
    std::string name, definition;
    std::int64_t results_revision = 0;
  };
  std::vector<RefinableCampaign> refinable_campaigns_mentioning(std::string_view text) const;
  // The campaign's runs that have a checkpoint (for a finished run: its end state), by id; the
  // blobs are not read.
  std::vector<std::string> campaign_runs_with_checkpoint(std::int64_t campaign_id) const;
  // The campaign's refinement decisions, oldest first.
  std::vector<RefinementRecord> refinements_of_campaign(std::int64_t campaign_id) const;

  // --- prepared packings ----------------------------------------------------------------------

  std::optional<std::vector<std::byte>> load_packing(const PackingKey& key) const;
  // Keeps the first packing stored for a key (they are deterministic); returns whether stored.
  bool save_packing(const PackingKey& key, std::span<const std::byte> data);

  // --- provenance ------------------------------------------------------------------------------

  void add_provenance(const std::string& run_id, const Provenance& provenance);
  std::vector<Provenance> provenance_of(const std::string& run_id) const;  // oldest first

  // --- archives (store/archive.cpp) -----------------------------------------------------------

  // Writes a copy of the store to `path` (a new file) without the runs' end states and the
  // prepared packings: the campaigns, runs, statistics, series, p.d.f.s and provenance, for
  // reading and serving (campaigns, export, serve --jobs 0), e.g. to commit a campaign's results.
  // Extend, warm starts and resume need what it leaves out. Without `with_series` the runs'
  // sample series (their time plots; most of what is left) are left out too. With `resumable`
  // the unfinished runs' checkpoints and the prepared packings stay: on another machine the
  // campaign resumes where it stopped. A finished run's end state stays only while a pending
  // run is still to warm-start from it; the others, most of the bytes, are left out (an
  // extension or more strain on such a run starts over).
  ArchiveSummary write_archive(const std::string& path, bool with_series = true, bool resumable = false) const;

  // --- machine calibrations of the cost model (store/calibrations.cpp) -----------------------

  void record_rate_probe(const RateProbeRecord& probe);
  // The newest probe of exactly this machine (host, CPU model, engine version), if any.
  std::optional<RateProbeRecord> latest_rate_probe(const MachineIdentity& machine) const;
  // Runs of this engine version that ended with statistics (converged, unconverged,
  // overlap_bound), claimed once (a resumed run's clock spans its interruption), on `host`.
  std::vector<FinishedRunTiming> finished_run_timings(const std::string& engine_version,
                                                      const std::string& host) const;
  // The machine's newest probe time, and how many runs ended with statistics and when the last
  // did: three cheap counts that change whenever the two reads above may give something new.
  CalibrationStamp calibration_stamp(const MachineIdentity& machine) const;

  // --- Slurm jobs started by the service ------------------------------------------------------

  // Inserts or replaces the job (submitted_ms/updated_ms default to now when 0).
  void record_slurm_job(const SlurmJob& job);
  // One transaction for a whole squeue poll: (job_id, state) pairs; unknown ids are ignored.
  void update_slurm_job_states(std::span<const std::pair<std::string, std::string>> states);
  std::vector<SlurmJob> list_slurm_jobs() const;  // newest first

 private:
  struct Impl;
  explicit Store(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// A Store shared between threads: every call runs under one mutex.
//   SharedStore shared(Store::open(path));
//   auto claimed = shared.with([&](Store& s) { return s.claim_next_run(request); });
class SharedStore {
 public:
  explicit SharedStore(Store store) : store_(std::move(store)) {}
  template <class Function>
  decltype(auto) with(Function&& function) {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::forward<Function>(function)(store_);
  }

 private:
  std::mutex mutex_;
  Store store_;
};

}  // namespace granular::store
