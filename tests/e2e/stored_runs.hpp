#pragma once
// What the end-to-end tests read back from a store file: the runs in one state, over every
// campaign (a run shared by two campaigns once).
#include <set>
#include <string>
#include <vector>

#include "store/store.hpp"

namespace e2e_store {

inline std::vector<granular::store::RunRecord> runs_in_state(const granular::store::Store& store,
                                                             granular::store::RunState state) {
  std::vector<granular::store::RunRecord> runs;
  std::set<std::string> seen;
  for (const auto& campaign : store.list_campaigns())
    for (auto& run : store.runs_of_campaign(campaign.id))
      if (run.state == state && seen.insert(run.run_id).second) runs.push_back(std::move(run));
  return runs;
}

}  // namespace e2e_store
