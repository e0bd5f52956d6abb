// A store's archive (Store::write_archive) and the reads of a file written before a statistic
// column existed (schema::shadow_missing_columns).
#include <sqlite3.h>

#include <cstdlib>

#include "store_fixture.hpp"

namespace granular::store {
namespace {

using testing::all_bits;
using testing::bits;
using testing::point;
using testing::StoreTest;

class Archive : public StoreTest {
 protected:
  // Two runs: one finished (with an end state), one still running with a checkpoint.
  void fill(Store& store) {
    store.create_campaign("c", "{}", std::vector{point(1000, 0.01, 0.4), point(1000, 0.03, 0.4)});
    auto first = store.claim_next_run({"w", {}, {}});
    auto second = store.claim_next_run({"w", {}, {}});
    ASSERT_TRUE(first && second);
    const std::vector<std::byte> state(4096, std::byte{7});
    ASSERT_EQ(store.save_checkpoint(first->lease, 1.0, state), WriteOutcome::stored);
    ASSERT_EQ(store.save_checkpoint(second->lease, 1.0, state), WriteOutcome::stored);
    ASSERT_EQ(store.finish_run(first->lease, testing::distinct_results(3)), WriteOutcome::stored);
    finished_ = first->lease.run_id;
    running_ = second->lease.run_id;
  }
  // The file as an older build wrote it: `sql` (ALTER TABLE ... DROP COLUMN) run on it directly.
  void as_an_older_build_wrote_it(const char* sql) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  }
  std::string finished_, running_;
};

TEST_F(Archive, KeepsTheResultsAndLeavesOutTheEndStatesLeavingTheStoreAsItWas) {
  Store store = open();
  fill(store);
  const std::string archive = (directory_ / "archive.db").string();
  const ArchiveSummary summary = Store::open_read_only(path_).write_archive(archive);
  EXPECT_EQ(summary.dropped_checkpoints, 2);
  EXPECT_EQ(summary.unfinished_runs, 1);
  EXPECT_EQ(summary.dropped_series, 0);
  EXPECT_EQ(summary.bytes, static_cast<std::int64_t>(std::filesystem::file_size(archive)));
  EXPECT_FALSE(std::filesystem::exists(archive + "-wal"));

  const Store read = Store::open_read_only(archive);
  EXPECT_EQ(all_bits(*read.load_results(finished_)), all_bits(*store.load_results(finished_)));
  EXPECT_EQ(read.list_campaigns().size(), 1u);
  EXPECT_FALSE(read.load_checkpoint(finished_));
  EXPECT_FALSE(read.load_checkpoint(running_));
  // The store itself is unchanged.
  EXPECT_TRUE(store.load_checkpoint(running_));
}

// Resumable: the running run keeps its checkpoint (a copy on another machine resumes it there),
// the finished run's end state is left out as before; without it the unfinished run's row says
// it starts over.
TEST_F(Archive, AResumableArchiveKeepsTheUnfinishedRunsCheckpointsOnly) {
  Store store = open();
  fill(store);
  const std::string resumable = (directory_ / "resumable.db").string();
  const ArchiveSummary summary = store.write_archive(resumable, true, true);
  EXPECT_EQ(summary.dropped_checkpoints, 1);
  EXPECT_EQ(summary.kept_checkpoints, 1);
  EXPECT_EQ(summary.unfinished_runs, 1);
  {
    const Store read = Store::open_read_only(resumable);
    EXPECT_FALSE(read.load_checkpoint(finished_));
    const auto kept = read.load_checkpoint(running_);
    ASSERT_TRUE(kept);
    EXPECT_EQ(kept->strain, 1.0);
    EXPECT_EQ(read.find_run(running_)->strain, 1.0);
  }
  const std::string plain = (directory_ / "plain.db").string();
  store.write_archive(plain);
  const Store read = Store::open_read_only(plain);
  EXPECT_FALSE(read.load_checkpoint(running_));
  EXPECT_EQ(read.find_run(running_)->strain, 0);
  EXPECT_EQ(read.find_run(running_)->message, "archived without its checkpoint: starts over");
}

// A run that is still to warm-start from a finished run (the refinement decides a warm start
// from a run that ended before the decision) needs that run's end state where the copy resumes:
// the resumable archive keeps it, a plain archive does not, and once the pending run has its
// starting state the source's end state is left out like any other.
TEST_F(Archive, AResumableArchiveKeepsTheEndStateAPendingWarmStartStillWaitsFor) {
  Store store = open();
  const std::vector runs{point(1000, 0.01, 0.4), point(1000, 0.005, 0.4), point(1000, 0.1, 0.4)};
  const std::vector<std::optional<std::size_t>> sources{std::nullopt, 0, std::nullopt};
  const auto campaign = store.create_campaign("c", "{}", runs, 0, sources);
  // The two cold runs finish (the dependent is held back until it has a starting state);
  // nothing hands it one.
  std::string source = testing::finish_next_with_end_state(
      store, campaign.id, engine::RunStatus::unconverged, 20, std::byte{3});
  std::string other = testing::finish_next_with_end_state(
      store, campaign.id, engine::RunStatus::unconverged, 20, std::byte{3});
  if (store.find_run(source)->parameters.point.inertial_number != 0.01) std::swap(source, other);
  ASSERT_EQ(store.find_run(source)->parameters.point.inertial_number, 0.01);
  const std::string resumable = (directory_ / "resumable.db").string();
  const ArchiveSummary summary = store.write_archive(resumable, false, true);
  EXPECT_EQ(summary.kept_checkpoints, 1);
  EXPECT_EQ(summary.dropped_checkpoints, 1);
  {
    const Store read = Store::open_read_only(resumable);
    const auto kept = read.load_checkpoint(source);
    ASSERT_TRUE(kept) << "the pending warm start would start cold on the resuming machine";
    EXPECT_EQ(kept->data, std::vector<std::byte>(8, std::byte{3}));
    EXPECT_FALSE(read.load_checkpoint(other));
    EXPECT_EQ(read.finished_warm_start_sources(campaign.id), std::vector<std::string>{source});
  }
  const std::string plain = (directory_ / "plain.db").string();
  store.write_archive(plain, false);
  EXPECT_FALSE(Store::open_read_only(plain).load_checkpoint(source));

  // Handed over: the dependent has its own starting state, the source's is no longer needed.
  const auto dependents = store.warm_start_dependents(source);
  ASSERT_EQ(dependents.size(), 1u);
  store.save_start_states(std::vector{
      StartState{dependents[0].run_id, std::vector<std::byte>(8, std::byte{5}), "start", 1}});
  const std::string after = (directory_ / "after.db").string();
  const ArchiveSummary handed = store.write_archive(after, false, true);
  EXPECT_EQ(handed.kept_checkpoints, 1);
  const Store read = Store::open_read_only(after);
  EXPECT_FALSE(read.load_checkpoint(source));
  EXPECT_TRUE(read.load_checkpoint(dependents[0].run_id));
}

TEST_F(Archive, WithoutSeriesLeavesOutTheSamplesAndRefusesAnExistingFile) {
  Store store = open();
  fill(store);
  const std::string archive = (directory_ / "archive.db").string();
  const ArchiveSummary summary = store.write_archive(archive, false);
  EXPECT_GT(summary.dropped_series, 0);
  EXPECT_TRUE(Store::open_read_only(archive).load_results(finished_)->series.empty());
  EXPECT_FALSE(store.load_results(finished_)->series.empty());
  EXPECT_THROW(store.write_archive(archive), StoreError);
}

TEST_F(Archive, AReaderOfAFileWithoutTheNewestStatisticColumnSeesThemAsNotMeasured) {
  {
    Store store = open();
    fill(store);
  }
  // The file as an engine before zeta_fraction wrote it: the column (and its error) dropped.
  as_an_older_build_wrote_it(
      "ALTER TABLE run_statistics DROP COLUMN zeta_fraction; "
      "ALTER TABLE run_statistics DROP COLUMN zeta_fraction_err;");
  const Store read = Store::open_read_only(path_);
  const auto results = read.load_results(finished_);
  ASSERT_TRUE(results);
  EXPECT_TRUE(std::isnan(results->zeta_fraction.mean));
  EXPECT_EQ(bits(results->mu.mean), bits(testing::distinct_results(3).mu.mean));
  EXPECT_TRUE(read.find_run(finished_)->statistics);
}

TEST_F(Archive, AFileWithoutTheNewestColumnsIsArchivedAndTheArchiveHasThem) {
  {
    Store store = open();
    fill(store);
  }
  as_an_older_build_wrote_it(
      "ALTER TABLE runs DROP COLUMN cpu_seconds; "
      "ALTER TABLE run_statistics DROP COLUMN zeta_fraction;");
  // Read only, as `granular archive` reads a store another process is writing.
  const Store read = Store::open_read_only(path_);
  const std::string archive = (directory_ / "archive.db").string();
  read.write_archive(archive, false);
  EXPECT_TRUE(read.load_results(finished_)) << "the source is still readable after the copy";
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(archive.c_str(), &db), SQLITE_OK);
  int columns = 0;
  sqlite3_exec(
      db,
      "SELECT count(*) FROM pragma_table_info('runs') WHERE name = 'cpu_seconds' UNION ALL "
      "SELECT count(*) FROM pragma_table_info('run_statistics') WHERE name = 'zeta_fraction'",
      [](void* total, int, char** values, char**) {
        *static_cast<int*>(total) += std::atoi(values[0]);
        return 0;
      },
      &columns, nullptr);
  sqlite3_close(db);
  EXPECT_EQ(columns, 2) << "the archive lacks a column this build writes";
  const auto results = Store::open_read_only(archive).load_results(finished_);
  ASSERT_TRUE(results);
  EXPECT_TRUE(std::isnan(results->zeta_fraction.mean));
  EXPECT_EQ(bits(results->mu.mean), bits(testing::distinct_results(3).mu.mean));
}

}  // namespace
}  // namespace granular::store
