// `granular run`'s plan against a real store: it starts a campaign's runs in the order the store
// claims them (the one scheduling order), whatever the runs' priorities and costs.
#include "sweeps/campaign_runner.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "engine/identity.hpp"
#include "sweeps/cost.hpp"

namespace granular::sweeps {
namespace {

engine::RunParameters point(double S, double I, double mu_p) {
  engine::RunParameters parameters;
  parameters.point = {S, I, mu_p};
  parameters.system.grains = 500;
  parameters.system.height = 25;
  return parameters;
}

TEST(CampaignPlan, StartsRunsInTheStoresClaimOrder) {
  const auto directory =
      std::filesystem::temp_directory_path() / ("granular-plan-" + std::to_string(::getpid()));
  std::filesystem::remove_all(directory);
  std::filesystem::create_directories(directory);
  {
    store::StoreOptions options;
    options.run_cost = scheduling_cost;
    store::Store store = store::Store::open((directory / "test.db").string(), options);
    std::vector<engine::RunParameters> runs;
    for (double S : {100.0, 10000.0})
      for (double I : {0.001, 0.1})
        for (double mu_p : {0.0, 0.4}) runs.push_back(point(S, I, mu_p));
    const auto campaign = store.create_campaign("c", "{}", runs).id;
    // Another campaign raises the priority of two of them.
    store.create_campaign("urgent", "{}",
                          std::vector{point(10000, 0.001, 0.4), point(100, 0.001, 0.0)}, 2);

    std::vector<std::string> planned;
    Plan plan(describe_runs(store.runs_of_campaign(campaign, store::RunListing::by_claim)));
    while (auto ticket = plan.next()) planned.push_back(ticket->id);
    std::vector<std::string> claimed;
    store::ClaimRequest request;
    request.worker = "test";
    request.campaign = campaign;
    while (auto next = store.claim_next_run(request)) claimed.push_back(next->lease.run_id);
    EXPECT_EQ(planned, claimed);
    ASSERT_EQ(planned.size(), 8u);
    EXPECT_EQ(planned[0], engine::run_identity(point(100, 0.001, 0.0)));  // priority 2, the cheaper
    EXPECT_EQ(planned[1], engine::run_identity(point(10000, 0.001, 0.4)));
  }
  std::filesystem::remove_all(directory);
}

}  // namespace
}  // namespace granular::sweeps
