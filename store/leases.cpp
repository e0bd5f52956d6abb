// Claiming runs (the store reads the candidates; which one is ready and first is the one
// planner's, sched/planner.hpp) and what a lease holder writes about its lease: renew, progress,
// release. Each write is one transaction and checks the lease first (check_lease), so a write
// sent twice or by a worker that lost the run changes nothing; the checkpoint writes are
// store/checkpoints.cpp's, the series, result and failure store/runs.cpp's.
#include <cmath>
#include <optional>
#include <vector>

#include "sched/planner.hpp"
#include "store/codec.hpp"
#include "store/store_impl.hpp"

namespace granular::store {

LeaseCheck check_lease(sqlite::Database& db, const LeaseRef& lease) {
  sqlite::Statement select(db, "SELECT status, lease_id FROM runs WHERE run_id = ?1");
  if (!select.bind_all(lease.run_id).step())
    throw NotFoundError(db.path() + ": no run with id " + lease.run_id);
  LeaseCheck check;
  check.state = run_state_from_string(select.text(0));
  if (is_terminal(check.state))
    check.refusal = WriteOutcome::run_finished;
  else if (check.state != RunState::running || select.integer(1) != lease.lease_id)
    check.refusal = WriteOutcome::stale_lease;
  return check;
}

namespace {

// The runs a claim may choose from, as the planner's candidates: every run not settled yet
// (pending or running) in the claimer's scope, with the facts the readiness rule reads. Which of
// them is ready, and which comes first, is sched::choose's.
std::vector<sched::Candidate> read_candidates(sqlite::Database& db, const ClaimRequest& request) {
  sqlite::Statement select(db, R"sql(
SELECT r.run_id, r.status = 'running', r.lease_expires, r.priority, r.cost, r.warm_start_from IS NOT NULL,
  r.warm_start_from IS NOT NULL AND EXISTS (SELECT 1 FROM checkpoints k WHERE k.run_id = r.run_id),
  r.warm_start_from IS NOT NULL
    AND EXISTS (SELECT 1 FROM runs s WHERE s.run_id = r.warm_start_from
                AND (s.status = 'unstable'
                     OR (s.status NOT IN ('pending', 'running')
                         AND NOT EXISTS (SELECT 1 FROM checkpoints e WHERE e.run_id = s.run_id)))),
  EXISTS (SELECT 1 FROM campaign_runs cr JOIN campaigns c ON c.id = cr.campaign_id
          WHERE cr.run_id = r.run_id AND c.status = 'active' AND (?1 IS NULL OR c.id = ?1))
FROM runs r
WHERE r.status IN ('pending', 'running')
  AND (?1 IS NULL OR r.run_id IN (SELECT run_id FROM campaign_runs WHERE campaign_id = ?1))
  AND (?2 IS NULL OR r.run_id = ?2)
)sql");
  select.bind_all(request.campaign, request.run_id);
  std::vector<sched::Candidate> candidates;
  while (select.step()) {
    sched::Candidate run;
    run.id = select.text(0);
    run.status = select.integer(1) != 0 ? sched::Status::running : sched::Status::pending;
    run.lease_expires_ms = select.optional_integer(2);
    run.priority = static_cast<int>(select.integer(3));
    run.cost = select.real(4);
    // A warm start's source hands it over by saving its starting state as this run's checkpoint.
    // A source that ended unstable, or ended and no longer has its end state (an archive leaves
    // end states out; every run that ends saves its own before it ends, run_executor.cpp), can
    // never hand one over: its dependent starts cold instead of waiting for good.
    if (select.integer(5) != 0)
      run.warm_start = select.integer(6) != 0   ? sched::WarmStart::handed_over
                       : select.integer(7) != 0 ? sched::WarmStart::source_gave_up
                                                : sched::WarmStart::waiting;
    run.wanted = select.integer(8) != 0;
    // failures stays 0: a stored run that failed is settled, and only a campaign's retry
    // (retry_failed_runs) makes it pending again; claims never retry on their own.
    candidates.push_back(std::move(run));
  }
  return candidates;
}

}  // namespace

std::optional<ClaimedRun> Store::claim_next_run(const ClaimRequest& request) {
  auto& db = impl_->database;
  const auto now = impl_->now();
  // Choose and take in one write transaction: no other claimer can take the chosen run between.
  sqlite::Transaction transaction(db);
  const std::vector<sched::Candidate> candidates = read_candidates(db, request);
  const auto chosen = sched::choose(candidates, {.now_ms = now});
  if (!chosen) return std::nullopt;
  ClaimedRun claimed;
  claimed.lease.run_id = candidates[*chosen].id;
  static const std::string parameters = "SELECT " + codec::parameter_columns("r") + " FROM runs r WHERE r.run_id = ?1";
  sqlite::Statement select(db, parameters);
  select.bind_all(claimed.lease.run_id).step();
  claimed.parameters = codec::read_parameters(select, 0);
  if (request.lease.count() > 0) claimed.lease_expires_ms = now + request.lease.count();

  sqlite::Statement take(db, R"sql(
UPDATE runs SET status = 'running', worker = ?2, lease_id = lease_id + 1, lease_expires = ?3,
  attempts = attempts + 1, started_at = coalesce(started_at, ?4), updated_at = ?4
WHERE run_id = ?1
RETURNING lease_id, attempts
)sql");
  take.bind_all(claimed.lease.run_id, request.worker, claimed.lease_expires_ms, now);
  take.step();
  claimed.lease.lease_id = take.integer(0);
  claimed.attempts = static_cast<int>(take.integer(1));
  take.run();
  claimed.checkpoint = load_checkpoint(claimed.lease.run_id);
  transaction.commit();
  return claimed;
}

std::vector<sched::Candidate> Store::claim_candidates(std::optional<std::int64_t> campaign) const {
  auto& db = impl_->database;
  sqlite::Transaction snapshot(db, sqlite::Transaction::Kind::read);
  ClaimRequest scope;
  scope.campaign = campaign;
  return read_candidates(db, scope);
}

int Store::reset_interrupted_runs() {
  auto& db = impl_->database;
  const auto now = impl_->now();
  sqlite::Transaction transaction(db);
  sqlite::Statement reset(db, R"sql(
UPDATE runs SET status = 'pending', message = 'interrupted; continues from its last checkpoint',
  updated_at = ?1
WHERE status = 'running' AND lease_expires IS NULL
)sql");
  reset.bind_all(now).run();
  const int count = static_cast<int>(db.changes());
  // A pending run that only cancelled campaigns wanted is cancelled, as cancel_campaign does.
  sqlite::Statement unwanted(db, R"sql(
UPDATE runs SET status = 'cancelled', message = 'campaign cancelled', updated_at = ?1
WHERE status = 'pending'
  AND NOT EXISTS (SELECT 1 FROM campaign_runs cr JOIN campaigns c ON c.id = cr.campaign_id
                  WHERE cr.run_id = runs.run_id AND c.status != 'cancelled')
)sql");
  unwanted.bind_all(now).run();
  impl_->refresh_campaign(std::nullopt);
  transaction.commit();
  return count;
}

WriteOutcome Store::renew_lease(const LeaseRef& lease, std::chrono::milliseconds duration) {
  auto& db = impl_->database;
  const auto now = impl_->now();
  return lease_write(db, lease, [&] {
    sqlite::Statement renew(db, "UPDATE runs SET lease_expires = ?2, updated_at = ?3 WHERE run_id = ?1");
    const std::optional<std::int64_t> expires =
        duration.count() > 0 ? std::optional(now + duration.count()) : std::nullopt;
    renew.bind_all(lease.run_id, expires, now).run();
    return WriteOutcome::stored;
  });
}

WriteOutcome Store::report_progress(const LeaseRef& lease, double strain, double mu, double mu_err) {
  auto& db = impl_->database;
  const auto now = impl_->now();
  return lease_write(db, lease, [&] {
    sqlite::Statement update(db, R"sql(
UPDATE runs SET strain = ?2, live_mu = ?4, live_mu_err = ?5, updated_at = ?3
WHERE run_id = ?1 AND strain < ?2
)sql");
    // NaN (no estimate yet) is stored as NULL.
    const auto known = [](double value) { return std::isnan(value) ? std::nullopt : std::optional(value); };
    update.bind_all(lease.run_id, strain, now, known(mu), known(mu_err)).run();
    const bool moved = db.changes() > 0;
    return moved ? WriteOutcome::stored : WriteOutcome::duplicate;
  });
}

WriteOutcome Store::release_run(const LeaseRef& lease) {
  auto& db = impl_->database;
  const auto now = impl_->now();
  return lease_write(db, lease, [&] {
    // A run that only cancelled campaigns want is cancelled, as cancel_campaign does with pending
    // ones: released as pending it would stay pending forever, counted as work still to do.
    sqlite::Statement release(db, R"sql(
UPDATE runs SET lease_expires = NULL, updated_at = ?2,
  status = CASE WHEN wanted THEN 'pending' ELSE 'cancelled' END,
  message = CASE WHEN wanted THEN 'released by ' || worker ELSE 'campaign cancelled' END
FROM (SELECT EXISTS (SELECT 1 FROM campaign_runs cr JOIN campaigns c ON c.id = cr.campaign_id
                     WHERE cr.run_id = ?1 AND c.status != 'cancelled') AS wanted)
WHERE run_id = ?1
)sql");
    release.bind_all(lease.run_id, now).run();
    impl_->refresh_campaigns_of_run(lease.run_id);
    return WriteOutcome::stored;
  });
}

}  // namespace granular::store
