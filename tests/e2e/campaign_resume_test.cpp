// `granular run` end to end with the real binary: a campaign killed with SIGKILL at random
// moments and resumed, or stopped with SIGTERM and resumed, ends bit-identical to one that ran
// uninterrupted, with every run exactly once.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "store/store.hpp"
#include "tests/e2e/process.hpp"
#include "tests/e2e/stored_runs.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using e2e_process::slurp;
using e2e_process::spawn;
using e2e_process::wait_for;

// Four small runs (N = 150, strain 1.5) that take a few seconds in all.
constexpr const char* kSweep = R"({
  "name": "resume-test",
  "grid": {"S": [1000], "I": [0.05, 0.1], "mu_p": [0, 0.4]},
  "system": {"grains": 150, "height": 12, "seed": 3},
  "convergence": {"transient_strain": 0.5, "min_strain": 0.5, "max_strain": 1.5, "rel_tol": 0.001},
  "measure": {"sample_strain": 0.01, "gamma_pdf": true}
})";

class Workspace {
 public:
  Workspace() {
    dir_ = fs::temp_directory_path() / ("granular_campaign_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(sweep()) << kSweep;
  }
  ~Workspace() { fs::remove_all(dir_); }
  std::string sweep() const { return (dir_ / "sweep.json").string(); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

 private:
  fs::path dir_;
};

int run_to_end(const Workspace& w, const std::string& db) {
  return wait_for(spawn({"run", w.sweep(), "--db", db, "--jobs", "2", "--checkpoint-seconds", "0.2"},
                        w.path("run.out"), w.path("run.err")));
}

// The exported statistics without the clock fields (they differ from run to run).
json exported(const Workspace& w, const std::string& db) {
  fs::remove(w.path("export.json"));  // spawn appends
  int rc = wait_for(spawn({"export", "--db", db, "--campaign", "resume-test", "--format", "json"},
                          w.path("export.json"), w.path("export.err")));
  EXPECT_EQ(rc, 0) << slurp(w.path("export.err"));
  json rows = json::parse(slurp(w.path("export.json")));
  for (auto& row : rows) {
    row.erase("wall_seconds");
    row.erase("particle_steps_per_second");
    row.erase("cpu_seconds");
  }
  return rows;
}

json reference_export(const Workspace& w) {
  EXPECT_EQ(run_to_end(w, w.path("reference.db")), 0) << slurp(w.path("run.err"));
  return exported(w, w.path("reference.db"));
}

// The strain recorded in the store over all runs (checkpoints and results); 0 before the file exists.
double stored_strain(const std::string& db) {
  if (!fs::exists(db)) return 0;
  try {
    auto store = granular::store::Store::open_read_only(db);
    double total = 0;
    for (const auto& campaign : store.list_campaigns())
      for (const auto& run : store.runs_of_campaign(campaign.id)) total += run.strain;
    return total;
  } catch (const std::exception&) {
    return 0;  // the writer may still be creating the schema
  }
}

void expect_every_run_once(const json& rows) {
  std::set<std::string> ids;
  for (const auto& row : rows) ids.insert(row["run_id"].get<std::string>());
  EXPECT_EQ(rows.size(), 4u);
  EXPECT_EQ(ids.size(), rows.size());
  for (const auto& row : rows) EXPECT_NE(row["status"], "running");
}

TEST(SlowCampaignResume, KilledAtRandomMomentsAndResumedEndsBitIdentical) {
  Workspace w;
  // At I 0.05-0.1 the four runs took under a second in all on an idle machine (2026-12-24), and
  // the kills below landed after the campaign had finished; at I 0.01-0.02 it lasts a few seconds.
  std::string slower = kSweep;
  const std::string rates = "\"I\": [0.05, 0.1]";
  slower.replace(slower.find(rates), rates.size(), "\"I\": [0.01, 0.02]");
  std::ofstream(w.sweep()) << slower;
  auto started = std::chrono::steady_clock::now();
  json reference = reference_export(w);
  const double reference_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  expect_every_run_once(reference);

  // Kill at random moments shortly after each session's first new checkpoint, so that each
  // session gets somewhere and several kills land in the middle of the work.
  const std::string db = w.path("killed.db");
  std::mt19937 random(20261215);
  std::uniform_real_distribution<double> delay(0.0, 0.2 * reference_ms);
  int killed_mid_campaign = 0;
  for (int attempt = 0; attempt < 5; ++attempt) {
    pid_t pid = spawn({"run", w.sweep(), "--db", db, "--jobs", "2", "--checkpoint-seconds", "0.2"},
                      w.path("run.out"), w.path("run.err"));
    // Let this session checkpoint something new first, so that every session makes progress.
    const double before = stored_strain(db);
    for (int poll = 0; poll < 400 && stored_strain(db) <= before; ++poll)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(delay(random)));
    kill(pid, SIGKILL);
    if (wait_for(pid) == 128 + SIGKILL) ++killed_mid_campaign;  // it had not finished
  }
  EXPECT_GE(killed_mid_campaign, 2);
  ASSERT_EQ(run_to_end(w, db), 0) << slurp(w.path("run.err"));
  {
    // At least one run continued from a checkpoint rather than starting over.
    auto store = granular::store::Store::open_read_only(db);
    int resumed_from_checkpoint = 0;
    for (const auto& run : store.runs_of_campaign(1))
      for (const auto& record : store.provenance_of(run.run_id))
        if (record.note.rfind("resumed at strain", 0) == 0) ++resumed_from_checkpoint;
    EXPECT_GT(resumed_from_checkpoint, 0);
  }
  json resumed = exported(w, db);
  expect_every_run_once(resumed);
  // Bit-identical: doubles are exported in their shortest round-trip form.
  EXPECT_EQ(resumed.dump(), reference.dump());

  // Running it once more simulates nothing and changes nothing.
  ASSERT_EQ(run_to_end(w, db), 0);
  EXPECT_EQ(exported(w, db).dump(), reference.dump());
  EXPECT_NE(slurp(w.path("run.err")).find("resumed"), std::string::npos);
}

TEST(SlowCampaignResume, SigtermCheckpointsRunningRunsAndExitsCleanly) {
  Workspace w;
  const std::string db = w.path("stopped.db");
  // Frequent checkpoints and polls: on an idle machine a run of this tiny sweep lasts about a second.
  pid_t pid = spawn({"run", w.sweep(), "--db", db, "--jobs", "2", "--checkpoint-seconds", "0.03"},
                    w.path("run.out"), w.path("run.err"));
  // Wait until a run has reached the shear phase and checkpointed (its strain is > 0).
  bool sheared = false;
  for (int poll = 0; poll < 6000 && !sheared; ++poll) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (!fs::exists(db)) continue;
    try {
      auto store = granular::store::Store::open_read_only(db);
      for (const auto& run : e2e_store::runs_in_state(store, granular::store::RunState::running))
        if (run.strain > 0) sheared = true;
    } catch (const std::exception&) {
      // The writer may still be creating the schema.
    }
  }
  ASSERT_TRUE(sheared) << "no run reached the shear phase";
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  EXPECT_EQ(wait_for(pid), 0) << slurp(w.path("run.err"));
  EXPECT_NE(slurp(w.path("run.err")).find("interrupted"), std::string::npos) << slurp(w.path("run.err"));

