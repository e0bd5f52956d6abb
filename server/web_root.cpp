#include "server/web_root.hpp"

#include <cctype>
#include <filesystem>
#include <system_error>

namespace granular::server {
namespace fs = std::filesystem;

std::string default_web_root() {
  std::error_code error;
  const fs::path binary = fs::read_symlink("/proc/self/exe", error);
  if (!error) {
    const fs::path installed = binary.parent_path() / GRANULAR_INSTALLED_WEB_ROOT;
    if (fs::exists(installed / "index.html", error)) return fs::weakly_canonical(installed, error).string();
  }
  return GRANULAR_SOURCE_DIR "/web";
}

namespace {

bool plain_name(const std::string& name) {
  if (name.empty() || name.front() == '.' || name.find(".test.") != std::string::npos) return false;
  for (const char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') return false;
  return true;
}

bool ends_with(const std::string& text, const std::string& end) {
  return text.size() >= end.size() && text.compare(text.size() - end.size(), end.size(), end) == 0;
}

std::string content_type_of(const std::string& name) {
  if (ends_with(name, ".html")) return "text/html; charset=utf-8";
  if (ends_with(name, ".css")) return "text/css; charset=utf-8";
  return "application/javascript; charset=utf-8";
}

// `candidate` resolved, if it is a regular file (inside `inside`, when given).
std::optional<std::string> resolved_file(const fs::path& candidate, const std::optional<fs::path>& inside) {
  std::error_code error;
  const fs::path real = fs::canonical(candidate, error);
  if (error || !fs::is_regular_file(real, error) || error) return std::nullopt;
  if (inside) {
    const std::string root = inside->string() + "/";
    if (real.string().compare(0, root.size(), root) != 0) return std::nullopt;
  }
  return real.string();
}

}  // namespace

std::optional<DashboardFile> dashboard_file(const std::string& web_root, const std::string& url_path) {
  std::error_code error;
  const fs::path root = fs::canonical(web_root, error);
  if (error) return std::nullopt;
  if (url_path == "/vendor/plotly/plotly.min.js") {
    auto file = resolved_file(root / "node_modules" / "plotly.js-dist-min" / "plotly.min.js", std::nullopt);
    if (!file) return std::nullopt;
    return DashboardFile{*file, content_type_of(*file)};
  }
  std::string relative;
  if (url_path == "/" || url_path == "/index.html") {
    relative = "index.html";
  } else if (url_path.size() > 1 && url_path[0] == '/') {
    const std::string rest = url_path.substr(1);
    const std::size_t slash = rest.find('/');
    const std::string folder = slash == std::string::npos ? "" : rest.substr(0, slash);
    const std::string name = slash == std::string::npos ? rest : rest.substr(slash + 1);
    if (!plain_name(name)) return std::nullopt;
    if (folder.empty() && (ends_with(name, ".js") || ends_with(name, ".css")))
      relative = name;
    else if (folder == "views" && ends_with(name, ".js"))
      relative = "views/" + name;
    else
      return std::nullopt;
  } else {
    return std::nullopt;
  }
  auto file = resolved_file(root / relative, root);
  if (!file) return std::nullopt;
  return DashboardFile{*file, content_type_of(relative)};
}

}  // namespace granular::server
