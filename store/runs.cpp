// Reading runs: one, a campaign's, by state; their full results and series.
#include "store/codec.hpp"
#include "store/store_impl.hpp"

namespace granular::store {

namespace {

// Runs with their statistics: "SELECT <run columns>, <statistics columns> FROM runs r LEFT JOIN
// run_statistics s ..." followed by the caller's join / WHERE / ORDER BY text.
std::string select_runs(const char* rest) {
  return "SELECT " + codec::run_columns("r") + ", " + codec::statistics_columns("s") +
         " FROM runs r LEFT JOIN run_statistics s ON s.run_id = r.run_id " + rest;
}

RunRecord read_run_with_statistics(const sqlite::Statement& row) {
  RunRecord run;
  const int next = codec::read_run(row, 0, run);
  run.statistics = codec::read_statistics(row, next);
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
  static const std::string by_claim = select_runs((of_campaign + "ORDER BY " + kClaimOrder).c_str());
  sqlite::Statement select(impl_->database, listing == RunListing::by_claim ? by_claim : by_point);
  select.bind_all(campaign_id);
  return read_all(select);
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

}  // namespace granular::store
