// Reading runs: one, a campaign's, by state; their full results and series. Writing what a lease
// holder measured: the series, the result, the failure (each one transaction, the lease checked
// first).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sched/planner.hpp"
#include "store/codec.hpp"
#include "store/store_impl.hpp"

namespace granular::store {

namespace {

// Runs with their checkpoint's strain and their statistics: "SELECT <run columns>, k.strain,
// <statistics columns> FROM runs r LEFT JOIN checkpoints k ... LEFT JOIN run_statistics s ..."
// followed by the caller's join / WHERE / ORDER BY text (the checkpoint's data is not read).
std::string select_runs(const char* rest) {
  return "SELECT " + codec::run_columns("r") + ", k.strain, " + codec::statistics_columns("s") +
         " FROM runs r LEFT JOIN checkpoints k ON k.run_id = r.run_id"
         " LEFT JOIN run_statistics s ON s.run_id = r.run_id " +
         rest;
}

RunRecord read_run_with_statistics(const sqlite::Statement& row) {
  RunRecord run;
  const int next = codec::read_run(row, 0, run);
  if (!row.is_null(next)) run.checkpoint_strain = row.real(next);
  run.statistics = codec::read_statistics(row, next + 1);
  return run;
}

std::vector<RunRecord> read_all(sqlite::Statement& select) {
  std::vector<RunRecord> runs;
  while (select.step()) runs.push_back(read_run_with_statistics(select));
  return runs;
}

}  // namespace

std::optional<RunRecord> Store::find_run(const std::string& run_id) const {
  static const std::string sql = select_runs("WHERE r.run_id = ?1");
  sqlite::Statement select(impl_->database, sql);
  if (!select.bind_all(run_id).step()) return std::nullopt;
  return read_run_with_statistics(select);
}

std::vector<RunRecord> Store::runs_of_campaign(std::int64_t campaign_id, RunListing listing) const {
  static const std::string of_campaign = "JOIN campaign_runs cr ON cr.run_id = r.run_id WHERE cr.campaign_id = ?1 ";
  static const std::string by_point = select_runs((of_campaign + "ORDER BY r.S, r.I, r.mu_p, r.run_id").c_str());
  sqlite::Statement select(impl_->database, by_point);
  select.bind_all(campaign_id);
  std::vector<RunRecord> runs = read_all(select);
  if (listing == RunListing::by_claim)
    std::sort(runs.begin(), runs.end(), [](const RunRecord& a, const RunRecord& b) {
      return sched::claim_order({a.priority, a.cost, a.run_id}, {b.priority, b.cost, b.run_id});
    });
  return runs;
}

std::vector<std::int64_t> Store::campaigns_of_run(const std::string& run_id) const {
  sqlite::Statement select(impl_->database,
                           "SELECT campaign_id FROM campaign_runs WHERE run_id = ?1 ORDER BY campaign_id");
  select.bind_all(run_id);
  std::vector<std::int64_t> ids;
  while (select.step()) ids.push_back(select.integer(0));
  return ids;
}

bool Store::run_wanted(const std::string& run_id) const {
  sqlite::Statement select(impl_->database, R"sql(
SELECT 1 FROM campaign_runs cr JOIN campaigns c ON c.id = cr.campaign_id
WHERE cr.run_id = ?1 AND c.status != 'cancelled' LIMIT 1
)sql");
  return select.bind_all(run_id).step();
}

std::optional<engine::RunResults> Store::load_results(const std::string& run_id) const {
  auto& db = impl_->database;
  // One snapshot: statistics, histogram and series from the same commit.
  sqlite::Transaction snapshot(db, sqlite::Transaction::Kind::read);
  sqlite::Statement select(db, "SELECT " + codec::statistics_columns("") +
                                   " FROM run_statistics WHERE run_id = ?1");
  if (!select.bind_all(run_id).step()) return std::nullopt;
  auto results = codec::read_statistics(select, 0);
  results->gamma_pdf = codec::read_gamma_pdf(db, run_id);
  results->series = codec::read_series(db, run_id);
  return results;
}

std::vector<engine::Sample> Store::load_series(const std::string& run_id) const {
  return codec::read_series(impl_->database, run_id);
}

WriteOutcome Store::append_series(const LeaseRef& lease, std::uint64_t first_index,
                                  std::span<const engine::Sample> samples) {
  auto& db = impl_->database;
  return lease_write(db, lease, [&] {
    sqlite::Statement stride_of(db, "SELECT series_stride FROM runs WHERE run_id = ?1");
    stride_of.bind_all(lease.run_id).step();
    const std::int64_t stride = stride_of.integer(0);
    if (codec::insert_samples(db, lease.run_id, first_index, samples, stride) == 0)
      return WriteOutcome::duplicate;
    const std::int64_t decimated = codec::decimate_series(db, lease.run_id, stride);
    sqlite::Statement update(db, "UPDATE runs SET series_stride = ?2 WHERE run_id = ?1");
    update.bind_all(lease.run_id, decimated).run();
    return WriteOutcome::stored;
  });
}

void add_cpu_seconds(sqlite::Database& db, const std::string& run_id, double cpu_seconds) {
  if (!(cpu_seconds > 0) || !std::isfinite(cpu_seconds)) return;
  sqlite::Statement add(
      db, "UPDATE runs SET cpu_seconds = coalesce(cpu_seconds, 0) + ?2 WHERE run_id = ?1");
  add.bind_all(run_id, cpu_seconds).run();
}

WriteOutcome Store::finish_run(const LeaseRef& lease, const engine::RunResults& results,
                               std::span<const StartState> start_states, double cpu_seconds) {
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
  return lease_write(db, lease, WriteOutcome::duplicate, [&] {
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
    add_cpu_seconds(db, lease.run_id, cpu_seconds);
    impl_->store_start_states(start_states);
    impl_->refresh_campaigns_of_run(lease.run_id);
    return WriteOutcome::stored;
  });
}

WriteOutcome Store::fail_run(const LeaseRef& lease, const std::string& message) {
  auto& db = impl_->database;
  const auto now = impl_->now();
  return lease_write(db, lease, WriteOutcome::duplicate, [&] {
    sqlite::Statement fail(db, R"sql(
UPDATE runs SET status = 'failed', message = ?2, lease_expires = NULL, finished_at = ?3,
  updated_at = ?3
WHERE run_id = ?1
)sql");
    fail.bind_all(lease.run_id, message, now).run();
    impl_->refresh_campaigns_of_run(lease.run_id);
    return WriteOutcome::stored;
  });
}

}  // namespace granular::store
