#include "store/codec.hpp"

#include <cmath>
#include <stdexcept>

#include <type_traits>
#include <variant>

#include "engine/schema/parameter_fields.hpp"
#include "engine/schema/run_statuses.hpp"
#include "engine/schema/statistic_fields.hpp"
#include "engine/version.hpp"

namespace granular::store::codec {

namespace {

using engine::RunResults;
using engine::Sample;

constexpr const char* kRunStateColumns[] = {
    "status",     "attempts",   "message",     "worker",          "lease_id",    "lease_expires",
    "created_at", "updated_at", "started_at",  "finished_at",     "strain",      "priority",
    "cost",       "live_mu",    "live_mu_err", "warm_start_from", "cpu_seconds",
};

template <class Names>
std::string join(std::string_view alias, const Names& names) {
  std::string list;
  for (const auto& name : names) {
    if (!list.empty()) list += ", ";
    if (!alias.empty()) list.append(alias).append(".");
    list += name;
  }
  return list;
}

std::string placeholders(int count) {
  std::string list;
  for (int i = 1; i <= count; ++i) list += (i > 1 ? ", ?" : "?") + std::to_string(i);
  return list;
}

// The run-level columns ahead of the statistics table's.
constexpr const char* kResultHeadColumns[] = {"run_id", "status", "message", "steps", "preparation_steps"};

// Every column of run_statistics, in the order read_statistics and write_statistics use:
// the head, then each statistic (an estimate as key, key_err).
std::vector<std::string> statistics_names() {
  std::vector<std::string> names(std::begin(kResultHeadColumns), std::end(kResultHeadColumns));
  for (const auto& field : engine::schema::statistic_fields()) {
    names.emplace_back(field.key);
    if (field.estimate) names.push_back(std::string(field.key) + "_err");
  }
  return names;
}

std::vector<std::string> parameter_names() {
  std::vector<std::string> names;
  for (const auto& field : engine::schema::parameter_fields()) names.emplace_back(field.name);
  return names;
}

// run_statistics.status: the engine's outcome, by the status table's names.
engine::RunStatus result_status_from(std::string_view text) {
  const auto* row = engine::schema::find_run_status(text);
  if (!row || !row->engine) throw StoreError("unknown result status '" + std::string(text) + "' in run_statistics");
  return *row->engine;
}

}  // namespace

std::string parameter_columns(std::string_view alias) { return join(alias, parameter_names()); }

std::string run_columns(std::string_view alias) {
  const std::string prefix = alias.empty() ? "" : std::string(alias) + ".";
  return prefix + "run_id, " + parameter_columns(alias) + ", " + join(alias, kRunStateColumns);
}

engine::RunParameters read_parameters(const sqlite::Statement& row, int first) {
  engine::RunParameters p;
  int c = first;
  for (const auto& field : engine::schema::parameter_fields()) {
    std::visit(
        [&](auto* member) {
          using Value = std::remove_cvref_t<decltype(*member)>;
          if constexpr (std::is_same_v<Value, double>)
            *member = row.real(c);
          else if constexpr (std::is_same_v<Value, bool>)
            *member = row.integer(c) != 0;
          else
            *member = static_cast<Value>(row.integer(c));
        },
        field.member(p));
    ++c;
  }
  return p;
}

int read_run(const sqlite::Statement& row, int first, RunRecord& run) {
  int c = first;
  run.run_id = row.text(c++);
  run.parameters = read_parameters(row, c);
  c += static_cast<int>(engine::schema::parameter_fields().size());
  run.state = run_state_from_string(row.text(c++));
  run.attempts = static_cast<int>(row.integer(c++));
  run.message = row.text(c++);
  run.worker = row.text(c++);
  run.lease_id = row.integer(c++);
  run.lease_expires_ms = row.optional_integer(c++);
  run.created_ms = row.integer(c++);
  run.updated_ms = row.integer(c++);
  run.started_ms = row.optional_integer(c++);
  run.finished_ms = row.optional_integer(c++);
  run.strain = row.real(c++);
  run.priority = static_cast<int>(row.integer(c++));
  run.cost = row.real(c++);
  for (double* live : {&run.live_mu, &run.live_mu_err}) {
    if (!row.is_null(c)) *live = row.real(c);
    ++c;
  }
  if (!row.is_null(c)) run.warm_start_from = row.text(c);
  ++c;
  if (!row.is_null(c)) run.cpu_seconds = row.real(c);
  ++c;
  return c;
}

void insert_run(sqlite::Database& database, const std::string& run_id,
                const engine::RunParameters& p, int priority, double cost, std::int64_t now) {
  static const int parameter_count = static_cast<int>(engine::schema::parameter_fields().size());
  static const std::string sql = "INSERT INTO runs (run_id, engine_version, " + parameter_columns("") +
                                 ", status, priority, cost, created_at, updated_at) VALUES (" +
                                 placeholders(parameter_count + 7) + ")";
  sqlite::Statement insert(database, sql);
  int c = 1;
  insert.bind(c++, run_id);
  insert.bind(c++, engine::kEngineVersion);
  for (const auto& field : engine::schema::parameter_fields()) {
    std::visit(
        [&](auto* member) {
          using Value = std::remove_cvref_t<decltype(*member)>;
          if constexpr (std::is_same_v<Value, double>)
            insert.bind(c, *member);
          else
            insert.bind(c, static_cast<std::int64_t>(*member));
        },
        field.const_member(p));
    ++c;
  }
  insert.bind(c++, "pending");
  insert.bind(c++, priority);
  insert.bind(c++, cost);
  insert.bind(c++, now);
  insert.bind(c++, now);
  insert.run();
}

std::string statistics_columns(std::string_view alias) { return join(alias, statistics_names()); }

std::optional<engine::RunResults> read_statistics(const sqlite::Statement& row, int first) {
  int c = first;
  if (row.is_null(c)) return std::nullopt;
  ++c;  // run_id
  RunResults results;
  results.status = result_status_from(row.text(c++));
  results.message = row.text(c++);
  results.steps = static_cast<std::uint64_t>(row.integer(c++));
  results.preparation_steps = static_cast<std::uint64_t>(row.integer(c++));
  for (const auto& field : engine::schema::statistic_fields()) {
    if (field.estimate) {
      (results.*field.estimate).mean = row.real(c++);
      (results.*field.estimate).error = row.real(c++);
    } else {
      results.*field.scalar = row.real(c++);
    }
  }
  return results;
}

void write_statistics(sqlite::Database& database, const std::string& run_id,
                      const RunResults& results) {
  static const int count = static_cast<int>(statistics_names().size());
  static const std::string sql = "INSERT OR REPLACE INTO run_statistics (" + statistics_columns("") +
                                 ") VALUES (" + placeholders(count) + ")";
  sqlite::Statement insert(database, sql);
  int c = 1;
  insert.bind(c++, run_id);
  insert.bind(c++, engine::to_string(results.status));
  insert.bind(c++, results.message);
  insert.bind(c++, static_cast<std::int64_t>(results.steps));
  insert.bind(c++, static_cast<std::int64_t>(results.preparation_steps));
  for (const auto& field : engine::schema::statistic_fields()) {
    if (field.estimate) {
      insert.bind(c++, (results.*field.estimate).mean);
      insert.bind(c++, (results.*field.estimate).error);
    } else {
      insert.bind(c++, results.*field.scalar);
    }
  }
  insert.run();
}

int insert_samples(sqlite::Database& database, const std::string& run_id,
                   std::uint64_t first_index, std::span<const Sample> samples,
                   std::int64_t stride) {
  static const std::string sql = [] {
    std::string names = "run_id, idx";
    for (const auto& column : engine::schema::sample_fields()) names += ", " + std::string(column.key);
    return "INSERT OR IGNORE INTO run_series (" + names + ") VALUES (" +
           placeholders(2 + static_cast<int>(engine::schema::sample_fields().size())) + ")";
  }();
  sqlite::Statement insert(database, sql);
  int inserted = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const auto index = static_cast<std::int64_t>(first_index + k);
    if (index % stride != 0) continue;
    insert.reset();
    int c = 1;
    insert.bind(c++, run_id);
    insert.bind(c++, index);
    for (const auto& column : engine::schema::sample_fields()) insert.bind(c++, samples[k].*column.member);
    insert.run();
    inserted += static_cast<int>(database.changes());
  }
  return inserted;
}

