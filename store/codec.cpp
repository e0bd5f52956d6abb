#include "store/codec.hpp"

#include <cmath>
#include <stdexcept>

#include "engine/version.hpp"

namespace granular::store::codec {

namespace {

using engine::RunResults;
using engine::Sample;

struct EstimateColumn {
  const char* name;  // the mean's column; the error's is name + "_err"
  engine::Estimate RunResults::*member;
};
constexpr EstimateColumn kEstimates[] = {
    {"mu", &RunResults::mu},   {"mu_top", &RunResults::mu_top}, {"mu_bot", &RunResults::mu_bot},
    {"mu_bulk", &RunResults::mu_bulk}, {"phi", &RunResults::phi}, {"I", &RunResults::I},
    {"Z", &RunResults::Z},     {"Z_nr", &RunResults::Z_nr},     {"zeta", &RunResults::zeta},
    {"dZ", &RunResults::dZ},   {"dEk", &RunResults::dEk},       {"Ep", &RunResults::Ep},
    {"H", &RunResults::H},     {"non_rattler_fraction", &RunResults::non_rattler_fraction},
    {"I_lower", &RunResults::I_lower}, {"I_upper", &RunResults::I_upper},
};

struct ScalarColumn {
  const char* name;
  double RunResults::*member;
};
constexpr ScalarColumn kScalars[] = {
    {"strain", &RunResults::strain},
    {"dt", &RunResults::dt},
    {"wall_mass", &RunResults::wall_mass},
    {"dEp", &RunResults::dEp},
    {"dH", &RunResults::dH},
    {"dEg", &RunResults::dEg},
    {"dGamma", &RunResults::dGamma},
    {"slip_bottom", &RunResults::slip_bottom},
    {"slip_top", &RunResults::slip_top},
    {"wall_pressure_ratio", &RunResults::wall_pressure_ratio},
    {"energy_balance_residual", &RunResults::energy_balance_residual},
    {"measuring_start_strain", &RunResults::measuring_start_strain},
    {"dEp_err", &RunResults::dEp_err},
    {"dH_err", &RunResults::dH_err},
    {"wall_imbalance", &RunResults::wall_imbalance},
    {"wall_imbalance_err", &RunResults::wall_imbalance_err},
    {"overlap_max", &RunResults::overlap_max},
    {"overlap_mean", &RunResults::overlap_mean},
};

struct SampleColumn {
  const char* name;
  double Sample::*member;
};
constexpr SampleColumn kSampleColumns[] = {
    {"strain", &Sample::strain}, {"mu", &Sample::mu}, {"mu_bulk", &Sample::mu_bulk},
    {"phi", &Sample::phi},       {"Z", &Sample::Z},   {"H", &Sample::H},
    {"Ek", &Sample::Ek},         {"Ep", &Sample::Ep},
};

constexpr const char* kParameterColumns[] = {
    "S",           "I",           "mu_p",            "grains",           "height",
    "polydispersity", "restitution", "kt_over_kn",   "seed",             "dt_fraction",
    "bulk_margin", "wall_mass_ratio", "transient_strain", "min_strain",   "max_strain",
    "rel_tol",     "sample_strain", "gamma_pdf",    "max_transient_strain", "overlap_limit",
};

constexpr const char* kRunStateColumns[] = {
    "status",     "attempts",   "message",    "worker",      "lease_id", "lease_expires",
    "created_at", "updated_at", "started_at", "finished_at", "strain",   "priority",
    "cost",
};

std::string join(std::string_view alias, std::span<const char* const> names) {
  std::string list;
  for (const char* name : names) {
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

std::vector<const char*> statistics_names() {
  std::vector<const char*> names = {"run_id", "status", "message", "steps", "preparation_steps"};
  for (const auto& column : kScalars) names.push_back(column.name);
  return names;
}

std::string statistics_list(std::string_view alias) {
  std::string list = join(alias, statistics_names());
  for (const auto& column : kEstimates) {
    const std::string prefix = alias.empty() ? "" : std::string(alias) + ".";
    list += ", " + prefix + column.name + ", " + prefix + column.name + "_err";
  }
  return list;
}

engine::RunStatus result_status_from(std::string_view text) {
  if (text == "converged") return engine::RunStatus::converged;
  if (text == "unconverged") return engine::RunStatus::unconverged;
  if (text == "unstable") return engine::RunStatus::unstable;
  if (text == "running") return engine::RunStatus::running;
  throw StoreError("unknown result status '" + std::string(text) + "' in run_statistics");
}

const char* result_status_name(engine::RunStatus status) {
  switch (status) {
    case engine::RunStatus::running: return "running";
    case engine::RunStatus::converged: return "converged";
    case engine::RunStatus::unconverged: return "unconverged";
    case engine::RunStatus::unstable: return "unstable";
  }
  return "running";
}

}  // namespace

std::string parameter_columns(std::string_view alias) { return join(alias, kParameterColumns); }

std::string run_columns(std::string_view alias) {
  const std::string prefix = alias.empty() ? "" : std::string(alias) + ".";
  return prefix + "run_id, " + parameter_columns(alias) + ", " + join(alias, kRunStateColumns);
}

engine::RunParameters read_parameters(const sqlite::Statement& row, int first) {
  engine::RunParameters p;
  int c = first;
  p.point.stiffness = row.real(c++);
  p.point.inertial_number = row.real(c++);
  p.point.friction = row.real(c++);
  p.system.grains = static_cast<int>(row.integer(c++));
  p.system.height = row.real(c++);
  p.system.polydispersity = row.real(c++);
  p.system.restitution = row.real(c++);
  p.system.kt_over_kn = row.real(c++);
  p.system.seed = static_cast<std::uint64_t>(row.integer(c++));
  p.system.dt_fraction = row.real(c++);
  p.system.bulk_margin = row.real(c++);
  p.system.wall_mass_ratio = row.real(c++);
  p.convergence.transient_strain = row.real(c++);
  p.convergence.min_strain = row.real(c++);
  p.convergence.max_strain = row.real(c++);
  p.convergence.rel_tol = row.real(c++);
  p.measure.sample_strain = row.real(c++);
  p.measure.gamma_pdf = row.integer(c++) != 0;
  p.convergence.max_transient_strain = row.real(c++);
  p.system.overlap_limit = row.real(c++);
  return p;
}

int read_run(const sqlite::Statement& row, int first, RunRecord& run) {
  int c = first;
  run.run_id = row.text(c++);
  run.parameters = read_parameters(row, c);
  c += static_cast<int>(std::size(kParameterColumns));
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
  return c;
}

void insert_run(sqlite::Database& database, const std::string& run_id,
                const engine::RunParameters& p, int priority, std::int64_t now) {
  static const std::string sql =
      "INSERT INTO runs (run_id, engine_version, " + parameter_columns("") +
      ", status, priority, cost, created_at, updated_at) VALUES (" +
      placeholders(static_cast<int>(std::size(kParameterColumns)) + 7) + ")";
  sqlite::Statement insert(database, sql);
  insert.bind_all(run_id, engine::kEngineVersion, p.point.stiffness, p.point.inertial_number,
                  p.point.friction, p.system.grains, p.system.height, p.system.polydispersity,
                  p.system.restitution, p.system.kt_over_kn,
                  static_cast<std::int64_t>(p.system.seed), p.system.dt_fraction,
                  p.system.bulk_margin, p.system.wall_mass_ratio,
                  p.convergence.transient_strain, p.convergence.min_strain,
                  p.convergence.max_strain, p.convergence.rel_tol, p.measure.sample_strain,
                  p.measure.gamma_pdf ? 1 : 0, p.convergence.max_transient_strain, p.system.overlap_limit, "pending", priority, estimated_cost(p), now, now);
  insert.run();
}

std::string statistics_columns(std::string_view alias) { return statistics_list(alias); }

std::optional<engine::RunResults> read_statistics(const sqlite::Statement& row, int first) {
  int c = first;
  if (row.is_null(c)) return std::nullopt;
  ++c;  // run_id
  RunResults results;
  results.status = result_status_from(row.text(c++));
  results.message = row.text(c++);
  results.steps = static_cast<std::uint64_t>(row.integer(c++));
  results.preparation_steps = static_cast<std::uint64_t>(row.integer(c++));
  for (const auto& column : kScalars) results.*column.member = row.real(c++);
  for (const auto& column : kEstimates) {
    (results.*column.member).mean = row.real(c++);
    (results.*column.member).error = row.real(c++);
  }
  return results;
}

void write_statistics(sqlite::Database& database, const std::string& run_id,
                      const RunResults& results) {
  static const int count = static_cast<int>(statistics_names().size() + 2 * std::size(kEstimates));
  static const std::string sql = "INSERT OR REPLACE INTO run_statistics (" + statistics_list("") +
                                 ") VALUES (" + placeholders(count) + ")";
  sqlite::Statement insert(database, sql);
  int c = 1;
  insert.bind(c++, run_id);
  insert.bind(c++, result_status_name(results.status));
  insert.bind(c++, results.message);
  insert.bind(c++, static_cast<std::int64_t>(results.steps));
  insert.bind(c++, static_cast<std::int64_t>(results.preparation_steps));
  for (const auto& column : kScalars) insert.bind(c++, results.*column.member);
  for (const auto& column : kEstimates) {
    insert.bind(c++, (results.*column.member).mean);
    insert.bind(c++, (results.*column.member).error);
  }
  insert.run();
}

int insert_samples(sqlite::Database& database, const std::string& run_id,
                   std::uint64_t first_index, std::span<const Sample> samples,
                   std::int64_t stride) {
  static const std::string sql = [] {
    std::string names = "run_id, idx";
    for (const auto& column : kSampleColumns) names += std::string(", ") + column.name;
    return "INSERT OR IGNORE INTO run_series (" + names + ") VALUES (" +
           placeholders(2 + static_cast<int>(std::size(kSampleColumns))) + ")";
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
    for (const auto& column : kSampleColumns) insert.bind(c++, samples[k].*column.member);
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
    for (const auto& column : kSampleColumns) names += (names.empty() ? "" : ", ") + std::string(column.name);
    return "SELECT " + names + " FROM run_series WHERE run_id = ?1 ORDER BY idx";
  }();
  sqlite::Statement select(database, sql);
  select.bind_all(run_id);
  std::vector<Sample> series;
  while (select.step()) {
    Sample sample;
    int c = 0;
    for (const auto& column : kSampleColumns) sample.*column.member = select.real(c++);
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
