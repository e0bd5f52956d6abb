#include "store/schema.hpp"

#include <string>

#include "store/store.hpp"

namespace granular::store::schema {

namespace {

// Columns holding results are declared without a type on purpose: a REAL column stores a
// double with no fractional part as an integer on disk, which turns −0.0 into 0; an untyped
// column keeps the value exactly as bound (NaN is bound as its 8 bytes, see sqlite.hpp).
// Timestamps are Unix milliseconds. Seeds and step counts (uint64) are stored as their int64
// bit pattern.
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
    {5, "steady state before measuring (engine 4): max_transient_strain, where measuring began, "
        "the bulk halves' I, the walls' balance, errors of dEp and dH, overlap_limit and the overlaps", R"sql(
-- Runs of older engines measured from transient_strain on: max_transient_strain 0 says so.
ALTER TABLE runs ADD COLUMN max_transient_strain REAL NOT NULL DEFAULT 0;
ALTER TABLE runs ADD COLUMN overlap_limit REAL NOT NULL DEFAULT 0.5;
ALTER TABLE run_statistics ADD COLUMN overlap_max;
ALTER TABLE run_statistics ADD COLUMN overlap_mean;
ALTER TABLE run_statistics ADD COLUMN measuring_start_strain;
ALTER TABLE run_statistics ADD COLUMN dEp_err;
ALTER TABLE run_statistics ADD COLUMN dH_err;
ALTER TABLE run_statistics ADD COLUMN wall_imbalance;
ALTER TABLE run_statistics ADD COLUMN wall_imbalance_err;
ALTER TABLE run_statistics ADD COLUMN I_lower;
ALTER TABLE run_statistics ADD COLUMN I_lower_err;
ALTER TABLE run_statistics ADD COLUMN I_upper;
ALTER TABLE run_statistics ADD COLUMN I_upper_err;
)sql"},
};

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
    sqlite::Transaction transaction(database);
    // Read again inside the write lock: another process may have migrated meanwhile.
    const int version = read_version(database);
    refuse_newer(version);
    if (version >= step.version) continue;
    database.exec(step.sql);
    sqlite::Statement set(database, "UPDATE schema_version SET version = ?1");
    set.bind_all(step.version).run();
    transaction.commit();
  }
}

}  // namespace granular::store::schema
