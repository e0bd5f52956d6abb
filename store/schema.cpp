#include "store/schema.hpp"

#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "engine/schema/parameter_fields.hpp"
#include "engine/schema/statistic_fields.hpp"
#include "store/store.hpp"

namespace granular::store::schema {

namespace {

// Columns holding results are declared without a type on purpose: a REAL column stores a
// double with no fractional part as an integer on disk, which turns −0.0 into 0; an untyped
// column keeps the value exactly as bound (NaN is bound as its 8 bytes, see sqlite.hpp).
// Timestamps are Unix milliseconds. Seeds and step counts (uint64) are stored as their int64
// bit pattern.
void add_overlap_bound_state(sqlite::Database& database);

constexpr Migration kMigrations[] = {
    {1, "campaigns, runs, statistics, series, Γ̇ histogram, checkpoints", R"sql(
CREATE TABLE schema_version (version INTEGER NOT NULL);
INSERT INTO schema_version (version) VALUES (0);

CREATE TABLE campaigns (
  id          INTEGER PRIMARY KEY,
  name        TEXT NOT NULL UNIQUE,
  definition  TEXT NOT NULL,
  status      TEXT NOT NULL CHECK (status IN ('active', 'cancelled', 'done')),
  created_at  INTEGER NOT NULL,
  updated_at  INTEGER NOT NULL
);

CREATE TABLE runs (
  run_id            TEXT PRIMARY KEY,
  engine_version    TEXT NOT NULL,
  S                 REAL NOT NULL,
  I                 REAL NOT NULL,
  mu_p              REAL NOT NULL,
  grains            INTEGER NOT NULL,
  height            REAL NOT NULL,
  polydispersity    REAL NOT NULL,
  restitution       REAL NOT NULL,
  kt_over_kn        REAL NOT NULL,
  seed              INTEGER NOT NULL,
  dt_fraction       REAL NOT NULL,
  bulk_margin       REAL NOT NULL,
  wall_mass_ratio   REAL NOT NULL,
  transient_strain  REAL NOT NULL,
  min_strain        REAL NOT NULL,
  max_strain        REAL NOT NULL,
  rel_tol           REAL NOT NULL,
  sample_strain     REAL NOT NULL,
  gamma_pdf         INTEGER NOT NULL,
  status            TEXT NOT NULL CHECK (status IN ('pending', 'running', 'converged',
                      'unconverged', 'unstable', 'failed', 'cancelled')),
  attempts          INTEGER NOT NULL DEFAULT 0,
  message           TEXT NOT NULL DEFAULT '',
  worker            TEXT NOT NULL DEFAULT '',
  priority          INTEGER NOT NULL DEFAULT 0,
  cost              REAL NOT NULL,
  strain            NOT NULL DEFAULT 0,
  series_stride     INTEGER NOT NULL DEFAULT 1,
  created_at        INTEGER NOT NULL,
  updated_at        INTEGER NOT NULL,
  started_at        INTEGER,
  finished_at       INTEGER
);
CREATE INDEX runs_by_status ON runs (status, priority, cost);

-- Many-to-many: a run shared by two campaigns is simulated once.
CREATE TABLE campaign_runs (
  campaign_id  INTEGER NOT NULL REFERENCES campaigns (id) ON DELETE CASCADE,
  run_id       TEXT NOT NULL REFERENCES runs (run_id) ON DELETE CASCADE,
  PRIMARY KEY (campaign_id, run_id)
) WITHOUT ROWID;
CREATE INDEX campaign_runs_by_run ON campaign_runs (run_id);

-- The latest result of a run: every Estimate as (name, name_err), every scalar of RunResults.
CREATE TABLE run_statistics (
  run_id                   TEXT PRIMARY KEY REFERENCES runs (run_id) ON DELETE CASCADE,
  status                   TEXT NOT NULL,
  message                  TEXT NOT NULL,
  strain, steps INTEGER NOT NULL, preparation_steps INTEGER NOT NULL, dt, wall_mass,
  mu, mu_err, mu_top, mu_top_err, mu_bot, mu_bot_err, mu_bulk, mu_bulk_err,
  phi, phi_err, I, I_err, Z, Z_err, Z_nr, Z_nr_err, zeta, zeta_err, dZ, dZ_err,
  dEk, dEk_err, Ep, Ep_err, H, H_err,
  dEp, dH, dEg, dGamma, slip_bottom, slip_top, wall_pressure_ratio, energy_balance_residual
);

-- Decimated time series: sample idx of RunResults::series, kept when idx % series_stride = 0.
CREATE TABLE run_series (
  run_id  TEXT NOT NULL REFERENCES runs (run_id) ON DELETE CASCADE,
  idx     INTEGER NOT NULL,
  strain, mu, mu_bulk, phi, Z, H, Ek, Ep,
  PRIMARY KEY (run_id, idx)
) WITHOUT ROWID;

-- Histogram of |Γ̇ − γ̇|/γ̇: one row per edge; density of [edge_k, edge_k+1), NULL on the last.
CREATE TABLE run_gamma_pdf (
  run_id   TEXT NOT NULL REFERENCES runs (run_id) ON DELETE CASCADE,
  bin      INTEGER NOT NULL,
  edge     NOT NULL,
  density,
  PRIMARY KEY (run_id, bin)
) WITHOUT ROWID;

-- The latest checkpoint of a run (replaced on every write).
CREATE TABLE checkpoints (
  run_id    TEXT PRIMARY KEY REFERENCES runs (run_id) ON DELETE CASCADE,
  strain    NOT NULL,
  data      BLOB NOT NULL,
  saved_at  INTEGER NOT NULL
);
)sql"},
    {2, "prepared-packing cache and provenance", R"sql(
CREATE TABLE packings (
  id              INTEGER PRIMARY KEY,
  engine_version  TEXT NOT NULL,
  grains          INTEGER NOT NULL,
  height          REAL NOT NULL,
  polydispersity  REAL NOT NULL,
  S               REAL NOT NULL,
  mu_p            REAL NOT NULL,
  seed            INTEGER NOT NULL,
  restitution     REAL NOT NULL,
  kt_over_kn      REAL NOT NULL,
  data            BLOB NOT NULL,
  created_at      INTEGER NOT NULL,
  UNIQUE (engine_version, grains, height, polydispersity, S, mu_p, seed, restitution, kt_over_kn)
);

CREATE TABLE provenance (
  id              INTEGER PRIMARY KEY,
  run_id          TEXT NOT NULL REFERENCES runs (run_id) ON DELETE CASCADE,
  recorded_at     INTEGER NOT NULL,
  code_version    TEXT NOT NULL,
  compiler_flags  TEXT NOT NULL,
  host            TEXT NOT NULL,
  seed            INTEGER NOT NULL,
  note            TEXT NOT NULL
);
CREATE INDEX provenance_by_run ON provenance (run_id, id);
)sql"},
    {3, "worker leases and Slurm jobs (remote workers)", R"sql(
ALTER TABLE runs ADD COLUMN lease_id INTEGER NOT NULL DEFAULT 0;
ALTER TABLE runs ADD COLUMN lease_expires INTEGER;

CREATE TABLE slurm_jobs (
  job_id        TEXT PRIMARY KEY,
  workers       INTEGER NOT NULL,
  state         TEXT NOT NULL,
  detail        TEXT NOT NULL DEFAULT '',
  submitted_at  INTEGER NOT NULL,
  updated_at    INTEGER NOT NULL
);
)sql"},
    {4, "non-rattler fraction (engine 2)", R"sql(
ALTER TABLE run_statistics ADD COLUMN non_rattler_fraction;
ALTER TABLE run_statistics ADD COLUMN non_rattler_fraction_err;
)sql"},
    // The packing key was 8 fields while the preparation also depends on dt_fraction and
    // wall_mass_ratio: the new key is the engine's preparation text (engine/identity.hpp). The
    // old cache is dropped (packings are recomputed on demand).
    {5, "prepared packings keyed by every preparation parameter", R"sql(
DROP TABLE packings;
CREATE TABLE prepared_packings (
  id              INTEGER PRIMARY KEY,
  engine_version  TEXT NOT NULL,
  preparation     TEXT NOT NULL,
  data            BLOB NOT NULL,
  created_at      INTEGER NOT NULL,
  UNIQUE (engine_version, preparation)
);
)sql"},
    // Change counters for conditional reads (ETag/304) and the per-campaign analysis cache.
    // Triggers keep them, so no write path can forget one. revision: anything a campaign page
    // shows changed (a run's row, its statistics, the campaign's own status); results_revision:
    // only what the analysis reads (statistics, Γ̇ histograms, run states, the set of runs).
    {6, "campaign change counters (revision, results_revision)", R"sql(
ALTER TABLE campaigns ADD COLUMN revision INTEGER NOT NULL DEFAULT 0;
ALTER TABLE campaigns ADD COLUMN results_revision INTEGER NOT NULL DEFAULT 0;

CREATE TRIGGER run_changed AFTER UPDATE ON runs BEGIN
  UPDATE campaigns SET revision = revision + 1,
                       results_revision = results_revision + (OLD.status IS NOT NEW.status)
  WHERE id IN (SELECT campaign_id FROM campaign_runs WHERE run_id = NEW.run_id);
END;
CREATE TRIGGER run_statistics_inserted AFTER INSERT ON run_statistics BEGIN
  UPDATE campaigns SET revision = revision + 1, results_revision = results_revision + 1
  WHERE id IN (SELECT campaign_id FROM campaign_runs WHERE run_id = NEW.run_id);
END;
CREATE TRIGGER run_statistics_updated AFTER UPDATE ON run_statistics BEGIN
  UPDATE campaigns SET revision = revision + 1, results_revision = results_revision + 1
  WHERE id IN (SELECT campaign_id FROM campaign_runs WHERE run_id = NEW.run_id);
END;
CREATE TRIGGER run_statistics_deleted AFTER DELETE ON run_statistics BEGIN
  UPDATE campaigns SET revision = revision + 1, results_revision = results_revision + 1
  WHERE id IN (SELECT campaign_id FROM campaign_runs WHERE run_id = OLD.run_id);
END;
-- One bump per histogram written (its first bin), not one per bin.
CREATE TRIGGER run_gamma_pdf_written AFTER INSERT ON run_gamma_pdf WHEN NEW.bin = 0 BEGIN
  UPDATE campaigns SET revision = revision + 1, results_revision = results_revision + 1
  WHERE id IN (SELECT campaign_id FROM campaign_runs WHERE run_id = NEW.run_id);
END;
CREATE TRIGGER campaign_run_linked AFTER INSERT ON campaign_runs BEGIN
  UPDATE campaigns SET revision = revision + 1, results_revision = results_revision + 1
  WHERE id = NEW.campaign_id;
END;
CREATE TRIGGER campaign_run_unlinked AFTER DELETE ON campaign_runs BEGIN
  UPDATE campaigns SET revision = revision + 1, results_revision = results_revision + 1
  WHERE id = OLD.campaign_id;
END;
-- Not recursive: the counters' own UPDATE does not name these columns.
CREATE TRIGGER campaign_changed AFTER UPDATE OF status, name, definition, updated_at ON campaigns
WHEN OLD.status IS NOT NEW.status OR OLD.name IS NOT NEW.name OR OLD.definition IS NOT NEW.definition
  OR OLD.updated_at IS NOT NEW.updated_at
BEGIN
  UPDATE campaigns SET revision = revision + 1 WHERE id = NEW.id;
END;
)sql"},
    {7, "live estimate of mu of a running run", R"sql(
ALTER TABLE runs ADD COLUMN live_mu REAL;
ALTER TABLE runs ADD COLUMN live_mu_err REAL;
)sql"},
    // Runs of older engines measured from transient_strain on: max_transient_strain 0 says so
    // (complete_columns would give them the new default). The new statistics' columns are
    // completed from the statistics table.
    {8,
     "steady state before measuring (engine 4): max_transient_strain and overlap_limit of older "
     "runs",
     R"sql(
ALTER TABLE runs ADD COLUMN max_transient_strain REAL NOT NULL DEFAULT 0;
ALTER TABLE runs ADD COLUMN overlap_limit REAL NOT NULL DEFAULT 0.5;
)sql"},
    // A run that crosses the overlap bound ends `overlap_bound` (engine::RunStatus), no longer
    // `unstable`: the runs table's status CHECK is rebuilt, and engine-4 runs stored `unstable`
    // at the bound (their message names it) are given the state the engine now reports.
    {9, "run state overlap_bound (runs table rebuilt for its CHECK)", "", add_overlap_bound_state},
    // A warm-started run names the run whose sheared end state it starts from, and the max_strain
    // that run was asked to reach (its identity includes both: engine::warm_start_identity).
    {10, "warm start along I: the source run of a warm-started run", R"sql(
ALTER TABLE runs ADD COLUMN warm_start_from TEXT REFERENCES runs (run_id);
ALTER TABLE runs ADD COLUMN warm_start_max_strain REAL;
)sql"},
    // The cost model's rate probe (sweeps/rate_probe.hpp): one row per measured scene; the rows
    // of one probe share machine and measured_at.
    {11, "rate probes of the cost model, per machine and engine version", R"sql(
CREATE TABLE calibrations (
  id              INTEGER PRIMARY KEY,
  host            TEXT NOT NULL,
  cpu_model       TEXT NOT NULL,
  engine_version  TEXT NOT NULL,
  measured_at     INTEGER NOT NULL,
  mu_p            REAL NOT NULL,
  S               REAL NOT NULL,
  I               REAL NOT NULL,
  grains          INTEGER NOT NULL,
  particle_steps  REAL NOT NULL,
  cpu_seconds     REAL NOT NULL,
  wall_seconds    REAL NOT NULL
);
CREATE INDEX calibrations_by_machine ON calibrations (host, cpu_model, engine_version, measured_at);
)sql"},
};

// SQLite cannot change a CHECK constraint in place; its documented procedure
// (sqlite.org/lang_altertable.html#otheralter) is: the table again under a new name with the new
// constraint, copy, drop the old one, rename, and create its indices and triggers again. The new
// table is the file's own CREATE TABLE text with the one list changed, so every column the file
// has (complete_columns adds some) is kept, in its order, for the `SELECT *` copy.
void add_overlap_bound_state(sqlite::Database& database) {
  const auto schema_text = [&](const char* sql) {
    std::vector<std::string> texts;
    sqlite::Statement select(database, sql);
    while (select.step()) texts.push_back(select.text(0));
    return texts;
  };
  const std::vector<std::string> table =
      schema_text("SELECT sql FROM sqlite_master WHERE type = 'table' AND name = 'runs'");
  const std::string old_states = "'unstable', 'failed'";
  const std::string create = "CREATE TABLE runs (";
  if (table.size() != 1 || table[0].rfind(create, 0) != 0 || table[0].find(old_states) == std::string::npos)
    throw BadFileError(database.path() + ": the runs table is not the one schema 8 made; the file is damaged");
  std::string rebuilt = table[0];
  rebuilt.replace(rebuilt.find(old_states), old_states.size(), "'unstable', 'overlap_bound', 'failed'");
  rebuilt.replace(0, create.size(), "CREATE TABLE runs_rebuilt (");
  // Indices and triggers of the table (automatic indices have no SQL: the CREATE TABLE makes them).
  const std::vector<std::string> dependents = schema_text(
      "SELECT sql FROM sqlite_master WHERE tbl_name = 'runs' AND type IN ('index', 'trigger') AND sql IS NOT NULL");
  database.exec(rebuilt.c_str());
  database.exec("INSERT INTO runs_rebuilt SELECT * FROM runs");
  database.exec("DROP TABLE runs");
  database.exec("ALTER TABLE runs_rebuilt RENAME TO runs");
  for (const std::string& sql : dependents) database.exec(sql.c_str());
  database.exec(R"sql(
UPDATE runs SET status = 'overlap_bound'
WHERE status = 'unstable' AND message LIKE '%beyond the validity bound overlap_limit%';
UPDATE run_statistics SET status = 'overlap_bound'
WHERE status = 'unstable' AND message LIKE '%beyond the validity bound overlap_limit%';
)sql");
  sqlite::Statement check(database, "PRAGMA foreign_key_check");
  if (check.step())
    throw BadFileError(database.path() + ": rebuilding the runs table left a row of " + check.text(0) +
                       " without its run; the file is damaged");
}

constexpr int kLatest = static_cast<int>(std::size(kMigrations));

}  // namespace

std::span<const Migration> migrations() { return kMigrations; }

int read_version(sqlite::Database& database) {
  sqlite::Statement tables(database,
                           "SELECT count(*), coalesce(sum(name = 'schema_version'), 0) "
                           "FROM sqlite_master WHERE type = 'table'");
  tables.step();
  const auto table_count = tables.integer(0);
  const bool has_version = tables.integer(1) > 0;
  if (!has_version) {
    if (table_count == 0) return 0;
    throw BadFileError(database.path() +
                       ": a SQLite database but not a granular one (it has tables but no "
                       "schema_version); give a new file name or the right --db");
  }
  sqlite::Statement version(database, "SELECT max(version) FROM schema_version");
  if (!version.step() || version.is_null(0))
    throw BadFileError(database.path() + ": schema_version is empty; the file is damaged");
  return static_cast<int>(version.integer(0));
}

namespace {

std::set<std::string> column_names(sqlite::Database& database, const std::string& table) {
  sqlite::Statement info(database, "SELECT name FROM pragma_table_info('" + table + "')");
  std::set<std::string> names;
  while (info.step()) names.insert(info.text(0));
  return names;
}

// The SQL literal of a parameter's default (RunParameters{}), for rows written before it existed.
std::string default_literal(const engine::schema::ParameterField& field) {
  std::ostringstream out;
  out.precision(17);
  out << engine::schema::value_of(field, engine::RunParameters{});
  return out.str();
}

// A column the tables (engine/schema/) or kRecordedRunColumns name that the file lacks, with the
// value its rows take: a parameter's default (RunParameters{}), NULL for a statistic, a sample or
// a recorded column (not measured).
struct MissingColumn {
  std::string table, name, value;
};

// Nullable columns of `runs` the store records beside the tables' fields, added after schema 11
// the same way (NULL: not recorded): a file gains them on a writer's open and a reader of an
// older file sees them NULL, so that committed archives stay readable with no new schema version
// (a version bump would make every reader refuse them until a writer migrated them).
//   cpu_seconds  the thread CPU seconds a run's simulation used, summed over its claims (each
//                stored checkpoint and the result add what was spent since the holder's previous
//                one); NULL: not measured (a run of an older build or worker)
constexpr const char* kRecordedRunColumns[] = {"cpu_seconds"};

// The missing columns: parameters and recorded columns in `runs`, statistics in
// `run_statistics`, sample columns in `run_series`. Names come from the fixed tables only.
std::vector<MissingColumn> missing_columns(sqlite::Database& database) {
  std::vector<MissingColumn> missing;
  const auto runs = column_names(database, "runs");
  for (const char* name : kRecordedRunColumns)
    if (!runs.count(name)) missing.push_back({"runs", name, "NULL"});
  for (const auto& field : engine::schema::parameter_fields())
    if (!runs.count(std::string(field.name))) missing.push_back({"runs", std::string(field.name), default_literal(field)});
  const auto statistics = column_names(database, "run_statistics");
  for (const auto& field : engine::schema::statistic_fields()) {
    std::vector<std::string> names = {std::string(field.key)};
    if (field.estimate) names.push_back(std::string(field.key) + "_err");
    for (const auto& name : names)
      if (!statistics.count(name)) missing.push_back({"run_statistics", name, "NULL"});
  }
  const auto series = column_names(database, "run_series");
  for (const auto& field : engine::schema::sample_fields())
    if (!series.count(std::string(field.key))) missing.push_back({"run_series", std::string(field.key), "NULL"});
  return missing;
}

// A field added to a table becomes a column of the file, with no migration of its own.
void complete_columns(sqlite::Database& database) {
  for (const MissingColumn& column : missing_columns(database)) {
    std::string sql = "ALTER TABLE " + column.table + " ADD COLUMN " + column.name;
    if (column.value != "NULL") sql += " DEFAULT " + column.value;
    database.exec(sql.c_str());
  }
}

}  // namespace

void shadow_missing_columns(sqlite::Database& database) {
  std::map<std::string, std::string> views;  // table -> its TEMP view's extra columns
  for (const MissingColumn& column : missing_columns(database))
    views[column.table] += ", " + column.value + " AS " + column.name;
  // A TEMP view is searched before the main schema by every unqualified name, and a read-only
  // (even immutable) connection may create one: its own temporary schema is not the file.
  for (const auto& [table, extra] : views) {
    const std::string sql = "CREATE TEMP VIEW " + table + " AS SELECT *" + extra + " FROM main." + table;
    database.exec(sql.c_str());
  }
}

void drop_shadows(sqlite::Database& database) {
  // By the temporary schema's own list: with the views in place, the tables' columns look complete.
  std::vector<std::string> views;
  {
    sqlite::Statement list(database, "SELECT name FROM temp.sqlite_master WHERE type = 'view'");
    while (list.step()) views.push_back(list.text(0));
  }
  for (const std::string& view : views) {
    const std::string sql = "DROP VIEW temp." + view;
    database.exec(sql.c_str());
  }
}

namespace {

// Foreign-key enforcement off for the lifetime of the guard (when `active`).
class ForeignKeysOff {
 public:
  ForeignKeysOff(sqlite::Database& database, bool active) : database_(database), active_(active) {
    if (active_) database_.exec("PRAGMA foreign_keys = OFF");
  }
  ~ForeignKeysOff() {
    if (active_) sqlite3_exec(database_.handle(), "PRAGMA foreign_keys = ON", nullptr, nullptr, nullptr);
  }
  ForeignKeysOff(const ForeignKeysOff&) = delete;
  ForeignKeysOff& operator=(const ForeignKeysOff&) = delete;

