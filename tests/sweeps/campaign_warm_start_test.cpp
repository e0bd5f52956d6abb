// A warm-started campaign end to end without the executable: sweep file -> store -> plan ->
// thread-pool runner -> engine, on a real SQLite file, with small cells.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <map>
#include <string>

#include "engine/identity.hpp"
#include "store/store.hpp"
#include "sweeps/campaign_runner.hpp"
#include "sweeps/sweep_file.hpp"
#include "sweeps/thread_pool_runner.hpp"
#include "sweeps/warm_start_handover.hpp"

namespace granular::sweeps {
namespace {

// Two lines (μp 0 and 0.4) of three I each, 40 grains: a few seconds in all.
constexpr const char* kWarmSweep = R"({
  "name": "warm",
  "warm_start": "from_high_I",
  "grid": {"S": [100], "I": [0.1, 0.05, 0.025], "mu_p": [0, 0.4]},
  "system": {"grains": 40, "height": 6, "bulk_margin": 1.5},
  "convergence": {"transient_strain": 0.1, "max_transient_strain": 0, "min_strain": 0.1,
                  "max_strain": 0.3, "rel_tol": 0.01},
  "measure": {"sample_strain": 0.02, "gamma_pdf": false}
})";

class WarmCampaign : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ =
        std::filesystem::temp_directory_path() / ("granular-warm-" + std::to_string(::getpid()));
    std::filesystem::remove_all(directory_);
    std::filesystem::create_directories(directory_);
  }
  void TearDown() override { std::filesystem::remove_all(directory_); }
  std::string path() const { return (directory_ / "warm.db").string(); }

 private:
  std::filesystem::path directory_;
};

// What `granular run` does with a sweep: create (or resume) the campaign, hand over the end
// states earlier campaigns left, plan, and execute on two threads. Returns the campaign's id.
std::int64_t run_campaign(store::SharedStore& shared, const SweepSpec& spec) {
  const auto created = shared.with([&](store::Store& s) {
    auto made = s.create_campaign(spec.name, spec.definition, spec.runs, spec.priority,
                                  spec.warm_start_sources);
    hand_over_finished_sources(s, made.id);
    return made;
  });
  Plan plan(
      describe_runs(shared.with([&](store::Store& s) { return s.runs_of_campaign(created.id); })));
  ProgressBoard board;
  CampaignExecutor executor(shared, created.id, board, {});
  std::atomic<bool> stop{false};
  {
    ThreadPoolRunner pool(
        2, [&](const RunTicket& t, const std::atomic<bool>& flag) { return executor(t, flag); },
        stop);
    drive(plan, pool, [] { return false; });
  }
  EXPECT_FALSE(executor.conflict());
  return created.id;
}

bool has_warm_start_note(store::SharedStore& shared, const std::string& run_id) {
  const auto provenance = shared.with([&](store::Store& s) { return s.provenance_of(run_id); });
  for (const auto& p : provenance)
    if (p.note.rfind("warm start from run ", 0) == 0) return true;
  return false;
}

TEST_F(WarmCampaign, ALineRunsFromHighToLowIAndEachRunRecordsWhereItStarted) {
  const SweepSpec spec = parse_sweep(kWarmSweep);
  ASSERT_EQ(spec.warm_start, WarmStart::from_high_I);
  store::SharedStore shared(store::Store::open(path()));
  const std::int64_t campaign = run_campaign(shared, spec);

  const auto records = shared.with([&](store::Store& s) { return s.runs_of_campaign(campaign); });
  ASSERT_EQ(records.size(), 6u);
  // Per line (μp), by I.
  std::map<double, std::map<double, store::RunRecord>> lines;
  for (const auto& r : records)
    lines[r.parameters.point.friction][r.parameters.point.inertial_number] = r;
  ASSERT_EQ(lines.size(), 2u);
  for (const auto& [friction, line] : lines) {
    ASSERT_EQ(line.size(), 3u);
    const store::RunRecord* source = nullptr;
    for (auto it = line.rbegin(); it != line.rend(); ++it) {  // from high I to low I
      const store::RunRecord& run = it->second;
      EXPECT_TRUE(run.state == store::RunState::converged ||
                  run.state == store::RunState::unconverged)
          << run.run_id << ": " << store::to_string(run.state) << " " << run.message;
      const bool noted = has_warm_start_note(shared, run.run_id);
      if (source == nullptr) {
        // The line's head starts cold, from its packing, under its plain identity.
        EXPECT_TRUE(run.warm_start_from.empty());
        EXPECT_FALSE(noted);
        EXPECT_EQ(run.run_id, engine::run_identity(run.parameters));
      } else {
        EXPECT_EQ(run.warm_start_from, source->run_id) << "mu_p " << friction;
        EXPECT_EQ(run.run_id,
                  engine::warm_start_identity(run.parameters, source->run_id,
                                              source->parameters.convergence.max_strain));
        EXPECT_TRUE(noted) << run.run_id;
        // It started from its source's end state, so not before the source had finished.
        ASSERT_TRUE(run.started_ms && source->finished_ms);
        EXPECT_GE(*run.started_ms, *source->finished_ms);
      }
      source = &run;
    }
  }
}

