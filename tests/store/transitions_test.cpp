// The campaign and run state tables (store/transitions.hpp) against the store: every
// (campaign status, action) pair does what the table says or is refused with its reason, and
// every run state moves on each campaign action exactly as the run table says.
#include "store/transitions.hpp"

#include <stdexcept>

#include "engine/identity.hpp"
#include "engine/schema/run_statuses.hpp"
#include "store/sqlite.hpp"
#include "store_fixture.hpp"

namespace granular::store {
namespace {

using testing::point;
using testing::StoreTest;

constexpr RunState kAllRunStates[] = {
    RunState::pending,  RunState::running,       RunState::converged, RunState::unconverged,
    RunState::unstable, RunState::overlap_bound, RunState::failed,    RunState::cancelled};
constexpr CampaignStatus kAllCampaignStatuses[] = {CampaignStatus::active, CampaignStatus::done,
                                                   CampaignStatus::cancelled};
constexpr CampaignAction kAllActions[] = {CampaignAction::submit, CampaignAction::cancel,
                                          CampaignAction::extend, CampaignAction::retry_failed};

RunEvent event_of(CampaignAction action) {
  switch (action) {
    case CampaignAction::submit:
      return RunEvent::submit;
    case CampaignAction::cancel:
      return RunEvent::cancel;
    case CampaignAction::extend:
      return RunEvent::extend;
    case CampaignAction::retry_failed:
      return RunEvent::retry_failed;
  }
  return RunEvent::submit;
}

class Transitions : public StoreTest {
 protected:
  // A fresh store file per case, with campaign "c" of one run at max_strain 20.
  Store fresh(const std::string& name) {
    path_ = (directory_ / (name + ".db")).string();
    Store store = open();
    store.create_campaign("c", "{}", std::vector{point(100, 0.01, 0, 20)});
    return store;
  }
  void set_state(RunState state, std::optional<CampaignStatus> campaign = std::nullopt) {
    sqlite::Database db(path_, sqlite::Database::Mode::read_write_create,
                        std::chrono::milliseconds(1000));
    sqlite::Statement(db, "UPDATE runs SET status = ?1").bind_all(to_string(state)).run();
    if (campaign)
      sqlite::Statement(db, "UPDATE campaigns SET status = ?1")
          .bind_all(to_string(*campaign))
          .run();
  }
  // The action as the CLI and the API call it: submit = the same campaign again, asking for
  // more strain (so that an unconverged run has a reason to run again).
  void act(Store& store, CampaignAction action) {
    const std::int64_t id = store.find_campaign("c")->id;
    switch (action) {
      case CampaignAction::submit:
        store.create_campaign("c", "{}", std::vector{point(100, 0.01, 0, 40)});
        break;
      case CampaignAction::cancel:
        store.cancel_campaign(id);
        break;
      case CampaignAction::extend:
        store.extend_campaign(id, 50);
        break;
      case CampaignAction::retry_failed:
        store.retry_failed_runs(id);
        break;
    }
  }
  std::string run_id() const { return engine::run_identity(point(100, 0.01, 0)); }
};

// 3 statuses x 4 actions: refused ones throw TransitionError with the reason and change nothing;
// allowed ones leave the campaign cancelled (cancel) or following its runs, never a pending
// run in a campaign no one claims from.
TEST_F(Transitions, EveryCampaignEdgeIsDecidedByTheTable) {
  int cases = 0;
  for (CampaignStatus status : kAllCampaignStatuses) {
    for (CampaignAction action : kAllActions) {
      SCOPED_TRACE(std::string(to_string(status)) + " + " + to_string(action));
      Store store = fresh(std::to_string(cases++));
      // done: the run ended unconverged (extend and submit have something to reopen);
      // cancelled: cancelled while done, as in issue 21 item 10, or while active.
      if (status != CampaignStatus::active) set_state(RunState::unconverged, CampaignStatus::done);
      if (status == CampaignStatus::cancelled) {
        set_state(RunState::pending, CampaignStatus::active);
        store.cancel_campaign(store.find_campaign("c")->id);
        set_state(RunState::unconverged);  // the run had finished (a finished campaign cancelled)
      }
      ASSERT_EQ(store.find_campaign("c")->status, status);
      const RunState before = store.find_run(run_id())->state;
      if (!campaign_action_allowed(status, action)) {
        try {
          act(store, action);
          ADD_FAILURE() << "not refused";
        } catch (const TransitionError& e) {
          EXPECT_NE(std::string(e.what()).find("refused: "), std::string::npos) << e.what();
          EXPECT_NE(std::string(e.what()).find("'c'"), std::string::npos) << e.what();
        }
        EXPECT_EQ(store.find_campaign("c")->status, status);
        EXPECT_EQ(store.find_run(run_id())->state, before);
        continue;
      }
      ASSERT_NO_THROW(act(store, action));
      const Campaign after = store.find_campaign("c").value();
      if (action == CampaignAction::cancel) {
        EXPECT_EQ(after.status, CampaignStatus::cancelled);
      } else {
        const bool to_do = after.progress.pending + after.progress.running > 0;
        EXPECT_EQ(after.status, to_do ? CampaignStatus::active : CampaignStatus::done);
      }
      // No dead end: a pending run is always claimable.
      if (after.progress.pending > 0) {
        EXPECT_TRUE(store.claim_next_run({"w", {}, after.id}));
      }
    }
  }
  EXPECT_EQ(cases, static_cast<int>(campaign_edges().size()));
}

TEST_F(Transitions, CancelledCampaignRefusesExtendWithWhatToDo) {
  Store store = fresh("x");
  set_state(RunState::unconverged, CampaignStatus::done);
  const auto id = store.find_campaign("c")->id;
  EXPECT_THROW(store.cancel_campaign(id), TransitionError);  // done: nothing to cancel
  set_state(RunState::pending, CampaignStatus::active);
  store.cancel_campaign(id);
  try {
    store.extend_campaign(id, 50);
    FAIL() << "extend of a cancelled campaign was accepted";
  } catch (const TransitionError& e) {
    EXPECT_NE(std::string(e.what()).find("resume it first"), std::string::npos) << e.what();
  }
  EXPECT_THROW(store.extend_campaign(999, 50), NotFoundError);
}

// Each run state under each campaign action (the campaign active): the run moves where the run
// table says, or stays.
TEST_F(Transitions, EveryRunStateMovesOnlyAlongTheRunTable) {
  int cases = 0;
  for (CampaignAction action : kAllActions) {
    for (RunState state : kAllRunStates) {
      SCOPED_TRACE(std::string(to_string(state)) + " + " + to_string(action));
      Store store = fresh("r" + std::to_string(cases++));
      set_state(state, CampaignStatus::active);
      act(store, action);
      const RunState after = store.find_run(run_id())->state;
      std::optional<RunState> expected;
      for (const RunEdge& edge : run_edges())
        if (edge.from == state && edge.event == event_of(action)) expected = edge.to;
      EXPECT_EQ(to_string(after), to_string(expected.value_or(state)));
      if (after != state) {
        EXPECT_TRUE(run_edge(state, event_of(action), after));
      }
    }
  }
}

// The store's names and kinds of its states are the status table's rows.
TEST(RunStates, NamesAndKindsAreTheStatusTables) {
  ASSERT_EQ(std::size(kAllRunStates), engine::schema::run_statuses().size());
  for (RunState state : kAllRunStates) {
    const auto& row = engine::schema::run_status(state);
    EXPECT_STREQ(to_string(state), row.name);
    EXPECT_EQ(run_state_from_string(row.name), state) << row.name;
    EXPECT_EQ(is_terminal(state), row.terminal) << row.name;
    EXPECT_EQ(run_edge(state, RunEvent::retry_failed, RunState::pending), row.failure) << row.name;
    if (row.engine && row.terminal) {
      EXPECT_EQ(state_of(*row.engine), state) << row.name;
    } else if (row.engine) {
      EXPECT_THROW(state_of(*row.engine), std::invalid_argument) << row.name;
    }
  }
  try {
    run_state_from_string("exploded");
    FAIL() << "an unknown state was read";
  } catch (const StoreError& e) {
    EXPECT_STREQ(e.what(),
                 "unknown run state 'exploded' (pending, running, converged, unconverged, unstable, overlap_bound, "
                 "failed, cancelled)");
  }
}

TEST_F(Transitions, SqlListsComeFromTheTable) {
  EXPECT_EQ(run_states_sql(RunEvent::retry_failed, RunState::pending), "'unstable', 'failed'");
  EXPECT_EQ(run_states_sql(RunEvent::extend, RunState::pending), "'unconverged', 'pending'");
  EXPECT_EQ(run_states_sql(RunEvent::cancel, RunState::cancelled), "'pending'");
  EXPECT_EQ(run_states_sql(RunEvent::cancel, RunState::failed), "NULL");
}

// Submitting a campaign changes no other campaign's revision or updated time (issue 21,
// item 15): the ETag of an unrelated campaign page stays valid.
TEST_F(Transitions, SubmittingACampaignLeavesOtherCampaignsUnchanged) {
  Store store = open();
  store.create_campaign("a", "{}", std::vector{point(100, 0.01, 0)});
  store.create_campaign("b", "{}", std::vector{point(1000, 0.01, 0)});
  const Campaign a = store.find_campaign("a").value();
  const Campaign b = store.find_campaign("b").value();
  advance_clock(5000);
  store.create_campaign("third", "{}", std::vector{point(100, 0.1, 0)});
  store.create_campaign("b", "{}",
                        std::vector{point(1000, 0.01, 0)});  // b resumed: a still unchanged
  // A campaign sharing a's run without asking more of it: a unchanged too.
  store.create_campaign("shares", "{}", std::vector{point(100, 0.01, 0)});
  const Campaign a_after = store.find_campaign("a").value();
  EXPECT_EQ(a_after.revision, a.revision);
  EXPECT_EQ(a_after.results_revision, a.results_revision);
  EXPECT_EQ(a_after.updated_ms, a.updated_ms);
  EXPECT_GE(store.find_campaign("b")->revision, b.revision);
}

}  // namespace
}  // namespace granular::store
