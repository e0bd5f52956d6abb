// Claiming runs and everything a lease holder writes: renew, release, checkpoint, series,
// result, failure. Each is one transaction; each checks the lease first, so a write sent twice
// or by a worker that lost the run changes nothing.
#include <cmath>
#include <optional>
#include <stdexcept>

#include "store/codec.hpp"
#include "store/store_impl.hpp"

namespace granular::store {

namespace {

// Where the lease stands, read inside the write transaction.
struct LeaseCheck {
  WriteOutcome refusal = WriteOutcome::stored;  // stored: the lease is valid
  RunState state = RunState::pending;
};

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

}  // namespace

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
  sqlite::Transaction transaction(db);
  const auto check = check_lease(db, lease);
  if (check.refusal != WriteOutcome::stored) return check.refusal;
  sqlite::Statement renew(db, "UPDATE runs SET lease_expires = ?2, updated_at = ?3 WHERE run_id = ?1");
  const std::optional<std::int64_t> expires =
      duration.count() > 0 ? std::optional(now + duration.count()) : std::nullopt;
  renew.bind_all(lease.run_id, expires, now).run();
  transaction.commit();
  return WriteOutcome::stored;
}

WriteOutcome Store::report_progress(const LeaseRef& lease, double strain, double mu, double mu_err) {
  auto& db = impl_->database;
  const auto now = impl_->now();
  sqlite::Transaction transaction(db);
  const auto check = check_lease(db, lease);
  if (check.refusal != WriteOutcome::stored) return check.refusal;
  sqlite::Statement update(db, R"sql(
UPDATE runs SET strain = ?2, live_mu = ?4, live_mu_err = ?5, updated_at = ?3
WHERE run_id = ?1 AND strain < ?2
)sql");
  // NaN (no estimate yet) is stored as NULL.
  const auto known = [](double value) { return std::isnan(value) ? std::nullopt : std::optional(value); };
  update.bind_all(lease.run_id, strain, now, known(mu), known(mu_err)).run();
  const bool moved = db.changes() > 0;
  transaction.commit();
  return moved ? WriteOutcome::stored : WriteOutcome::duplicate;
}

WriteOutcome Store::release_run(const LeaseRef& lease) {
  auto& db = impl_->database;
  const auto now = impl_->now();
  sqlite::Transaction transaction(db);
  const auto check = check_lease(db, lease);
  if (check.refusal != WriteOutcome::stored) return check.refusal;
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
  transaction.commit();
  return WriteOutcome::stored;
}

WriteOutcome Store::save_checkpoint(const LeaseRef& lease, double strain,
                                    std::span<const std::byte> data) {
  auto& db = impl_->database;
  const auto now = impl_->now();
  sqlite::Transaction transaction(db);
  const auto check = check_lease(db, lease);
  if (check.refusal != WriteOutcome::stored) return check.refusal;
  sqlite::Statement stored(db, "SELECT strain FROM checkpoints WHERE run_id = ?1");
  // Not above the stored strain: the same checkpoint again, or an older one arriving late.
  if (stored.bind_all(lease.run_id).step() && !(strain > stored.real(0)))
    return WriteOutcome::duplicate;
  sqlite::Statement replace(db, R"sql(
INSERT OR REPLACE INTO checkpoints (run_id, strain, data, saved_at) VALUES (?1, ?2, ?3, ?4)
)sql");
  replace.bind_all(lease.run_id, strain, data, now).run();
  sqlite::Statement progress(db, "UPDATE runs SET strain = ?2, updated_at = ?3 WHERE run_id = ?1");
  progress.bind_all(lease.run_id, strain, now).run();
  transaction.commit();
  return WriteOutcome::stored;
}

std::optional<Checkpoint> Store::load_checkpoint(const std::string& run_id) const {
  sqlite::Statement select(impl_->database,
                           "SELECT strain, data, saved_at FROM checkpoints WHERE run_id = ?1");
  if (!select.bind_all(run_id).step()) return std::nullopt;
  return Checkpoint{select.real(0), select.blob(1), select.integer(2)};
}

