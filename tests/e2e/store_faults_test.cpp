// The database file against what can happen to it (issue 21): a read-only medium, a damaged
// file, a second name (symlink) for a file another process runs.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "store/store.hpp"
#include "sweeps/sweep_file.hpp"
#include "tests/e2e/scratch_mount.hpp"
#include "tests/e2e/worker_harness.hpp"

namespace {

namespace fs = std::filesystem;
using namespace worker_harness;

// One run of a second or so.
constexpr const char* kOneRun = R"({"name": "one", "grid": {"S": [1000], "I": [0.1], "mu_p": [0.4]},
  "system": {"grains": 60, "height": 8, "bulk_margin": 2},
  "convergence": {"transient_strain": 0.1, "min_strain": 0.2, "max_strain": 0.4, "rel_tol": 0}})";

std::vector<char> bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Readers need no lock and no write: `campaigns` and `export` read a store on a read-only file
// system and print what they printed before it was made read-only. Both as the writer left the
// folder (with the empty -wal and the -shm that readers leave behind, which SQLite reads
// read-only) and as a copy of the database file alone (where SQLite cannot create the -shm a
// WAL reader needs; it used to fail with "unable to open database file").
TEST(StoreFaults, CampaignsAndExportReadAStoreOnAReadOnlyFileSystem) {
  Workspace w;
  scratch_mount::Tmpfs medium(w.path("medium"), "16m");
  if (!medium.mounted()) GTEST_SKIP() << medium.why_not();
  std::ofstream(w.path("one.json")) << kOneRun;
  const std::string db = medium.path("results.db");
  ASSERT_EQ(wait_for(spawn({"run", w.path("one.json"), "--db", db, "--jobs", "1"},
                           w.path("run.out"), w.path("run.err"))),
            0)
      << slurp(w.path("run.err"));
  const auto read = [&](const std::string& file, const std::string& tag) {
    const int exported =
        wait_for(spawn({"export", "--db", file, "--campaign", "one", "--format", "csv"},
                       w.path(tag + ".csv"), w.path(tag + ".err")));
    const int listed =
        wait_for(spawn({"campaigns", "--db", file}, w.path(tag + ".list"), w.path(tag + ".err")));
    EXPECT_EQ(exported, 0) << tag << ": " << slurp(w.path(tag + ".err"));
    EXPECT_EQ(listed, 0) << tag << ": " << slurp(w.path(tag + ".err"));
  };
  read(db, "before");
  ASSERT_NE(slurp(w.path("before.csv")).find("converged"), std::string::npos)
      << slurp(w.path("before.csv"));
  std::error_code no_wal;
  EXPECT_EQ(fs::file_size(db + "-wal", no_wal), 0u);  // no commit waits in it (or there is none)
  fs::create_directories(medium.path("copy"));
  fs::copy_file(db, medium.path("copy/results.db"));

  ASSERT_TRUE(medium.remount_read_only()) << "cannot remount read-only";
  for (const auto& [file, tag] :
       {std::pair{db, std::string("left")}, {medium.path("copy/results.db"), "copy"}}) {
    read(file, tag);
    EXPECT_EQ(slurp(w.path(tag + ".csv")), slurp(w.path("before.csv"))) << tag;
    EXPECT_EQ(slurp(w.path(tag + ".list")), slurp(w.path("before.list"))) << tag;
  }
  EXPECT_FALSE(fs::exists(medium.path("copy/results.db-shm")));
}

