// The run objects of /runs and /api/runs/{id} (server/http/api_json.cpp).
#include "server/http/api_json.hpp"

#include <gtest/gtest.h>

#include "store/store.hpp"

namespace granular::server {
namespace {

// max_transient_strain 0 turns the truncation off; a run says so by name, finished or not
// (issue 21: the demo ran with it off and nothing on the run page said so).
TEST(ApiJson, EveryRunSaysWhetherItsSteadyStateTestWasOn) {
  store::RunRecord run;
  run.run_id = "1";
  run.parameters.convergence.transient_strain = 1;
  run.parameters.convergence.max_transient_strain = 0;
  EXPECT_EQ(run_json(run).at("steady_test"), false);  // pending: no statistics yet
  engine::RunResults measured;
  measured.status = engine::RunStatus::unconverged;
  measured.strain = 6;
  measured.measuring_start_strain = 1;
  run.state = store::RunState::unconverged;
  run.statistics = measured;
  EXPECT_EQ(run_json(run).at("steady_test"), false);
  run.parameters.convergence.max_transient_strain = 25;
  EXPECT_EQ(run_json(run).at("steady_test"), true);
}

}  // namespace
}  // namespace granular::server
