// One run's lifecycle (claimed, executed, settled) against a real store file: every outcome
// settles the run (never left `running`), the provenance says how it started, the live strain
// and μ reach the store while it runs, a run given back and resumed finishes bit-identical
// to one that never stopped, and its thread CPU time is recorded, summed over its claims.
#include "sweeps/run_lifecycle.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "tests/engine/run_fixture.hpp"

namespace granular::sweeps {
namespace {

using engine::testing::small_run;

class RunLifecycleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    directory_ = std::filesystem::temp_directory_path() /
                 ("granular-lifecycle-" + std::to_string(::getpid()) + "-" + info->name());
    std::filesystem::remove_all(directory_);
    std::filesystem::create_directories(directory_);
    store_.emplace(store::Store::open((directory_ / "test.db").string()));
  }
  void TearDown() override {
    store_.reset();
    std::filesystem::remove_all(directory_);
  }

  // A one-run campaign; returns its id.
  std::int64_t campaign_of(const engine::RunParameters& run) {
    return store_->with(
        [&](store::Store& s) { return s.create_campaign("c", "{}", std::vector{run}).id; });
  }
  store::ClaimedRun claim() {
    store::ClaimRequest request;
    request.worker = "test-1";
    auto claimed = store_->with([&](store::Store& s) { return s.claim_next_run(request); });
    EXPECT_TRUE(claimed.has_value());
    return claimed ? std::move(*claimed) : store::ClaimedRun{};
  }
  store::RunRecord record(const std::string& run_id) {
    auto run = store_->with([&](store::Store& s) { return s.find_run(run_id); });
    EXPECT_TRUE(run.has_value());
    return run ? *run : store::RunRecord{};
  }
  std::vector<std::string> notes(const std::string& run_id) {
    std::vector<std::string> out;
    for (const auto& p : store_->with([&](store::Store& s) { return s.provenance_of(run_id); }))
      out.push_back(p.note);
    return out;
  }

  std::filesystem::path directory_;
  std::optional<store::SharedStore> store_;
};

// The simulation run straight through, outside any lifecycle.
engine::RunResults reference_results(const engine::RunParameters& run) {
  engine::Simulation simulation(run);
  engine::testing::run_to_end(simulation);
  return simulation.results();
}

TEST_F(RunLifecycleTest, AFinishedRunIsSettledWithItsResultsBitIdenticalToTheBareSimulation) {
  const auto run = small_run();
  campaign_of(run);
  store::ClaimedRun claimed = claim();
  const std::string id = claimed.lease.run_id;
  const std::atomic<bool> stop = false;
  const auto wall_start = std::chrono::steady_clock::now();
  EXPECT_EQ(execute_claimed_run(*store_, std::move(claimed), stop, {}), ExecuteOutcome::finished);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const auto settled = record(id);
  EXPECT_TRUE(settled.state == store::RunState::converged ||
              settled.state == store::RunState::unconverged)
      << store::to_string(settled.state);
  EXPECT_EQ(notes(id), std::vector<std::string>{"started"});
  // Its thread's CPU time: some, and no more than the wall time of its one thread.
  ASSERT_TRUE(settled.cpu_seconds);
  EXPECT_GT(*settled.cpu_seconds, 0);
  EXPECT_LE(*settled.cpu_seconds, wall * 1 + 1e-3);
  auto stored = store_->with([&](store::Store& s) { return s.load_results(id); });
  ASSERT_TRUE(stored);
  engine::testing::expect_identical(*stored, reference_results(run));
}