// 200 bytes flipped in a store: `run` and `serve` refuse it at open, name the file and the
// check, exit nonzero, and leave the file as it was (nothing "resumed" from it).
TEST(StoreFaults, ADamagedFileIsRefusedAtOpenNeverResumed) {
  Workspace w;
  const std::string db = w.path("damaged.db");
  {
    granular::store::Store store = granular::store::Store::open(db);
    const auto spec = granular::sweeps::parse_sweep(kSweep, "worker-test");
    store.create_campaign(spec.name, spec.definition, spec.runs, spec.priority,
                          spec.warm_start_sources);
  }
  ASSERT_FALSE(fs::exists(db + "-wal"));
  {
    // The root page of an index that opening and resuming never read: only a check of the whole
    // file finds the damage there (as it did the issue's 200 bytes, which `run` "resumed").
    sqlite3* handle = nullptr;
    ASSERT_EQ(sqlite3_open_v2(db.c_str(), &handle, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
    sqlite3_stmt* query = nullptr;
    sqlite3_prepare_v2(
        handle,
        "SELECT rootpage, (SELECT page_size FROM pragma_page_size) FROM sqlite_master "
        "WHERE name = 'provenance_by_run'",
        -1, &query, nullptr);
    ASSERT_EQ(sqlite3_step(query), SQLITE_ROW);
    const std::int64_t offset =
        (sqlite3_column_int64(query, 0) - 1) * sqlite3_column_int64(query, 1);
    sqlite3_finalize(query);
    sqlite3_close(handle);
    std::fstream file(db, std::ios::in | std::ios::out | std::ios::binary);
    std::vector<char> block(200);
    file.seekg(offset);
    file.read(block.data(), static_cast<std::streamsize>(block.size()));
    for (char& c : block) c = static_cast<char>(~c);
    file.seekp(offset);
    file.write(block.data(), static_cast<std::streamsize>(block.size()));
  }
  const std::vector<char> damaged = bytes_of(db);
  const auto run = wait_at_most(
      spawn({"run", w.sweep(), "--db", db, "--jobs", "1"}, w.path("run.out"), w.path("run.err")),
      std::chrono::seconds(60));
  ASSERT_TRUE(run.has_value());
  EXPECT_EQ(*run, 1) << slurp(w.path("run.err"));
  const std::string error = slurp(w.path("run.err"));
  EXPECT_NE(error.find(db + ": the database file is damaged (PRAGMA quick_check: "),
            std::string::npos)
      << error;
  EXPECT_NE(error.find(".recover"), std::string::npos) << error;
  EXPECT_EQ(slurp(w.path("run.out")).find("resumed"), std::string::npos)
      << slurp(w.path("run.out"));

  const auto serve = wait_at_most(
      spawn({"serve", "--db", db, "--port", std::to_string(free_port()), "--jobs", "1"},
            w.path("serve.out"), w.path("serve.err")),
      std::chrono::seconds(60));
  ASSERT_TRUE(serve.has_value()) << "serve started on a damaged file: "
                                 << slurp(w.path("serve.err"));
  EXPECT_EQ(*serve, 1);
  EXPECT_NE(slurp(w.path("serve.err")).find("quick_check"), std::string::npos)
      << slurp(w.path("serve.err"));
  EXPECT_EQ(bytes_of(db), damaged);
}

// `serve` holds the file; `run` on a symlink to it (or through a symlinked folder) is refused
// and changes nothing, as on the same name (shared_database_test.cpp).
TEST(StoreFaults, RunThroughASymlinkToAServedFileIsRefused) {
  Workspace w;
  Server server(w, 60);  // --jobs 0: the campaign's runs stay pending
  fs::create_symlink(server.db(), w.path("link.db"));
  fs::create_symlink(fs::path(server.db()).parent_path(), w.path("folder-link"));
  for (const std::string& name : {w.path("link.db"), w.path("folder-link") + "/served.db"}) {
    const auto rc = wait_at_most(spawn({"run", w.sweep(), "--db", name, "--jobs", "1"},
                                       w.path("run.out"), w.path("run.err")),
                                 std::chrono::seconds(60));
    ASSERT_TRUE(rc.has_value()) << name;
    EXPECT_EQ(*rc, 1) << name;
    const std::string error = slurp(w.path("run.err"));
    EXPECT_NE(error.find(name + " (the file "), std::string::npos) << error;
    EXPECT_NE(error.find("is in use by granular serve (pid "), std::string::npos) << error;
  }
  EXPECT_EQ(server.get("/api/campaigns/worker-test")["progress"]["pending"], kRuns);
}

}  // namespace
