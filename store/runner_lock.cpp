#include "store/runner_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <utility>

namespace granular::store {

std::string RunnerLock::lock_path_of(const std::string& db_path) {
  char* resolved = ::realpath(db_path.c_str(), nullptr);
  if (!resolved) throw StoreError(db_path + ": cannot resolve the path of the database: " + std::strerror(errno));
  std::string path = std::string(resolved) + ".lock";
  std::free(resolved);
  return path;
}

RunnerLock RunnerLock::acquire(const std::string& db_path, const std::string& holder) {
  // The file must exist to be resolved: through a dangling symlink this creates its target, as
  // SQLite would. Only a file that is not there is opened (and closed): closing a descriptor of
  // a file on which this process holds SQLite's record locks would drop them (see the header).
  if (::access(db_path.c_str(), F_OK) != 0) {
    const int database = ::open(db_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (database < 0) throw StoreError(db_path + ": cannot create the database: " + std::strerror(errno));
    ::close(database);
  }
  const std::string path = lock_path_of(db_path);
  const int descriptor = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (descriptor < 0) throw StoreError(path + ": cannot open the lock file: " + std::strerror(errno));
  if (::flock(descriptor, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    char text[256] = {};
    const ssize_t length = ::pread(descriptor, text, sizeof text - 1, 0);
    ::close(descriptor);
    if (error != EWOULDBLOCK)
      throw StoreError(path + ": cannot lock: " + std::strerror(error));
    const std::string who = length > 0 ? std::string(text, static_cast<std::size_t>(length)) : "another process";
    const std::string file = path.substr(0, path.size() - 5);
    throw InUseError(db_path + (file == db_path ? "" : " (the file " + file + ")") + " is in use by " + who +
                     ": one process at a time runs a database's local runs (each would take over the "
                     "other's). Stop it first, give this command another --db, or add this machine's cores "
                     "to the running server with `granular worker --server http://HOST:PORT`");
  }
  // Who holds it, for the message of the next one that tries.
  const std::string who = holder + " (pid " + std::to_string(::getpid()) + ")";
  if (::ftruncate(descriptor, 0) != 0 || ::pwrite(descriptor, who.data(), who.size(), 0) < 0) {
    // The lock holds without the note; the next one's message just names no process.
  }
  return RunnerLock(descriptor);
}

RunnerLock::RunnerLock(RunnerLock&& other) noexcept : descriptor_(std::exchange(other.descriptor_, -1)) {}

RunnerLock::~RunnerLock() {
  if (descriptor_ >= 0) ::close(descriptor_);  // closing releases the flock
}

}  // namespace granular::store
