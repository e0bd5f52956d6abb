#pragma once
// The one process that executes the local runs of a database file (`granular run` or `granular
// serve`). Local runs hold no expiring lease, and such a process gives the runs left `running`
// back when it starts (reset_interrupted_runs): a second one on the same file would take over
// the first one's runs and execute them twice. So the second one refuses to start.
//
// The lock is flock(2) on "<real path of the db>.lock": the kernel releases it when the process
// ends, even when it is killed, so a crash never leaves a stale lock. It guards the file, not
// the name given on the command line: the path is resolved (realpath: symlinks to the file or
// to a folder on the way, relative paths, "..") before ".lock" is appended, so every name of
// the file finds the same lock file, next to the file where SQLite keeps its -wal and -shm
// (SQLite resolves symlinks the same way). A bind mount reaches the same lock file too. Hard
// links are out: SQLite itself cannot share one database between two names of it (each name
// would get its own -wal), see https://sqlite.org/howtocorrupt.html §2.4.
//
// Why not lock the database file itself: SQLite locks it with fcntl(2) record locks, and POSIX
// drops all of a process's record locks on a file when any descriptor of that file is closed,
// so a descriptor of ours on the database would silently undo SQLite's own locks when closed;
// and where flock(2) is emulated with fcntl(2) (NFS) the two would collide. A separate file
// shares neither problem.
//
// Readers (`granular campaigns`, `export`, the HTTP handlers) and remote workers (over HTTP) do
// not take it.
#include <string>

#include "store/errors.hpp"

namespace granular::store {

// Another process runs this file's local runs. The message names it and says what to do.
class InUseError : public StoreError {
 public:
  using StoreError::StoreError;
};

class RunnerLock {
 public:
  // Takes the lock for `holder` (e.g. "granular serve"), or throws InUseError naming the
  // process that holds it. Creates an empty database file if there is none (an empty file is an
  // empty SQLite database), so that the real path is known before anyone writes it.
  static RunnerLock acquire(const std::string& db_path, const std::string& holder);

  // The lock file that guards `db_path` (which must exist): "<realpath>.lock".
  static std::string lock_path_of(const std::string& db_path);

  RunnerLock(RunnerLock&& other) noexcept;
  RunnerLock& operator=(RunnerLock&&) = delete;
  ~RunnerLock();

 private:
  explicit RunnerLock(int descriptor) : descriptor_(descriptor) {}
  int descriptor_ = -1;
};

}  // namespace granular::store
