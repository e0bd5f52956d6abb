#include "server/http/api.hpp"

#include <httplib.h>

#include <map>

#include "server/http/compression.hpp"
#include "server/http/route_helpers.hpp"
#include "server/http/routes.hpp"
#include "store/build_info.hpp"

namespace granular::server {
namespace {

// Authentication: with a token, every /api/ route but /api/health needs the bearer header.
// Static files stay public so that the page can load and ask for the token.
httplib::Server::HandlerResponse authenticate(const ApiOptions& options,
                                              const httplib::Request& request,
                                              httplib::Response& response) {
  // The API takes no forms: a body is JSON or a checkpoint whatever its Content-Type. httplib
  // parses an x-www-form-urlencoded body (curl --data-binary's default) as a form and refuses
  // it above 8 kB (413), a multipart one into parts; it reads the body after this handler, so
  // the header is dropped here (the request is httplib's own, not const).
  if (request.path.rfind("/api/", 0) == 0) {
    const std::string type = request.get_header_value("Content-Type");
    if (type.rfind("application/x-www-form-urlencoded", 0) == 0 || type.rfind("multipart/", 0) == 0)
      const_cast<httplib::Request&>(request).headers.erase("Content-Type");
  }
  if (options.token.empty() || request.path.rfind("/api/", 0) != 0 || request.path == "/api/health")
    return httplib::Server::HandlerResponse::Unhandled;
  if (request.get_header_value("Authorization") == "Bearer " + options.token)
    return httplib::Server::HandlerResponse::Unhandled;
  send_error(response, 401, "missing or wrong bearer token (Authorization: Bearer <token>)");
  return httplib::Server::HandlerResponse::Handled;
}

// httplib's own errors (no route, too large, no body) as the API's JSON errors.
void send_http_error(const httplib::Request& request, httplib::Response& response) {
  if (!response.body.empty()) return;
  if (response.status == 413)
    send_error(response, 413, "request body too large");
  else if (response.status == 404)
    send_error(response, 404, "no such route: " + request.method + " " + request.path);
  // httplib's answer to a POST with neither Content-Length nor a chunked body (curl -X POST).
  else if (response.status == 400 && request.method == "POST" && request.body.empty())
    send_error(response, 400,
               std::string("empty body: expected a JSON ") +
                   (request.path == "/api/campaigns" ? "sweep" : "body") +
                   " (sent with its Content-Length)");
  else
    send_error(response, response.status, "HTTP error " + std::to_string(response.status));
}

// The limits, the thread pool, authentication and errors as JSON, for every route.
void configure(httplib::Server& server, const ApiOptions& options) {
  server.set_payload_max_length(options.max_body_bytes);
  // httplib writes headers and body separately: with Nagle on, every answer after the first on
  // a keep-alive connection waits for the client's delayed ACK (~40 ms; 29 req/s per connection).
  server.set_tcp_nodelay(true);
  // httplib holds one pool thread per open keep-alive connection and has 8 by default: a browser
  // (6 connections) plus a few remote workers or load clients would queue behind idle ones.
  server.new_task_queue = [] { return new httplib::ThreadPool(64); };
  server.set_pre_routing_handler(
      [&options](const httplib::Request& request, httplib::Response& response) {
        return authenticate(options, request, response);
      });
  // The last resort for a handler that is not guarded() (and for the error handler below):
  // httplib would answer 500 with the message in a header and no JSON.
  server.set_exception_handler([](const httplib::Request&, httplib::Response& response,
                                  std::exception_ptr thrown) { send_exception(response, thrown); });
  server.set_error_handler(send_http_error);
  server.set_post_routing_handler(compress_large_answer);
}

}  // namespace

store::Store& ApiContext::reader() const {
  // One read-only connection per server thread, per database file.
  thread_local std::map<std::string, store::Store> readers;
  auto it = readers.find(options_.db_path);
  if (it == readers.end())
    it = readers.emplace(options_.db_path, store::Store::open_read_only(options_.db_path)).first;
  return it->second;
}

Api::Api(ApiOptions options, store::SharedStore& writer, std::function<void()> work_added)
    : context_(std::move(options), writer, std::move(work_added)),
      campaigns_(std::make_unique<CampaignCaches>(context_.options().db_path)),
      runs_(std::make_unique<RunCaches>()),
      analysis_(std::make_unique<AnalysisCaches>()) {}

Api::~Api() = default;

void Api::mount(httplib::Server& server) {
  configure(server, context_.options());
  server.Get("/api/health", [](const httplib::Request&, httplib::Response& response) {
    send_json(response, {{"status", "ok"}, {"version", store::code_version()}});
  });
  mount_campaign_routes(server, context_, *campaigns_);  // /api/campaigns[/{id}[/cancel|...]]
  mount_run_routes(server, context_, *runs_);            // /api/campaigns/{id}/runs, /api/runs/{id}
  mount_analysis_routes(server, context_, *analysis_);   // /api/campaigns/{id}/fits, ...
  mount_work_routes(server, context_);                   // /api/work/... (worker protocol)
  mount_slurm_routes(server, context_);                  // /api/slurm/jobs
  mount_schema_routes(server);                           // GET /api/schema
  mount_dashboard_routes(server, context_);              // GET /.*: last
}

}  // namespace granular::server