 private:
  sqlite::Database& database_;
  bool active_;
};

}  // namespace

void migrate(sqlite::Database& database, int target) {
  if (target < 0) target = kLatest;
  const auto refuse_newer = [&](int version) {
    if (version > kLatest)
      throw BadFileError(database.path() + ": schema version " + std::to_string(version) +
                         " is newer than this build knows (" + std::to_string(kLatest) +
                         "); use a newer granular to open it");
  };
  const int found = read_version(database);
  refuse_newer(found);
  for (const Migration& step : kMigrations) {
    if (step.version <= found) continue;
    if (step.version > target) break;
    // PRAGMA foreign_keys is a no-op inside a transaction: switched off before, on again after.
    ForeignKeysOff foreign_keys_off(database, step.rebuild != nullptr);
    sqlite::Transaction transaction(database);
    // Read again inside the write lock: another process may have migrated meanwhile.
    const int version = read_version(database);
    refuse_newer(version);
    if (version >= step.version) continue;
    database.exec(step.sql);
    if (step.rebuild) step.rebuild(database);
    sqlite::Statement set(database, "UPDATE schema_version SET version = ?1");
    set.bind_all(step.version).run();
    transaction.commit();
  }
  if (target < kLatest) return;
  sqlite::Transaction transaction(database);
  complete_columns(database);
  transaction.commit();
}

}  // namespace granular::store::schema
