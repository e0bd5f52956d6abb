// The schema route (routes.hpp): the tables the code follows, served, so that the dashboard, the
// Python in bench/ and docs can read names, units, meanings, ranges and defaults instead of
// spelling them (issue 23).
#include <string>

#include "server/http/route_helpers.hpp"
#include "server/http/routes.hpp"
#include "server/schema_json.hpp"

namespace granular::server {
namespace {

void get_schema(const httplib::Request& request, httplib::Response& response) {
  // The tables are compiled in: one body for the server's life.
  const std::string& body = schema_text();
  if (!answered_not_modified(request, response, body_tag(body))) send_json_text(response, body);
}

}  // namespace

void mount_schema_routes(httplib::Server& server) { server.Get("/api/schema", route(get_schema)); }

}  // namespace granular::server