TEST_F(RunLifecycleTest, AStoppedRunIsGivenBackAndResumesFromItsCheckpointBitIdentically) {
  // Long enough that the stop lands before the end: one 2000-step chunk is ~0.7 strain here, so
  // the 0.3 strain of small_run could end within the chunk that crosses 0.1.
  auto run = small_run();
  run.convergence.max_strain = 2;
  run.convergence.rel_tol = 0;
  campaign_of(run);
  store::ClaimedRun claimed = claim();
  const std::string id = claimed.lease.run_id;
  // Stopped part-way: after the preparation and some shear.
  std::atomic<bool> stop = false;
  const auto outcome =
      execute_claimed_run(*store_, std::move(claimed), stop, {}, [&](const engine::Progress& p) {
        if (p.strain > 0.1) stop = true;
      });
  EXPECT_EQ(outcome, ExecuteOutcome::interrupted);
  EXPECT_EQ(record(id).state, store::RunState::pending);
  const auto checkpoint = store_->with([&](store::Store& s) { return s.load_checkpoint(id); });
  ASSERT_TRUE(checkpoint);
  EXPECT_GT(checkpoint->strain, 0.1);
  const std::optional<double> first_cpu = record(id).cpu_seconds;
  ASSERT_TRUE(first_cpu);
  EXPECT_GT(*first_cpu, 0);

  stop = false;
  store::ClaimedRun again = claim();
  ASSERT_TRUE(again.checkpoint);
  EXPECT_EQ(execute_claimed_run(*store_, std::move(again), stop, {}), ExecuteOutcome::finished);
  // The resumed claim's CPU time adds to the first's.
  EXPECT_GT(record(id).cpu_seconds.value_or(0), *first_cpu);
  ASSERT_EQ(notes(id).size(), 2u);
  EXPECT_EQ(notes(id)[1], "resumed at strain " + std::to_string(checkpoint->strain));
  auto stored = store_->with([&](store::Store& s) { return s.load_results(id); });
  ASSERT_TRUE(stored);
  engine::testing::expect_identical(*stored, reference_results(run));
}

TEST_F(RunLifecycleTest, ARunOfACancelledCampaignIsGivenBackAsCancelledWithItsCheckpoint) {
  auto run = small_run();
  run.convergence.rel_tol = 0;  // runs to max_strain: the cancellation comes first
  run.convergence.max_strain = 5;
  const auto campaign = campaign_of(run);
  store::ClaimedRun claimed = claim();
  const std::string id = claimed.lease.run_id;
  // Cancelled while it runs: a running run is left to its holder.
  std::atomic<bool> stop = false;
  bool cancelled = false;
  LifecycleOptions options;
  options.live_progress_interval = std::chrono::duration<double>(0);
  const auto outcome = execute_claimed_run(
      *store_, std::move(claimed), stop, options, [&](const engine::Progress& p) {
        if (!cancelled && p.strain > 0.2) {
          store_->with([&](store::Store& s) { return s.cancel_campaign(campaign); });
          cancelled = true;
          EXPECT_EQ(record(id).state, store::RunState::running);
        }
      });
  EXPECT_EQ(outcome, ExecuteOutcome::abandoned);
  const auto settled = record(id);
  EXPECT_EQ(settled.state, store::RunState::cancelled);
  EXPECT_LT(settled.strain, 5);
  const auto checkpoint = store_->with([&](store::Store& s) { return s.load_checkpoint(id); });
  ASSERT_TRUE(checkpoint);  // kept, should the campaign be resumed
  EXPECT_GT(checkpoint->strain, 0.2);
}

TEST_F(RunLifecycleTest, TheStoreSeesTheLiveStrainAndMuOfARunningRun) {
  auto run = small_run();
  run.convergence.rel_tol = 0;
  run.convergence.max_strain = 1;
  campaign_of(run);
  store::ClaimedRun claimed = claim();
  const std::string id = claimed.lease.run_id;
  LifecycleOptions options;
  options.live_progress_interval = std::chrono::duration<double>(0);  // every chunk
  const std::atomic<bool> stop = false;
  // What the store says while the run is running, one chunk behind the simulation.
  double previous_strain = 0, live_strain = 0, live_mu = NAN, previous_mu = NAN;
  bool mu_matches = false;
  execute_claimed_run(*store_, std::move(claimed), stop, options, [&](const engine::Progress& p) {
    const auto now = record(id);
    if (now.state != store::RunState::running) return;
    live_strain = now.strain;
    live_mu = now.live_mu;
    if (std::isfinite(previous_mu) && live_mu == previous_mu && live_strain == previous_strain)
      mu_matches = true;
    previous_strain = p.strain;
    previous_mu = p.mu;
  });
  // The last report before the end is the strain and μ the simulation had then.
  EXPECT_GT(live_strain, 0.5);
  EXPECT_TRUE(mu_matches);
  EXPECT_GT(live_mu, 0.05);  // a sheared frictional packing
  EXPECT_LT(live_mu, 1.0);
  EXPECT_FALSE(record(id).state == store::RunState::running);
}

}  // namespace
}  // namespace granular::sweeps
