// The cost model's calibrations: rate probes per machine, and the timings of finished runs.
#include "engine/identity.hpp"
#include "engine/version.hpp"
#include "store_fixture.hpp"

namespace granular::store {
namespace {

using testing::point;
using testing::StoreTest;

class Calibrations : public StoreTest {};

RateProbeRecord probe_of(const MachineIdentity& machine, double rate) {
  return RateProbeRecord{machine, 0,
                         {RateMeasurement{0.0, 1000, 0.01, 500, rate, 1.0, 1.5},
                          RateMeasurement{0.4, 50, 0.01, 500, rate / 2, 1.0, 1.25}}};
}

TEST_F(Calibrations, TheNewestProbeOfTheSameMachineAndEngineIsRead) {
  Store store = open();
  const MachineIdentity here{"vm", "Some CPU @ 2 GHz", engine::kEngineVersion};
  EXPECT_FALSE(store.latest_rate_probe(here));
  store.record_rate_probe(probe_of(here, 1e7));
  advance_clock(1000);
  store.record_rate_probe(probe_of(here, 3e7));
  const auto latest = store.latest_rate_probe(here);
  ASSERT_TRUE(latest);
  EXPECT_EQ(latest->measured_ms, now_->load());
  ASSERT_EQ(latest->measurements.size(), 2u);  // the newest probe's rows only
  const RateMeasurement& m = latest->measurements[0];
  EXPECT_EQ(m.particle_steps, 3e7);
  EXPECT_EQ(m.S, 1000);
  EXPECT_EQ(m.grains, 500);
  EXPECT_EQ(m.wall_seconds, 1.5);
  EXPECT_EQ(latest->measurements[1].mu_p, 0.4);
  // another host, CPU or engine has no calibration
  MachineIdentity other_host = here, other_cpu = here, other_engine = here;
  other_host.host = "node7";
  other_cpu.cpu_model = "Another CPU";
  other_engine.engine_version = "granular-engine-1";
  for (const auto& other : {other_host, other_cpu, other_engine}) EXPECT_FALSE(store.latest_rate_probe(other));
}

TEST_F(Calibrations, FinishedRunTimingsAreThisEnginesRunsClaimedOnceOnThisHostWithTheirCpuTime) {
  Store store = open();
  const auto a = point(1000, 0.01, 0.4), b = point(100, 0.1, 0), unfinished = point(100, 0.01, 0);
  store.create_campaign("c", "{}", std::vector{a, b, unfinished});
  const auto finish = [&](const std::string& host, std::uint64_t steps, double cpu_seconds) {
    auto claimed = store.claim_next_run({"w", {}, {}});
    EXPECT_TRUE(claimed);
    store.add_provenance(claimed->lease.run_id, {"v", "f", host, 1, "started", 0});
    advance_clock(2500);
    engine::RunResults results;
    results.status = engine::RunStatus::converged;
    results.strain = 7;
    results.steps = steps;
    results.preparation_steps = 10;
    EXPECT_EQ(store.finish_run(claimed->lease, results, {}, cpu_seconds), WriteOutcome::stored);
    return claimed->lease.run_id;
  };
  // the first measured its CPU time, the second did not (an older build's worker)
  const std::string first = finish("vm", 1000, 1.25), second = finish("elsewhere", 2000, 0);
  const auto timings = store.finished_run_timings(engine::kEngineVersion, "vm");
  ASSERT_EQ(timings.size(), 1u);
  EXPECT_EQ(timings[0].run_id, first);
  EXPECT_EQ(timings[0].steps, 1000u);
  EXPECT_EQ(timings[0].preparation_steps, 10u);
  EXPECT_EQ(timings[0].strain, 7);
  EXPECT_EQ(timings[0].finished_ms - timings[0].started_ms, 2500);
  EXPECT_EQ(timings[0].cpu_seconds, 1.25);
  EXPECT_FALSE(timings[0].warm_started);
  EXPECT_EQ(timings[0].campaigns.size(), 1u);
  EXPECT_EQ(engine::run_identity(timings[0].parameters), first);
  const auto elsewhere = store.finished_run_timings(engine::kEngineVersion, "elsewhere");
  ASSERT_EQ(elsewhere.size(), 1u);
  EXPECT_EQ(elsewhere[0].run_id, second);
  EXPECT_FALSE(elsewhere[0].cpu_seconds);
  EXPECT_TRUE(store.finished_run_timings("granular-engine-1", "vm").empty());
}

}  // namespace
}  // namespace granular::store
