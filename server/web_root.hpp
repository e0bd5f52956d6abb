#pragma once
// Where `granular serve` finds the dashboard, and which of its files it serves.
#include <optional>
#include <string>

namespace granular::server {

// <prefix>/share/granular/web when this binary is installed as <prefix>/bin/granular
// (cmake --install), else the web/ folder of the source tree it was built from.
std::string default_web_root();

// A file the dashboard loads, found from its URL path (as httplib decoded it), or none.
// Served is an allow-list, not the folder: "/" and "/index.html", "/NAME.js" and "/NAME.css" at
// the top of the web root and "/views/NAME.js" (NAME: letters, digits, '_', '-', '.', not a
// "*.test.*" file), and "/vendor/plotly/plotly.min.js" (node_modules/plotly.js-dist-min's
// built file). Never tests/, node_modules/ otherwise, package*.json, *.md or a hidden file.
// A file must be a regular file once symlinks are resolved, and the web root's own files must
// stay inside the (resolved) web root: a symlink out of it is not followed. The plotting
// library may lie where the operator's node_modules points: its path is fixed, not the
// client's.
struct DashboardFile {
  std::string path;          // resolved
  std::string content_type;  // with a charset (see web/API_SHAPES.md on compression)
};
std::optional<DashboardFile> dashboard_file(const std::string& web_root, const std::string& url_path);

}  // namespace granular::server
