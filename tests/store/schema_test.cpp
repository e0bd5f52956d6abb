// Opening files: new, older schema (migrated, data kept), newer schema, not a database.
#include <cmath>
#include <fstream>
#include <set>

#include "engine/identity.hpp"
#include "engine/schema/parameter_fields.hpp"
#include "engine/schema/run_statuses.hpp"
#include "engine/schema/statistic_fields.hpp"
#include "store/schema.hpp"
#include "store/sqlite.hpp"
#include "store/transitions.hpp"
#include "store_fixture.hpp"

namespace granular::store {
namespace {

using testing::StoreTest;

class Schema : public StoreTest {};

TEST_F(Schema, NewFileGetsTheLatestVersionAndWal) {
  Store store = open();
  EXPECT_EQ(store.schema_version(), latest_schema_version());
  EXPECT_GE(latest_schema_version(), 3);
  sqlite::Database raw(path_, sqlite::Database::Mode::read_only, std::chrono::milliseconds(100));
  sqlite::Statement mode(raw, "PRAGMA journal_mode");
  ASSERT_TRUE(mode.step());
  EXPECT_EQ(mode.text(0), "wal");
}

TEST_F(Schema, VersionOneFileIsMigratedAndKeepsItsData) {
  // A file as the first release wrote it: schema 1, one campaign with one finished run.
  const auto parameters = testing::point(1000, 0.01, 0.4);
  const std::string run_id = engine::run_identity(parameters);
  {
    sqlite::Database raw(path_, sqlite::Database::Mode::read_write_create,
                         std::chrono::milliseconds(100));
    schema::migrate(raw, 1);
    ASSERT_EQ(schema::read_version(raw), 1);
    raw.exec(R"sql(
INSERT INTO campaigns (id, name, definition, status, created_at, updated_at)
VALUES (7, 'old', '{"grid": {}}', 'done', 1, 2);
)sql");
    sqlite::Statement run(raw, R"sql(
INSERT INTO runs (run_id, engine_version, S, I, mu_p, grains, height, polydispersity,
  restitution, kt_over_kn, seed, dt_fraction, bulk_margin, wall_mass_ratio, transient_strain,
  min_strain, max_strain, rel_tol, sample_strain, gamma_pdf, status, cost, strain, created_at,
  updated_at)
VALUES (?1, 'granular-engine-1', 1000, 0.01, 0.4, 500, 25, 0.2, 0.5, 0.5, 1, 0.02, 5, 1, 2, 5,
  20, 0.01, 0.01, 1, 'converged', 1.0, 12.5, 1, 2)
)sql");
    run.bind_all(run_id).run();
    sqlite::Statement link(raw, "INSERT INTO campaign_runs VALUES (7, ?1)");
    link.bind_all(run_id).run();
    sqlite::Statement stats(raw, R"sql(
INSERT INTO run_statistics (run_id, status, message, strain, steps, preparation_steps, mu, mu_err)
VALUES (?1, 'converged', 'ok', 12.5, 1000, 10, 0.3125, 0.0025)
)sql");
    stats.bind_all(run_id).run();
  }
  Store store = open();
  EXPECT_EQ(store.schema_version(), latest_schema_version());
  const auto campaign = store.find_campaign("old");
  ASSERT_TRUE(campaign);
  EXPECT_EQ(campaign->id, 7);
  EXPECT_EQ(campaign->progress.total, 1);
  EXPECT_EQ(campaign->progress.converged, 1);
  const auto run = store.find_run(run_id);
  ASSERT_TRUE(run);
  EXPECT_EQ(run->state, RunState::converged);
  EXPECT_EQ(run->lease_id, 0);  // a column added by migration 3, with its default
  EXPECT_FALSE(run->lease_expires_ms);
  ASSERT_TRUE(run->statistics);
  EXPECT_EQ(run->statistics->mu.mean, 0.3125);
  EXPECT_EQ(run->statistics->mu.error, 0.0025);
  EXPECT_EQ(run->parameters.point.stiffness, 1000);
  // Columns the engine's tables name and schema 1 lacked are completed on open.
  {
    sqlite::Database raw(path_, sqlite::Database::Mode::read_only, std::chrono::milliseconds(100));
    std::set<std::string> statistics, runs;
    sqlite::Statement s(raw, "SELECT name FROM pragma_table_info('run_statistics')");
    while (s.step()) statistics.insert(s.text(0));
    sqlite::Statement r(raw, "SELECT name FROM pragma_table_info('runs')");
    while (r.step()) runs.insert(r.text(0));
    for (const auto& field : engine::schema::statistic_fields()) EXPECT_TRUE(statistics.count(std::string(field.key))) << field.key;
    for (const auto& field : engine::schema::parameter_fields()) EXPECT_TRUE(runs.count(std::string(field.name))) << field.name;
  }
  EXPECT_TRUE(std::isnan(run->statistics->slip));  // not measured by the old engine
  // The tables of migrations 2, 3 and 5 work.
  EXPECT_TRUE(store.save_packing(packing_key(parameters), std::vector<std::byte>(3)));
  store.record_slurm_job({"42", 2, "submitted", "", 0, 0});
  EXPECT_EQ(store.list_slurm_jobs().size(), 1u);
}

TEST_F(Schema, NewerFileIsRefusedWithTheVersions) {
  { open(); }
  {
    sqlite::Database raw(path_, sqlite::Database::Mode::read_write_create,
                         std::chrono::milliseconds(100));
    sqlite::Statement bump(raw, "UPDATE schema_version SET version = ?1");
    bump.bind_all(latest_schema_version() + 1).run();
  }
  try {
    open();
    FAIL() << "a newer file was opened";
  } catch (const BadFileError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("schema version " + std::to_string(latest_schema_version() + 1)),
              std::string::npos) << message;
    EXPECT_NE(message.find("newer"), std::string::npos) << message;
    EXPECT_NE(message.find(path_), std::string::npos) << message;
  }
}

TEST_F(Schema, FileThatIsNotADatabaseIsRefusedClearly) {
  {
    std::ofstream file(path_);
    file << "S,I,mu\n1000,0.01,0.31\n" << std::string(4096, 'x');
  }
  try {
    open();
    FAIL() << "a text file was opened as a database";
  } catch (const BadFileError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(path_), std::string::npos) << message;
    EXPECT_NE(message.find("not a"), std::string::npos) << message;
  }
  EXPECT_THROW(Store::open_read_only(path_), BadFileError);
}

