#pragma once
// A small tmpfs of its own for the tests that need a full or a read-only file system. Mounting
// needs root (CAP_SYS_ADMIN), as the CI has; elsewhere the test skips itself and says why.
#include <sys/mount.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

namespace scratch_mount {

class Tmpfs {
 public:
  Tmpfs(const std::string& folder, const std::string& size) : folder_(folder) {
    std::filesystem::create_directories(folder_);
    if (::mount("tmpfs", folder_.c_str(), "tmpfs", 0, ("size=" + size).c_str()) == 0)
      mounted_ = true;
    else
      why_ = std::string("cannot mount a tmpfs on ") + folder_ + " (" + std::strerror(errno) +
             "): this test needs root, as the CI has";
  }
  ~Tmpfs() {
    if (mounted_) ::umount2(folder_.c_str(), MNT_DETACH);
  }
  Tmpfs(const Tmpfs&) = delete;
  Tmpfs& operator=(const Tmpfs&) = delete;

  bool mounted() const { return mounted_; }
  const std::string& why_not() const { return why_; }
  std::string path(const std::string& name) const { return folder_ + "/" + name; }

  // Every later write fails with EROFS, as on a read-only medium.
  bool remount_read_only() {
    return ::mount("tmpfs", folder_.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, nullptr) == 0;
  }

 private:
  std::string folder_;
  bool mounted_ = false;
  std::string why_;
};

}  // namespace scratch_mount
