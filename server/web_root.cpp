#include "server/web_root.hpp"

#include <filesystem>
#include <system_error>

namespace granular::server {

std::string default_web_root() {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::path binary = fs::read_symlink("/proc/self/exe", error);
  if (!error) {
    const fs::path installed = binary.parent_path() / GRANULAR_INSTALLED_WEB_ROOT;
    if (fs::exists(installed / "index.html", error)) return fs::weakly_canonical(installed, error).string();
  }
  return GRANULAR_SOURCE_DIR "/web";
}

}  // namespace granular::server