TEST_F(Schema, ForeignSqliteDatabaseIsRefused) {
  {
    sqlite::Database raw(path_, sqlite::Database::Mode::read_write_create,
                         std::chrono::milliseconds(100));
    raw.exec("CREATE TABLE photos (id INTEGER PRIMARY KEY, file TEXT)");
  }
  try {
    open();
    FAIL() << "someone else's database was opened";
  } catch (const BadFileError& error) {
    EXPECT_NE(std::string(error.what()).find("not a granular one"), std::string::npos)
        << error.what();
  }
}

TEST_F(Schema, ReaderRefusesAnUnmigratedFileAndAMissingOne) {
  EXPECT_THROW(Store::open_read_only(path_), BadFileError);  // does not exist
  {
    sqlite::Database raw(path_, sqlite::Database::Mode::read_write_create,
                         std::chrono::milliseconds(100));
    schema::migrate(raw, 2);
  }
  try {
    Store::open_read_only(path_);
    FAIL() << "a reader opened a version-2 file";
  } catch (const BadFileError& error) {
    EXPECT_NE(std::string(error.what()).find("migrate"), std::string::npos) << error.what();
  }
  open();
  EXPECT_EQ(Store::open_read_only(path_).schema_version(), latest_schema_version());
}

// Migration 9 rebuilds the runs table for the overlap_bound state: a version-8 file keeps every
// row and column (one added by complete_columns too), its campaign links and statistics (a DROP
// TABLE with foreign keys on would cascade them away), the index and the change-counter trigger;
// engine-4 runs stored `unstable` at the overlap bound become `overlap_bound`.
TEST_F(Schema, VersionEightFileGetsTheOverlapBoundStateAndKeepsItsRuns) {
  const auto at_bound = testing::point(20, 0.1, 0);
  const auto blew_up = testing::point(20, 0.2, 0);
  const std::string bound_id = engine::run_identity(at_bound), nan_id = engine::run_identity(blew_up);
  const std::string bound_message =
      "overlap 0.51 r beyond the validity bound overlap_limit 0.5 r (of the smaller grain) at S=20, strain 2.8";
  {
    sqlite::Database raw(path_, sqlite::Database::Mode::read_write_create, std::chrono::milliseconds(100));
    schema::migrate(raw, 8);
    raw.exec("ALTER TABLE runs ADD COLUMN column_added_on_open DEFAULT 3.5");
    raw.exec(R"sql(
INSERT INTO campaigns (id, name, definition, status, created_at, updated_at)
VALUES (3, 'soft', '{"grid": {}}', 'done', 1, 2);
)sql");
    for (const auto& [id, message] : {std::pair{bound_id, bound_message},
                                      std::pair{nan_id, std::string("grain 4 has a non-finite position")}}) {
      sqlite::Statement run(raw, R"sql(
INSERT INTO runs (run_id, engine_version, S, I, mu_p, grains, height, polydispersity,
  restitution, kt_over_kn, seed, dt_fraction, bulk_margin, wall_mass_ratio, transient_strain,
  min_strain, max_strain, rel_tol, sample_strain, gamma_pdf, status, message, cost, strain,
  created_at, updated_at)
VALUES (?1, 'granular-engine-4', 20, 0.1, 0, 500, 25, 0.2, 0.5, 0.5, 1, 0.02, 5, 1, 2, 5,
  20, 0.01, 0.01, 1, 'unstable', ?2, 1.0, 2.8, 1, 2)
)sql");
      run.bind_all(id, message).run();
      sqlite::Statement link(raw, "INSERT INTO campaign_runs VALUES (3, ?1)");
      link.bind_all(id).run();
      sqlite::Statement stats(raw, R"sql(
INSERT INTO run_statistics (run_id, status, message, strain, steps, preparation_steps, mu, mu_err)
VALUES (?1, 'unstable', ?2, 2.8, 1000, 10, 0.16, 0.002)
)sql");
      stats.bind_all(id, message).run();
    }
  }
  Store store = open();
  EXPECT_EQ(store.schema_version(), latest_schema_version());
  const auto bound = store.find_run(bound_id), nan = store.find_run(nan_id);
  ASSERT_TRUE(bound && nan);
  EXPECT_EQ(bound->state, RunState::overlap_bound);
  EXPECT_EQ(nan->state, RunState::unstable);
  ASSERT_TRUE(bound->statistics);
  EXPECT_EQ(bound->statistics->status, engine::RunStatus::overlap_bound);
  EXPECT_EQ(bound->statistics->mu.mean, 0.16);
  const auto campaign = store.find_campaign("soft");
  ASSERT_TRUE(campaign);
  EXPECT_EQ(campaign->progress.total, 2);
  EXPECT_EQ(campaign->progress.overlap_bound, 1);
  EXPECT_EQ(campaign->progress.failed, 1);

  sqlite::Database raw(path_, sqlite::Database::Mode::read_write_create, std::chrono::milliseconds(100));
  {
    sqlite::Statement kept(raw, "SELECT column_added_on_open FROM runs WHERE run_id = ?1");
    ASSERT_TRUE(kept.bind_all(bound_id).step());
    EXPECT_EQ(kept.real(0), 3.5);
    sqlite::Statement index(raw, "SELECT count(*) FROM sqlite_master WHERE name IN ('runs_by_status', 'run_changed')");
    ASSERT_TRUE(index.step());
    EXPECT_EQ(index.integer(0), 2);
  }
  // The trigger works on the new table: a run's change moves its campaign's counters.
  const std::int64_t revision = campaign->revision;
  {
    sqlite::Statement touch(raw, "UPDATE runs SET status = 'overlap_bound' WHERE run_id = ?1");
    touch.bind_all(nan_id).run();
  }
  EXPECT_GT(store.find_campaign("soft")->revision, revision);
  // The CHECK is still there for any other name.
  sqlite::Statement bogus(raw, "UPDATE runs SET status = 'exploded' WHERE run_id = ?1");
  EXPECT_THROW(bogus.bind_all(nan_id).run(), StoreError);
}

