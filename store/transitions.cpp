// The campaign and run state tables (transitions.hpp) and the look-ups the store decides by.
#include "store/transitions.hpp"

#include <cstddef>
#include <iterator>

namespace granular::store {

namespace {

using enum CampaignStatus;
using enum CampaignAction;

constexpr CampaignStatusRow kCampaignStatuses[] = {
    // status, name, meaning, open, follows runs.
    {active, "active", "a run is left to do (pending or running): workers claim its runs", true, true},
    {cancelled, "cancelled",
     "stopped by the user: its pending runs are cancelled and wait until it is resumed (submitted again)", false,
     false},
    {done, "done", "every run has ended: nothing left to run until extend or retry_failed reopens some", false,
     true},
};

constexpr bool campaign_statuses_in_enum_order() {
  for (std::size_t k = 0; k < std::size(kCampaignStatuses); ++k)
    if (static_cast<std::size_t>(kCampaignStatuses[k].status) != k) return false;
  return true;
}
static_assert(campaign_statuses_in_enum_order(), "to_string(CampaignStatus) indexes the table by status");

constexpr char kResumeFirst[] =
    "the campaign is cancelled: its runs would stay pending; resume it first (the dashboard's "
    "Resume, "
    "POST /api/campaigns/<name>/resume, or `granular run` with its sweep)";

// Every (status, action) pair, allowed or with its reason: no pair is left to chance.
constexpr CampaignEdge kCampaignEdges[] = {
    {active, submit, nullptr},
    {active, cancel, nullptr},
    {active, extend, nullptr},
    {active, retry_failed, nullptr},
    {done, submit, nullptr},
    // Nothing is left to stop; a cancelled campaign that was done would only refuse extend.
    {done, cancel, "the campaign is done (every run has finished): nothing to cancel"},
    {done, extend, nullptr},
    {done, retry_failed, nullptr},
    {cancelled, submit, nullptr},  // resume: its cancelled runs are pending again
    {cancelled, cancel, "the campaign is already cancelled"},
    // Runs reopened here would be pending in a campaign no one claims from (issue 21, item 10).
    {cancelled, extend, kResumeFirst},
    {cancelled, retry_failed, kResumeFirst},
};

constexpr RunEdge kRunEdges[] = {
    // The user's campaign actions.
    {RunState::cancelled, RunEvent::submit, RunState::pending},
    {RunState::unconverged, RunEvent::submit, RunState::pending},  // if it asks for more strain
    {RunState::pending, RunEvent::cancel,
     RunState::cancelled},  // unless another active campaign wants it
    {RunState::unconverged, RunEvent::extend, RunState::pending},  // if max_strain grows
    // A run still to run (or to go on from its checkpoint) gets the larger max_strain too: a
    // second extend before the first's runs have run, or an extend of a resumed campaign.
    {RunState::pending, RunEvent::extend, RunState::pending},
    {RunState::unstable, RunEvent::retry_failed, RunState::pending},
    {RunState::failed, RunEvent::retry_failed, RunState::pending},
    // The scheduler's (leases.cpp; finish and fail in runs.cpp).
    {RunState::pending, RunEvent::claim, RunState::running},
    {RunState::running, RunEvent::claim, RunState::running},  // its lease expired
    {RunState::running, RunEvent::finish, RunState::converged},
    {RunState::running, RunEvent::finish, RunState::unconverged},
    {RunState::running, RunEvent::finish, RunState::unstable},
    {RunState::running, RunEvent::finish, RunState::overlap_bound},
    {RunState::running, RunEvent::fail, RunState::failed},
    {RunState::running, RunEvent::release, RunState::pending},
    {RunState::running, RunEvent::release, RunState::cancelled},  // no active campaign wants it
    {RunState::running, RunEvent::reset, RunState::pending},
};

}  // namespace

const char* to_string(CampaignAction action) {
  switch (action) {
    case submit:
      return "submit";
    case cancel:
      return "cancel";
    case extend:
      return "extend";
    case retry_failed:
      return "retry_failed";
  }
  return "unknown";
}

const char* to_string(RunEvent event) {
  switch (event) {
    case RunEvent::submit:
      return "submit";
    case RunEvent::cancel:
      return "cancel";
    case RunEvent::extend:
      return "extend";
    case RunEvent::retry_failed:
      return "retry_failed";
    case RunEvent::claim:
      return "claim";
    case RunEvent::finish:
      return "finish";
    case RunEvent::fail:
      return "fail";
    case RunEvent::release:
      return "release";
    case RunEvent::reset:
      return "reset";
  }
  return "unknown";
}

std::span<const CampaignStatusRow> campaign_statuses() { return kCampaignStatuses; }

const CampaignStatusRow* find_campaign_status(std::string_view name) {
  for (const CampaignStatusRow& row : kCampaignStatuses)
    if (name == row.name) return &row;
  return nullptr;
}

const char* to_string(CampaignStatus status) {
  const auto index = static_cast<std::size_t>(status);
  return index < std::size(kCampaignStatuses) ? kCampaignStatuses[index].name : "unknown";
}

std::span<const CampaignEdge> campaign_edges() { return kCampaignEdges; }
std::span<const RunEdge> run_edges() { return kRunEdges; }

namespace {

// The reason the table refuses (status, action); nullptr if it allows it.
const char* refusal_of(CampaignStatus status, CampaignAction action) {
  for (const auto& edge : kCampaignEdges)
    if (edge.from == status && edge.action == action) return edge.refusal;
  return "not in the table";
}

}  // namespace

bool campaign_action_allowed(CampaignStatus status, CampaignAction action) {
  return refusal_of(status, action) == nullptr;
}

void require_campaign_action(CampaignStatus status, CampaignAction action,
                             const std::string& campaign) {
  if (const char* refusal = refusal_of(status, action))
    throw TransitionError(std::string(to_string(action)) + " of campaign '" + campaign +
                          "' refused: " + refusal);
}

bool run_edge(RunState from, RunEvent event, RunState to) {
  for (const auto& edge : kRunEdges)
    if (edge.from == from && edge.event == event && edge.to == to) return true;
  return false;
}

std::string run_states_sql(RunEvent event, RunState to) {
  std::string list;
  for (const auto& edge : kRunEdges)
    if (edge.event == event && edge.to == to)
      list.append(list.empty() ? "'" : ", '").append(to_string(edge.from)).append("'");
  return list.empty() ? "NULL" : list;
}

}  // namespace granular::store
