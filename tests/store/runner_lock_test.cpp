// The one-process lock guards the database file, whatever path names it (issue 21): through a
// symlink to the file, a symlinked folder or a relative path, the second holder is refused.
#include "store/runner_lock.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <optional>
#include <string>

#include "store_fixture.hpp"

namespace granular::store {
namespace {

namespace fs = std::filesystem;

class RunnerLockTest : public testing::StoreTest {
 protected:
  // The message of the refusal, or none if the lock was taken.
  static std::optional<std::string> refusal(const std::string& path) {
    try {
      RunnerLock lock = RunnerLock::acquire(path, "second");
      return std::nullopt;
    } catch (const InUseError& e) {
      return std::string(e.what());
    }
  }
};

TEST_F(RunnerLockTest, EveryNameOfTheFileFindsTheSameLock) {
  const RunnerLock first = RunnerLock::acquire(path_, "granular serve");
  fs::create_symlink(path_, directory_ / "link.db");
  fs::create_symlink(directory_, directory_ / "folder-link");
  fs::create_directories(directory_ / "sub");
  for (const fs::path& other : {directory_ / "link.db", directory_ / "folder-link" / "test.db",
                                directory_ / "sub" / ".." / "test.db"}) {
    const auto refused = refusal(other.string());
    ASSERT_TRUE(refused) << other << " took the lock of " << path_;
    EXPECT_NE(refused->find("is in use by granular serve (pid " + std::to_string(getpid()) + ")"),
              std::string::npos)
        << *refused;
    EXPECT_NE(refused->find("(the file " + fs::canonical(path_).string() + ")"), std::string::npos)
        << *refused;
  }
  // A relative path from inside the folder, too.
  const fs::path here = fs::current_path();
  fs::current_path(directory_);
  const auto relative = refusal("test.db");
  fs::current_path(here);
  EXPECT_TRUE(relative);
}

TEST_F(RunnerLockTest, ADanglingSymlinkCreatesItsTargetAndLocksIt) {
  fs::create_symlink(directory_ / "later.db", directory_ / "link.db");
  const RunnerLock first = RunnerLock::acquire((directory_ / "link.db").string(), "first");
  EXPECT_TRUE(fs::exists(directory_ / "later.db"));
  EXPECT_TRUE(fs::exists(directory_ / "later.db.lock"));
  EXPECT_TRUE(refusal((directory_ / "later.db").string()));
}

TEST_F(RunnerLockTest, ReleasedWhenTheHolderEnds) {
  { const RunnerLock first = RunnerLock::acquire(path_, "first"); }
  fs::create_symlink(path_, directory_ / "link.db");
  EXPECT_FALSE(refusal((directory_ / "link.db").string()));
  // The lock file stays (it holds no state); the empty database file opens as a database.
  EXPECT_NO_THROW(Store::open(path_));
}

}  // namespace
}  // namespace granular::store