// A file written before runs recorded their CPU time (no cpu_seconds column): a reader sees its
// runs unmeasured, and a writer's open adds the column, NULL for those runs.
TEST_F(Schema, AFileWithoutCpuSecondsIsReadWithItNullAndGainsItOnAWritersOpen) {
  const auto parameters = testing::point(1000, 0.01, 0.4);
  const std::string run_id = engine::run_identity(parameters);
  {
    sqlite::Database raw(path_, sqlite::Database::Mode::read_write_create, std::chrono::milliseconds(100));
    schema::migrate(raw);
    raw.exec(R"sql(
INSERT INTO campaigns (id, name, definition, status, created_at, updated_at)
VALUES (4, 'before', '{"grid": {}}', 'done', 1, 2);
)sql");
    sqlite::Statement run(raw, R"sql(
INSERT INTO runs (run_id, engine_version, S, I, mu_p, grains, height, polydispersity,
  restitution, kt_over_kn, seed, dt_fraction, bulk_margin, wall_mass_ratio, transient_strain,
  min_strain, max_strain, rel_tol, sample_strain, gamma_pdf, status, cost, strain, created_at,
  updated_at)
VALUES (?1, 'granular-engine-5', 1000, 0.01, 0.4, 500, 25, 0.2, 0.5, 0.5, 1, 0.02, 5, 1, 2, 5,
  20, 0.01, 0.01, 1, 'converged', 1.0, 12.5, 1, 2)
)sql");
    run.bind_all(run_id).run();
    sqlite::Statement link(raw, "INSERT INTO campaign_runs VALUES (4, ?1)");
    link.bind_all(run_id).run();
    raw.exec("ALTER TABLE runs DROP COLUMN cpu_seconds");  // as the file was before it existed
  }
  const auto column_count = [&] {
    sqlite::Database raw(path_, sqlite::Database::Mode::read_only, std::chrono::milliseconds(100));
    sqlite::Statement count(raw, "SELECT count(*) FROM pragma_table_info('runs') WHERE name = 'cpu_seconds'");
    count.step();
    return count.integer(0);
  };
  ASSERT_EQ(column_count(), 0);
  {
    const Store reader = Store::open_read_only(path_);  // the version is the latest: no migration
    const auto run = reader.find_run(run_id);
    ASSERT_TRUE(run);
    EXPECT_FALSE(run->cpu_seconds);
    EXPECT_EQ(reader.find_campaign("before")->cpu_measured_runs, 0);
  }
  EXPECT_EQ(column_count(), 0);  // the reader changed nothing
  Store store = open();
  EXPECT_EQ(column_count(), 1);
  const auto run = store.find_run(run_id);
  ASSERT_TRUE(run);
  EXPECT_FALSE(run->cpu_seconds);  // measured by no one
  const auto campaign = store.find_campaign("before");
  EXPECT_EQ(campaign->cpu_measured_runs, 0);
  EXPECT_EQ(campaign->cpu_seconds, 0);
  sqlite::Database raw(path_, sqlite::Database::Mode::read_only, std::chrono::milliseconds(100));
  sqlite::Statement value(raw, "SELECT cpu_seconds IS NULL FROM runs WHERE run_id = ?1");
  ASSERT_TRUE(value.bind_all(run_id).step());
  EXPECT_EQ(value.integer(0), 1);
}

