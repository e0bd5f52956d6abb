// The dashboard's files (routes.hpp): the allow-list of server/web_root.hpp, nothing else.
#include <httplib.h>

#include <fstream>
#include <sstream>

#include "server/http/routes.hpp"
#include "server/web_root.hpp"

namespace granular::server {

void mount_dashboard_routes(httplib::Server& server, const ApiContext& api) {
  server.Get(R"(/.*)", [&api](const httplib::Request& request, httplib::Response& response) {
    const auto file = dashboard_file(api.options().web_root, request.path);
    std::ifstream in;
    if (file) in.open(file->path, std::ios::binary);
    if (!file || !in.is_open()) {
      response.status = 404;
      return;
    }
    std::ostringstream content;
    content << in.rdbuf();
    response.set_content(content.str(), file->content_type);
  });
}

}  // namespace granular::server
