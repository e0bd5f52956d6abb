// Opening files: new, older schema (migrated, data kept), newer schema, not a database.
#include <fstream>

#include "engine/identity.hpp"
#include "store/schema.hpp"
#include "store/sqlite.hpp"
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
  EXPECT_EQ(campaign->progress.done, 1);
  const auto run = store.find_run(run_id);
  ASSERT_TRUE(run);
  EXPECT_EQ(run->state, RunState::converged);
  EXPECT_EQ(run->lease_id, 0);  // a column added by migration 3, with its default
  EXPECT_FALSE(run->lease_expires_ms);
  ASSERT_TRUE(run->statistics);
  EXPECT_EQ(run->statistics->mu.mean, 0.3125);
  EXPECT_EQ(run->statistics->mu.error, 0.0025);
  EXPECT_EQ(run->parameters.point.stiffness, 1000);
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

TEST_F(Schema, MigrationsAreNumberedInOrder) {
  int expected = 1;
  for (const auto& step : schema::migrations()) EXPECT_EQ(step.version, expected++);
}

}  // namespace
}  // namespace granular::store
