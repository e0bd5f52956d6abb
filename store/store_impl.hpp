#pragma once
// What a Store holds; shared by the store/*.cpp files that implement its parts, one concern each,
// all over the one connection (Impl::database) and the one transaction helper
// (sqlite::Transaction, one per logical write):
//   store.cpp           opening: the damaged-file check, migration, the read-only version check
//   campaigns.cpp       campaigns: create/resume, find, list, cancel, extend, retry; their status
//   runs.cpp            runs: reading them and their results; the series, result, failure writes
//   leases.cpp          claims and leases: claim, reset, renew, progress, release
//   checkpoints.cpp     checkpoints: save, load, discard
//   packings.cpp        prepared packings
//   warm_starts.cpp     warm-start sources and their start states
//   provenance.cpp      provenance records
//   slurm_jobs.cpp      Slurm jobs
//   analysis_reads.cpp  what the analysis reads (revisions, Γ̇ p.d.f.s, inputs)
// with codec.* (rows <-> structs), schema.* (tables, migrations), transitions.* (the table of
// campaign and run transitions).
#include <optional>
#include <span>
#include <string>
#include <utility>

#include "store/sqlite.hpp"
#include "store/store.hpp"

namespace granular::store {

// Where a lease stands, read inside the lease holder's write transaction (store/leases.cpp).
struct LeaseCheck {
  WriteOutcome refusal = WriteOutcome::stored;  // stored: the lease is valid
  RunState state = RunState::pending;
};
// NotFoundError for an unknown run; run_finished at a terminal state; stale_lease unless running
// under this lease.
LeaseCheck check_lease(sqlite::Database& db, const LeaseRef& lease);

// A lease holder's write as one transaction: the lease is checked first and a refusal returned
// with nothing written; otherwise `write()` runs and its outcome is returned, committed (a
// duplicate has written nothing; an exception rolls back). `at_terminal` is what a run already at
// a terminal state answers: duplicate for finish and fail (the result is in), else run_finished.
template <class Write>
WriteOutcome lease_write(sqlite::Database& db, const LeaseRef& lease, WriteOutcome at_terminal,
                         Write&& write) {
  sqlite::Transaction transaction(db);
  const auto check = check_lease(db, lease);
  if (check.refusal == WriteOutcome::run_finished) return at_terminal;
  if (check.refusal != WriteOutcome::stored) return check.refusal;
  const WriteOutcome outcome = write();
  transaction.commit();
  return outcome;
}
template <class Write>
WriteOutcome lease_write(sqlite::Database& db, const LeaseRef& lease, Write&& write) {
  return lease_write(db, lease, WriteOutcome::run_finished, std::forward<Write>(write));
}

// Inside a lease holder's write (checkpoint, result): adds the thread CPU seconds it spent since
// its previous recorded write to the run's cpu_seconds; nothing for 0 (not measured: the column
// stays NULL for a run no holder measured). store/runs.cpp.
void add_cpu_seconds(sqlite::Database& db, const std::string& run_id, double cpu_seconds);

struct Store::Impl {
  sqlite::Database database;
  StoreOptions options;
  int schema_version = 0;

  std::int64_t now() const;
  double cost_of(const engine::RunParameters& parameters) const;  // StoreOptions::run_cost, or 0
  // Marks campaigns that contain `run_id` done when none of their runs is pending or running,
  // and done campaigns active again when one is (these two: store/campaigns.cpp).
  void refresh_campaigns_of_run(const std::string& run_id);
  // The same for one campaign, or for all (none): after writes that may reopen shared runs.
  void refresh_campaign(std::optional<std::int64_t> campaign_id);
  // An unconverged run given the larger `max_strain` and made pending again, its checkpoint and
  // statistics kept so that it goes on from where it was, `message` saying why: campaign extend
  // and a refinement's more strain (store/campaigns.cpp). Inside the caller's transaction.
  void reopen_with_max_strain(const std::string& run_id, engine::RunParameters parameters,
                              double max_strain, const char* message, std::int64_t now);
  // Inside the caller's transaction (finish_run): each state becomes its run's checkpoint at
  // strain 0 if the run is pending without one, with a provenance record (store/warm_starts.cpp).
  void store_start_states(std::span<const StartState> start_states);
};

}  // namespace granular::store