TEST_F(WarmCampaign, ALineWhoseHeadAnEarlierCampaignFinishedStartsFromItsEndState) {
  // A cold campaign of the line heads alone (I 0.1), then the warm sweep: the heads are shared
  // (same id), not run again, and their kept end states start the I = 0.05 runs.
  std::string heads = kWarmSweep;
  heads.replace(heads.find(R"("warm_start": "from_high_I",)"),
                std::string(R"("warm_start": "from_high_I",)").size(), "");
  heads.replace(heads.find(R"("name": "warm")"), std::string(R"("name": "warm")").size(),
                R"("name": "heads")");
  heads.replace(heads.find("[0.1, 0.05, 0.025]"), std::string("[0.1, 0.05, 0.025]").size(),
                "[0.1]");
  store::SharedStore shared(store::Store::open(path()));
  run_campaign(shared, parse_sweep(heads));
  const std::int64_t warm = run_campaign(shared, parse_sweep(kWarmSweep));
  const auto records = shared.with([&](store::Store& s) { return s.runs_of_campaign(warm); });
  ASSERT_EQ(records.size(), 6u);
  for (const auto& run : records) {
    EXPECT_TRUE(run.state == store::RunState::converged ||
                run.state == store::RunState::unconverged)
        << run.run_id << ": " << store::to_string(run.state) << " " << run.message;
    if (run.parameters.point.inertial_number == 0.1) {
      EXPECT_EQ(run.attempts, 1) << "a line head was run again";
    } else {
      EXPECT_TRUE(has_warm_start_note(shared, run.run_id)) << run.run_id;
    }
  }
}

TEST_F(WarmCampaign, TheSweepOptionIsOffByDefaultAndChecked) {
  std::string cold = kWarmSweep;
  cold.replace(cold.find(R"("warm_start": "from_high_I",)"),
               std::string(R"("warm_start": "from_high_I",)").size(), "");
  const SweepSpec spec = parse_sweep(cold);
  EXPECT_EQ(spec.warm_start, WarmStart::none);
  for (const auto& source : spec.warm_start_sources) EXPECT_FALSE(source.has_value());
  EXPECT_EQ(spec.definition.find("warm_start"), std::string::npos);  // cold definitions unchanged

  std::string bad = kWarmSweep;
  bad.replace(bad.find("from_high_I"), 11, "downwards");
  try {
    parse_sweep(bad);
    FAIL() << "accepted";
  } catch (const SweepError& e) {
    EXPECT_EQ(e.path(), "/warm_start");
    EXPECT_NE(e.rule().find("from_high_I"), std::string::npos) << e.what();
  }
}

TEST_F(WarmCampaign, LinesFromLowIStartAtTheLowestI) {
  std::string up = kWarmSweep;
  up.replace(up.find("from_high_I"), 11, "from_low_I");
  const SweepSpec spec = parse_sweep(up);
  // Grid order: S, then I (0.1, 0.05, 0.025), then μp (0, 0.4): indices 0..5.
  ASSERT_EQ(spec.warm_start_sources.size(), 6u);
  EXPECT_EQ(spec.warm_start_sources[0], std::optional<std::size_t>(2));  // I 0.1 from 0.05, μp 0
  EXPECT_EQ(spec.warm_start_sources[2], std::optional<std::size_t>(4));  // I 0.05 from 0.025
  EXPECT_FALSE(spec.warm_start_sources[4].has_value());                  // I 0.025 starts cold
  EXPECT_EQ(spec.warm_start_sources[1], std::optional<std::size_t>(3));  // the μp 0.4 line
}

}  // namespace
}  // namespace granular::sweeps
