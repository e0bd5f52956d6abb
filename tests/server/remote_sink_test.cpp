// A remote worker's run held over HTTP (server/remote_sink.hpp) against an in-process server: its
// thread CPU time reaches the store with its checkpoints and result, summed over its claims, no
// more than the wall time its one thread had.
#include "server/remote_sink.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>

#include "server/work_client.hpp"
#include "sweeps/run_lifecycle.hpp"
#include "tests/server/api_server.hpp"

namespace granular::server {
namespace {

using nlohmann::json;
using testing::ApiTest;
using testing::kSweep;

class RemoteSinkTest : public ApiTest {
 protected:
  // Leases the next run and executes it through a RemoteSink; `stop_at_strain` raises the stop
  // flag once the run passes it (the run is then checkpointed and handed back).
  std::string work_once(WorkClient& client, double stop_at_strain, double& wall_seconds) {
    auto lease = client.lease();
    EXPECT_EQ(lease.reach, Reach::answered) << lease.error;
    EXPECT_TRUE(lease.value);
    if (!lease.value) return "";
    std::optional<store::Checkpoint> checkpoint;
    if (lease.value->has_checkpoint) checkpoint = client.checkpoint_of(lease.value->run_id).value;
    std::atomic<bool> stop = false;
    RemoteSink sink(client, *lease.value, stop, [](const std::string&) {});
    const auto start = std::chrono::steady_clock::now();
    sweeps::execute_claimed_run(lease.value->parameters, std::move(checkpoint), sink, stop, {},
                                [&](const engine::Progress& p) {
                                  if (p.strain > stop_at_strain) stop = true;
                                });
    wall_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return lease.value->run_id;
  }
};

TEST_F(RemoteSinkTest, ARunsCpuTimeReachesTheStoreSummedOverItsClaims) {
  post("/api/campaigns", kSweep, 201);
  WorkClient client("http://127.0.0.1:" + std::to_string(port_), "", "test");
  double wall = 0;
  // Stopped after its first chunk of steps, then resumed from its checkpoint to the end (a claim
  // each).
  const std::string run_id = work_once(client, -1, wall);
  ASSERT_FALSE(run_id.empty());
  const json stopped = get("/api/runs/" + run_id);
  ASSERT_EQ(stopped["status"], "pending") << stopped.dump();
  ASSERT_TRUE(stopped["cpu_seconds"].is_number()) << stopped.dump();
  const double first = stopped["cpu_seconds"].get<double>();
  EXPECT_GT(first, 0);
  std::string resumed;
  while (resumed != run_id) resumed = work_once(client, 1e9, wall);  // the other run may come first
  const json finished = get("/api/runs/" + run_id);
  ASSERT_NE(finished["status"], "pending") << finished.dump();
  ASSERT_TRUE(finished["cpu_seconds"].is_number()) << finished.dump();
  EXPECT_GT(finished["cpu_seconds"].get<double>(), first);
  EXPECT_LE(finished["cpu_seconds"].get<double>(), wall * 1 + 1e-3);  // one thread
}

}  // namespace
}  // namespace granular::server
