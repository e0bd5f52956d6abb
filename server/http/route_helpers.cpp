#include "server/http/route_helpers.hpp"

#include <cstdio>
#include <functional>
#include <string_view>

#include "engine/hash.hpp"
#include "engine/simulation.hpp"
#include "server/json_fields.hpp"
#include "store/build_info.hpp"
#include "sweeps/json_input.hpp"
#include "sweeps/sweep_file.hpp"

namespace granular::server {
namespace {

using nlohmann::json;

// A fault of the disk or the database (full, I/O error, locked, corrupt): 503, so that a client
// (a remote worker, the page) retries later; the service keeps answering what it can read.
void send_unavailable(httplib::Response& response, const std::string& reason) {
  response.set_header("Retry-After", "30");
  send_error(response, 503, "the database cannot serve this request now: " + reason);
}

// True if the request's If-None-Match (a list of tags, or *) names `tag` (weak or strong).
bool client_has(const httplib::Request& request, const std::string& tag) {
  const std::string header = request.get_header_value("If-None-Match");
  std::size_t start = 0;
  while (start < header.size()) {
    std::size_t end = header.find(',', start);
    if (end == std::string::npos) end = header.size();
    std::string item = header.substr(start, end - start);
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (item.rfind("W/", 0) == 0) item.erase(0, 2);
    if (item == tag || item == "*") return true;
    start = end + 1;
  }
  return false;
}

}  // namespace

void send_json(httplib::Response& response, const json& body, int status) {
  response.status = status;
  // With a charset, httplib 0.11 does not brotli-compress the answer at its slowest setting
  // (which takes seconds for a large JSON); see web/API_SHAPES.md.
  // Invalid UTF-8 in a message (e.g. an echoed client string) becomes U+FFFD, not an exception.
  response.set_content(body.dump(-1, ' ', false, json::error_handler_t::replace),
                       "application/json; charset=utf-8");
}

void send_json_text(httplib::Response& response, const std::string& body) {
  response.status = 200;
  response.set_content(body, "application/json; charset=utf-8");
}

void send_error(httplib::Response& response, int status, const std::string& message,
                const std::string& path) {
  send_json(response, {{"error", message}, {"path", path}}, status);
}

void send_exception(httplib::Response& response, const std::exception_ptr& thrown) {
  try {
    std::rethrow_exception(thrown);
  } catch (const HttpError& e) {
    send_error(response, e.status, e.message, e.path);
  } catch (const FieldError& e) {
    send_error(response, 400, e.what(), e.path());
  } catch (const sweeps::SweepError& e) {
    send_error(response, 400, e.what(), e.path());
  } catch (const store::NotFoundError& e) {
    send_error(response, 404, e.what());
  } catch (const store::ConflictError& e) {
    send_error(response, 409, e.what());
  } catch (const store::UnavailableError& e) {
    send_unavailable(response, e.what());
  } catch (const store::BadFileError& e) {
    send_unavailable(response, e.what());
  } catch (const engine::CheckpointError& e) {
    send_error(response, 400, std::string("checkpoint refused: ") + e.what(), "body");
  } catch (const std::exception& e) {
    send_error(response, 500, e.what());
  } catch (...) {
    send_error(response, 500, "unknown error");
  }
}

json parse_body(const httplib::Request& request) {
  if (request.body.empty()) return json::object();
  try {
    return sweeps::parse_json(request.body);
  } catch (const sweeps::JsonInputError& error) {
    const int status = error.kind() == sweeps::JsonInputError::Kind::too_large ? 413 : 400;
    throw HttpError{
        status,
        "the body" + (error.path().empty() ? "" : " at " + error.path()) + ": " + error.rule(),
        error.path()};
  }
}

store::Campaign campaign_or_404(const store::Store& reader, const std::string& id_or_name) {
  auto campaign = reader.find_campaign(std::string_view(id_or_name));
  if (!campaign) throw HttpError{404, "no campaign " + id_or_name, ""};
  return *campaign;
}

store::CampaignRevisions revisions_or_404(const store::Store& reader,
                                          const std::string& id_or_name) {
  auto campaign = reader.find_campaign_revisions(id_or_name);
  if (!campaign) throw HttpError{404, "no campaign " + id_or_name, ""};
  return *campaign;
}

std::string version_tag(const char* route, std::int64_t campaign_id, std::int64_t version) {
  static const std::string build =
      std::to_string(std::hash<std::string_view>{}(store::code_version()) % 1000003);
  std::string tag = "\"";
  tag.append(route).append("-").append(std::to_string(campaign_id)).append("-");
  tag.append(std::to_string(version));
  return tag.append("-").append(build).append("\"");
}

std::string body_tag(const std::string& body) { return "\"" + engine::hex16(engine::fnv1a(body)) + "\""; }

void set_etag(httplib::Response& response, const std::string& tag) {
  response.headers.erase("ETag");
  response.set_header("ETag", tag);
}

bool answered_not_modified(const httplib::Request& request, httplib::Response& response,
                           const std::string& tag) {
  set_etag(response, tag);
  response.set_header("Cache-Control", "no-cache");
  if (!client_has(request, tag)) return false;
  response.status = 304;
  return true;
}

}  // namespace granular::server
