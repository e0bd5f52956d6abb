// The run status table (engine/schema/run_statuses.hpp): every status round-trips through its
// name, every engine outcome has its row, and the kinds are the ones the store, the scheduler and
// the analysis have always used.
#include "engine/schema/run_statuses.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace granular::engine::schema {
namespace {

// The names of the rows that `kind` selects, in the table's order.
template <class Kind>
std::string names_where(Kind kind) {
  std::string names;
  for (const RunStatusRow& row : run_statuses())
    if (kind(row)) names.append(names.empty() ? "" : " ").append(row.name);
  return names;
}

TEST(RunStatuses, EveryStatusRoundTripsThroughItsName) {
  std::set<std::string> names;
  for (const RunStatusRow& row : run_statuses()) {
    EXPECT_TRUE(names.insert(row.name).second) << row.name;
    EXPECT_FALSE(row.meaning.empty()) << row.name;
    EXPECT_EQ(&run_status(row.state), &row) << row.name;
    EXPECT_EQ(find_run_status(std::string(row.name)), &row) << row.name;
  }
  EXPECT_EQ(names_where([](const RunStatusRow&) { return true; }),
            "pending running converged unconverged unstable overlap_bound failed cancelled");
  EXPECT_EQ(find_run_status("done"), nullptr);  // a campaign status, not a run's
  EXPECT_EQ(find_run_status("Converged"), nullptr);
  EXPECT_EQ(find_run_status(""), nullptr);
}

TEST(RunStatuses, EveryEngineOutcomeHasItsRowAndName) {
  for (RunStatus status : {RunStatus::running, RunStatus::converged, RunStatus::unconverged, RunStatus::unstable,
                           RunStatus::overlap_bound}) {
    const RunStatusRow* row = find_run_status(status);
    ASSERT_NE(row, nullptr) << static_cast<int>(status);
    EXPECT_EQ(row->engine, status);
    EXPECT_STREQ(to_string(status), row->name);
  }
  EXPECT_EQ(names_where([](const RunStatusRow& row) { return row.engine.has_value(); }),
            "running converged unconverged unstable overlap_bound");
  EXPECT_STREQ(to_string(static_cast<RunStatus>(99)), "unknown");
}

TEST(RunStatuses, TheKindsAreTheOnesTheCodeAsksFor) {
  EXPECT_EQ(names_where([](const RunStatusRow& row) { return row.terminal; }),
            "converged unconverged unstable overlap_bound failed cancelled");
  EXPECT_EQ(names_where([](const RunStatusRow& row) { return row.finished; }),
            "converged unconverged unstable overlap_bound failed");
  EXPECT_EQ(names_where([](const RunStatusRow& row) { return row.measured; }), "converged unconverged overlap_bound");
  EXPECT_EQ(names_where([](const RunStatusRow& row) { return row.failure; }), "unstable failed");
  for (const RunStatusRow& row : run_statuses()) {
    EXPECT_TRUE(!row.finished || row.terminal) << row.name;
    EXPECT_TRUE(!row.measured || row.finished) << row.name;
    EXPECT_FALSE(row.measured && row.failure) << row.name;
  }
}

}  // namespace
}  // namespace granular::engine::schema
