// Claiming runs and what a lease holder writes about its lease: renew, progress, release. Each
// write is one transaction and checks the lease first (check_lease), so a write sent twice or by a
// worker that lost the run changes nothing; the checkpoint writes are store/checkpoints.cpp's, the
// series, result and failure store/runs.cpp's.
#include <cmath>
#include <optional>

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

std::optional<ClaimedRun> Store::claim_next_run(const ClaimRequest& request) {
  auto& db = impl_->database;
  const auto now = impl_->now();
  static const std::string ready = "SELECT r.run_id, " + codec::parameter_columns("r") + R"sql(
FROM runs r
WHERE (r.status = 'pending'
       OR (r.status = 'running' AND r.lease_expires IS NOT NULL AND r.lease_expires <= ?1))
  AND EXISTS (SELECT 1 FROM campaign_runs cr JOIN campaigns c ON c.id = cr.campaign_id
              WHERE cr.run_id = r.run_id AND c.status = 'active'
                AND (?2 IS NULL OR c.id = ?2))
  AND (?3 IS NULL OR r.run_id = ?3)
  AND (r.warm_start_from IS NULL OR EXISTS (SELECT 1 FROM checkpoints k WHERE k.run_id = r.run_id)
       OR EXISTS (SELECT 1 FROM runs s WHERE s.run_id = r.warm_start_from AND s.status = 'unstable'))
)sql";
  static const std::string next = ready + "ORDER BY " + kClaimOrder + " LIMIT 1";

  sqlite::Transaction transaction(db);
  sqlite::Statement select(db, next);
  if (!select.bind_all(now, request.campaign, request.run_id).step()) return std::nullopt;
  ClaimedRun claimed;
  claimed.lease.run_id = select.text(0);
  claimed.parameters = codec::read_parameters(select, 1);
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