// The names in a table's (runs, campaigns) `status IN (...)` CHECK, in their order. The
// migrations write that list literally (a file's CHECK changes only by a migration), so it is held
// to the status table here.
std::vector<std::string> status_check(const std::string& path, const std::string& table = "runs") {
  sqlite::Database raw(path, sqlite::Database::Mode::read_only, std::chrono::milliseconds(100));
  sqlite::Statement select(raw, "SELECT sql FROM sqlite_master WHERE type = 'table' AND name = ?1");
  select.bind_all(table);
  if (!select.step()) return {};
  const std::string sql = select.text(0), open = "CHECK (status IN (";
  const std::size_t start = sql.find(open);
  if (start == std::string::npos) return {};
  std::vector<std::string> names;
  std::string name;
  bool quoted = false;
  for (std::size_t k = start + open.size(); k < sql.size() && (quoted || sql[k] != ')'); ++k) {
    if (sql[k] == '\'') {
      if (quoted) names.push_back(name);
      name.clear();
      quoted = !quoted;
    } else if (quoted) {
      name += sql[k];
    }
  }
  return names;
}

TEST_F(Schema, TheRunsStatusCheckListsEveryStatusOfTheTable) {
  std::vector<std::string> table;
  for (const auto& row : engine::schema::run_statuses()) table.emplace_back(row.name);
  { Store store = open(); }
  EXPECT_EQ(status_check(path_), table) << "a new file";
  path_ += ".from-1";
  {
    sqlite::Database raw(path_, sqlite::Database::Mode::read_write_create, std::chrono::milliseconds(100));
    schema::migrate(raw, 1);
  }
  { Store store = open(); }
  EXPECT_EQ(status_check(path_), table) << "a file migrated from schema 1";
}

TEST_F(Schema, TheCampaignsStatusCheckListsEveryStatusOfTheTable) {
  std::vector<std::string> table;
  for (const auto& row : campaign_statuses()) table.emplace_back(row.name);
  { Store store = open(); }
  EXPECT_EQ(status_check(path_, "campaigns"), table);
}

TEST_F(Schema, MigrationsAreNumberedInOrder) {
  int expected = 1;
  for (const auto& step : schema::migrations()) EXPECT_EQ(step.version, expected++);
}

}  // namespace
}  // namespace granular::store