  {
    auto store = granular::store::Store::open_read_only(db);
    EXPECT_TRUE(e2e_store::runs_in_state(store, granular::store::RunState::running).empty());
    // Every run the stop interrupted (started, given back pending) kept a checkpoint; a run may
    // have been interrupted while still preparing (strain 0), so the strain is not required.
    int interrupted = 0;
    for (const auto& run : e2e_store::runs_in_state(store, granular::store::RunState::pending)) {
      if (run.attempts == 0) continue;
      ++interrupted;
      EXPECT_TRUE(store.load_checkpoint(run.run_id).has_value()) << run.run_id;
    }
    EXPECT_GE(interrupted, 1);
  }

  ASSERT_EQ(run_to_end(w, db), 0) << slurp(w.path("run.err"));
  json resumed = exported(w, db);
  expect_every_run_once(resumed);
  EXPECT_EQ(resumed.dump(), reference_export(w).dump());
}

TEST(SlowCampaignResume, ExtendingUnconvergedRunsEqualsRunningToTheLargerStrainAtOnce) {
  Workspace w;
  const std::string extended = w.path("extended.db");
  ASSERT_EQ(run_to_end(w, extended), 0) << slurp(w.path("run.err"));
  // Reopened (to 2.0, then by `run` to 2.5 before any run goes on) and not yet run on:
  // `export` gives each run's last result, its status that result's, and its state in the store.
  {
    auto store = granular::store::Store::open(extended);
    ASSERT_EQ(store.extend_campaign(store.find_campaign(std::string_view("resume-test"))->id, 2.0),
              4);
  }
  const json reopened = exported(w, extended);
  ASSERT_EQ(reopened.size(), 4u);
  for (const auto& row : reopened) {
    EXPECT_EQ(row["state"], "pending") << row.dump();
    EXPECT_EQ(row["status"], "unconverged") << row.dump();
    EXPECT_LT(row["strain"].get<double>(), 1.6);
  }
  ASSERT_EQ(wait_for(spawn({"run", w.sweep(), "--db", extended, "--jobs", "2", "--extend-max-strain", "2.5"},
                           w.path("run.out"), w.path("run.err"))),
            0)
      << slurp(w.path("run.err"));
  json continued = exported(w, extended);

  std::string longer = kSweep;
  const std::string from = "\"max_strain\": 1.5";
  longer.replace(longer.find(from), from.size(), "\"max_strain\": 2.5");
  std::ofstream(w.sweep()) << longer;
  ASSERT_EQ(run_to_end(w, w.path("direct.db")), 0) << slurp(w.path("run.err"));
  json direct = exported(w, w.path("direct.db"));
  ASSERT_EQ(continued.size(), 4u);
  for (const auto& row : continued) {
    EXPECT_GT(row["strain"].get<double>(), 2.4);
    EXPECT_EQ(row["state"], row["status"]) << row.dump();
  }
  EXPECT_EQ(continued.dump(), direct.dump());
}

TEST(CampaignRun, ABadSweepIsRefusedWithExitTwoAndItsJsonPath) {
  Workspace w;
  std::ofstream(w.path("bad.json")) << R"({"grid": {"S": [100, -5]}})";
  int rc = wait_for(spawn({"run", w.path("bad.json"), "--db", w.path("bad.db")}, w.path("out"), w.path("err")));
  EXPECT_EQ(rc, 2);
  EXPECT_NE(slurp(w.path("err")).find("/grid/S/1: -5 must be in [1, 1e+07]"), std::string::npos) << slurp(w.path("err"));
  EXPECT_FALSE(fs::exists(w.path("bad.db")));  // refused before anything was written
}

}  // namespace