WriteOutcome Store::discard_checkpoint(const LeaseRef& lease) {
  auto& db = impl_->database;
  sqlite::Transaction transaction(db);
  const auto check = check_lease(db, lease);
  if (check.refusal != WriteOutcome::stored) return check.refusal;
  sqlite::Statement drop(db, "DELETE FROM checkpoints WHERE run_id = ?1");
  drop.bind_all(lease.run_id).run();
  const bool dropped = db.changes() > 0;
  transaction.commit();
  return dropped ? WriteOutcome::stored : WriteOutcome::duplicate;
}

WriteOutcome Store::append_series(const LeaseRef& lease, std::uint64_t first_index,
                                  std::span<const engine::Sample> samples) {
  auto& db = impl_->database;
  sqlite::Transaction transaction(db);
  const auto check = check_lease(db, lease);
  if (check.refusal != WriteOutcome::stored) return check.refusal;
  sqlite::Statement stride_of(db, "SELECT series_stride FROM runs WHERE run_id = ?1");
  stride_of.bind_all(lease.run_id).step();
  const std::int64_t stride = stride_of.integer(0);
  if (codec::insert_samples(db, lease.run_id, first_index, samples, stride) == 0)
    return WriteOutcome::duplicate;
  const std::int64_t decimated = codec::decimate_series(db, lease.run_id, stride);
  sqlite::Statement update(db, "UPDATE runs SET series_stride = ?2 WHERE run_id = ?1");
  update.bind_all(lease.run_id, decimated).run();
  transaction.commit();
  return WriteOutcome::stored;
}

WriteOutcome Store::finish_run(const LeaseRef& lease, const engine::RunResults& results,
                              std::span<const StartState> start_states) {
  const RunState state = state_of(results.status);
  const auto& histogram = results.gamma_pdf;
  if (!(histogram.edges.empty() && histogram.density.empty()) &&
      histogram.edges.size() != histogram.density.size() + 1)
    throw std::invalid_argument("finish_run: gamma_pdf has " +
                                std::to_string(histogram.edges.size()) + " edges for " +
                                std::to_string(histogram.density.size()) +
                                " bins; expected bins + 1");
  auto& db = impl_->database;
  const auto now = impl_->now();
  sqlite::Transaction transaction(db);
  const auto check = check_lease(db, lease);
  if (check.refusal == WriteOutcome::run_finished) return WriteOutcome::duplicate;
  if (check.refusal != WriteOutcome::stored) return check.refusal;

  codec::write_statistics(db, lease.run_id, results);
  codec::write_gamma_pdf(db, lease.run_id, histogram);
  sqlite::Statement clear(db, "DELETE FROM run_series WHERE run_id = ?1");
  clear.bind_all(lease.run_id).run();
  // The smallest power-of-two stride that keeps ceil(n / stride) <= kMaxSeriesSamples, the
  // stride append_series reaches after the same n samples.
  std::int64_t stride = 1;
  while ((static_cast<std::int64_t>(results.series.size()) + stride - 1) / stride > kMaxSeriesSamples)
    stride *= 2;
  codec::insert_samples(db, lease.run_id, 0, results.series, stride);

  sqlite::Statement finish(db, R"sql(
UPDATE runs SET status = ?2, message = ?3, strain = ?4, series_stride = ?5, lease_expires = NULL,
  finished_at = ?6, updated_at = ?6
WHERE run_id = ?1
)sql");
  finish.bind_all(lease.run_id, to_string(state), results.message, results.strain, stride, now)
      .run();
  impl_->store_start_states(start_states);
  impl_->refresh_campaigns_of_run(lease.run_id);
  transaction.commit();
  return WriteOutcome::stored;
}

WriteOutcome Store::fail_run(const LeaseRef& lease, const std::string& message) {
  auto& db = impl_->database;
  const auto now = impl_->now();
  sqlite::Transaction transaction(db);
  const auto check = check_lease(db, lease);
  if (check.refusal == WriteOutcome::run_finished) return WriteOutcome::duplicate;
  if (check.refusal != WriteOutcome::stored) return check.refusal;
  sqlite::Statement fail(db, R"sql(
UPDATE runs SET status = 'failed', message = ?2, lease_expires = NULL, finished_at = ?3,
  updated_at = ?3
WHERE run_id = ?1
)sql");
  fail.bind_all(lease.run_id, message, now).run();
  impl_->refresh_campaigns_of_run(lease.run_id);
  transaction.commit();
  return WriteOutcome::stored;
}

}  // namespace granular::store