std::int64_t decimate_series(sqlite::Database& database, const std::string& run_id,
                             std::int64_t stride) {
  sqlite::Statement count(database, "SELECT count(*) FROM run_series WHERE run_id = ?1");
  sqlite::Statement drop(database,
                         "DELETE FROM run_series WHERE run_id = ?1 AND idx % ?2 != 0");
  for (;;) {
    count.reset();
    count.bind_all(run_id).step();
    if (count.integer(0) <= kMaxSeriesSamples) return stride;
    stride *= 2;
    drop.reset();
    drop.bind_all(run_id, stride).run();
  }
}

std::vector<Sample> read_series(sqlite::Database& database, const std::string& run_id) {
  static const std::string sql = [] {
    std::string names;
    for (const auto& column : engine::schema::sample_fields())
      names += (names.empty() ? "" : ", ") + std::string(column.key);
    return "SELECT " + names + " FROM run_series WHERE run_id = ?1 ORDER BY idx";
  }();
  sqlite::Statement select(database, sql);
  select.bind_all(run_id);
  std::vector<Sample> series;
  while (select.step()) {
    Sample sample;
    int c = 0;
    for (const auto& column : engine::schema::sample_fields()) sample.*column.member = select.real(c++);
    series.push_back(sample);
  }
  return series;
}

void write_gamma_pdf(sqlite::Database& database, const std::string& run_id,
                     const engine::GammaHistogram& histogram) {
  sqlite::Statement clear(database, "DELETE FROM run_gamma_pdf WHERE run_id = ?1");
  clear.bind_all(run_id).run();
  sqlite::Statement insert(database,
                           "INSERT INTO run_gamma_pdf (run_id, bin, edge, density) "
                           "VALUES (?1, ?2, ?3, ?4)");
  for (std::size_t k = 0; k < histogram.edges.size(); ++k) {
    insert.reset();
    insert.bind_all(run_id, static_cast<std::int64_t>(k), histogram.edges[k]);
    if (k < histogram.density.size())
      insert.bind(4, histogram.density[k]);
    else
      insert.bind(4, std::nullopt);
    insert.run();
  }
}

engine::GammaHistogram read_gamma_pdf(sqlite::Database& database, const std::string& run_id) {
  sqlite::Statement select(database,
                           "SELECT edge, density FROM run_gamma_pdf WHERE run_id = ?1 ORDER BY bin");
  select.bind_all(run_id);
  engine::GammaHistogram histogram;
  while (select.step()) {
    histogram.edges.push_back(select.real(0));
    if (!select.is_null(1)) histogram.density.push_back(select.real(1));
  }
  return histogram;
}

}  // namespace granular::store::codec
