#pragma once
// The life of a campaign and of a run as one table: which action may move which state where.
// The store decides every campaign action (submit, cancel, extend, retry-failed) and every
// run state change those actions make from these tables, so an action the table does not
// allow is refused (TransitionError, HTTP 409) instead of leaving runs no one will start.
#include <span>
#include <string>
#include <string_view>

#include "store/errors.hpp"
#include "store/store.hpp"

namespace granular::store {

// The one table of campaign statuses, in the order of CampaignStatus: the name stored in the
// campaigns table (whose SQL CHECK, written by migration 1, tests/store/schema_test.cpp holds to
// this table), printed by the CLI and served by the API, and what it means.
struct CampaignStatusRow {
  CampaignStatus status;
  const char* name;
  std::string_view meaning;  // one line
  // Runs are left to do and workers claim them.
  bool open;
  // The status follows the campaign's runs (open while a run is left to do, else not:
  // refresh_campaign); false for a status only the user's action leaves (resume).
  bool follows_runs;
};
std::span<const CampaignStatusRow> campaign_statuses();
// The row of a name; nullptr when no status has it.
const CampaignStatusRow* find_campaign_status(std::string_view name);

// What a user (CLI, API, dashboard) asks of a campaign. submit: create it, or resume it with the
// same name and definition (`granular run` again, POST /api/campaigns again).
enum class CampaignAction { submit, cancel, extend, retry_failed };
const char* to_string(CampaignAction action);

// What moves a run: the user's campaign actions (submit, cancel, extend, retry_failed) and the
// scheduler's (claim, finish, fail, release, reset: the lease life in leases.cpp,
// finish and fail in runs.cpp).
enum class RunEvent { submit, cancel, extend, retry_failed, claim, finish, fail, release, reset };
const char* to_string(RunEvent event);

// A campaign action from a status: allowed (refusal empty) or refused with the reason shown to
// the user. After an allowed submit/extend/retry_failed the campaign is active while a run is
// left to do, else done (it follows its runs); after cancel it is cancelled.
struct CampaignEdge {
  CampaignStatus from;
  CampaignAction action;
  const char* refusal;  // nullptr: allowed
};
std::span<const CampaignEdge> campaign_edges();

// A run state change an event may make. Any (from, event) pair not listed leaves the run as it is.
struct RunEdge {
  RunState from;
  RunEvent event;
  RunState to;
};
std::span<const RunEdge> run_edges();

// The edge for (status, action); throws TransitionError naming the campaign and the reason if it
// is refused.
void require_campaign_action(CampaignStatus status, CampaignAction action,
                             const std::string& campaign);
bool campaign_action_allowed(CampaignStatus status, CampaignAction action);
// True if the table moves `from` to `to` on `event`.
bool run_edge(RunState from, RunEvent event, RunState to);
// The states `event` moves to `to`, as an SQL list for `status IN (...)`: e.g. "'unstable',
// 'failed'".
std::string run_states_sql(RunEvent event, RunState to);

}  // namespace granular::store
