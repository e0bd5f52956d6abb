// One transaction per logical write: a failure half-way leaves the file as it was.
#include <stdexcept>

#include "engine/identity.hpp"
#include "store/sqlite.hpp"
#include "store_fixture.hpp"

namespace granular::store {
namespace {

using testing::point;
using testing::StoreTest;

class Transactions : public StoreTest {};

TEST_F(Transactions, TransactionRollsBackWhenLeftByAnException) {
  sqlite::Database db(path_, sqlite::Database::Mode::read_write_create,
                      std::chrono::milliseconds(100));
  db.exec("CREATE TABLE t (x INTEGER)");
  try {
    sqlite::Transaction transaction(db);
    sqlite::Statement insert(db, "INSERT INTO t VALUES (?1)");
    insert.bind_all(1).run();
    throw std::runtime_error("disk full, say");
  } catch (const std::runtime_error&) {
  }
  {
    sqlite::Transaction transaction(db);
    sqlite::Statement insert(db, "INSERT INTO t VALUES (?1)");
    insert.bind_all(2).run();
    transaction.commit();
  }
  sqlite::Statement rows(db, "SELECT group_concat(x) FROM t");
  rows.step();
  EXPECT_EQ(rows.text(0), "2");
}

TEST_F(Transactions, CampaignFailingHalfWayLeavesNothingBehind) {
  Store store = open();
  {
    // Make the third link of any campaign fail, after the campaign row and two runs are in.
    sqlite::Database raw(path_, sqlite::Database::Mode::read_write_create,
                         std::chrono::milliseconds(1000));
    raw.exec(R"sql(
CREATE TRIGGER third_link_fails BEFORE INSERT ON campaign_runs
WHEN (SELECT count(*) FROM campaign_runs) >= 2
BEGIN SELECT RAISE(ABORT, 'injected failure'); END
)sql");
  }
  const std::vector<engine::RunParameters> runs = {point(100, 0.01, 0), point(100, 0.1, 0),
                                                   point(1000, 0.01, 0)};
  EXPECT_THROW(store.create_campaign("half", "{}", runs), StoreError);
  EXPECT_FALSE(store.find_campaign("half"));
  EXPECT_TRUE(store.list_campaigns().empty());
  for (const auto& run : runs) EXPECT_FALSE(store.find_run(engine::run_identity(run)));
  // The store still works after the rollback.
  const auto created = store.create_campaign("two", "{}", std::span(runs).first(2));
  EXPECT_EQ(created.runs, 2);
}

TEST_F(Transactions, RefusedResultChangesNothing) {
  Store store = open();
  store.create_campaign("c", "{}", std::vector{point(100, 0.01, 0)});
  const auto claimed = store.claim_next_run({"w", {}, {}});
  ASSERT_TRUE(claimed);
  auto results = testing::distinct_results(1);
  results.gamma_pdf.density.pop_back();  // edges no longer bins + 1
  EXPECT_THROW(store.finish_run(claimed->lease, results), std::invalid_argument);
  const auto run = store.find_run(claimed->lease.run_id);
  EXPECT_EQ(run->state, RunState::running);
  EXPECT_FALSE(run->statistics);
}

}  // namespace
}  // namespace granular::store
