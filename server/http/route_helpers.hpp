#pragma once
// What the route modules of server/http share: errors as JSON answers, guarded handlers, JSON
// bodies read within limits, conditional reads (ETag / If-None-Match -> 304) and the look-up of
// the campaign a route names.
#include <httplib.h>

#include <cstdint>
#include <exception>
#include <nlohmann/json.hpp>
#include <string>

#include "store/store.hpp"

namespace granular::server {

// An error the client caused: status code, message and the JSON path (or query key) it concerns.
struct HttpError {
  int status;
  std::string message;
  std::string path;
};

// --- answers -------------------------------------------------------------------------------------

void send_json(httplib::Response& response, const nlohmann::json& body, int status = 200);
// An answer already serialised (a cached body).
void send_json_text(httplib::Response& response, const std::string& body);
// {"error": message, "path": path} with `status`.
void send_error(httplib::Response& response, int status, const std::string& message,
                const std::string& path = "");
// What a handler threw, as its answer: client errors their status (HttpError; 400 for a
// FieldError or a SweepError), store errors their HTTP meaning, anything else 500.
void send_exception(httplib::Response& response, const std::exception_ptr& thrown);

// Wraps a handler: whatever it throws becomes an answer (send_exception).
template <class Handler>
httplib::Server::Handler guarded(Handler handler) {
  return [handler](const httplib::Request& request, httplib::Response& response) {
    try {
      handler(request, response);
    } catch (...) {
      send_exception(response, std::current_exception());
    }
  };
}

// A route's guarded handler that calls `handle(context..., request, response)`; the context (the
// ApiContext, a module's caches) is held by reference and must outlive the server.
template <class Handle, class... Context>
httplib::Server::Handler route(Handle handle, Context&... context) {
  return guarded(
      [handle, &context...](const httplib::Request& request, httplib::Response& response) {
        handle(context..., request, response);
      });
}

// --- requests ------------------------------------------------------------------------------------

// A JSON body (empty: {}), read within the limits of sweeps/json_input.hpp: 400, 413 if too large.
nlohmann::json parse_body(const httplib::Request& request);

// The campaign a route's {id or name} names (GET and POST alike), or 404.
store::Campaign campaign_or_404(const store::Store& reader, const std::string& id_or_name);
// Its change counters, or 404: cheap (no progress counts), so that an unchanged answer costs one
// indexed look-up.
store::CampaignRevisions revisions_or_404(const store::Store& reader,
                                          const std::string& id_or_name);

// --- conditional reads ---------------------------------------------------------------------------

// A strong validator from a campaign's change counter: the route, the campaign, the counter and
// this build (another build may shape the JSON differently).
std::string version_tag(const char* route, std::int64_t campaign_id, std::int64_t version);
// A validator from the body itself, for small answers without a counter.
std::string body_tag(const std::string& body);
// Labels the answer with `tag` (one ETag header: httplib's set_header adds another).
void set_etag(httplib::Response& response, const std::string& tag);
// Answers 304 with no body when the client already holds `tag`; else labels the answer with it.
// Cache-Control no-cache: a browser may keep the answer but must ask (conditionally) every time.
bool answered_not_modified(const httplib::Request& request, httplib::Response& response,
                           const std::string& tag);

}  // namespace granular::server
