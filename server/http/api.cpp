#include "server/http/api.hpp"

#include <httplib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "engine/simulation.hpp"
#include "server/cost_json.hpp"
#include "server/http/api_json.hpp"
#include "server/json_fields.hpp"
#include "server/results_json.hpp"
#include "server/run_parameters_json.hpp"
#include "server/web_root.hpp"
#include "store/build_info.hpp"
#include "sweeps/cost.hpp"
#include "sweeps/json_input.hpp"
#include "sweeps/progress_report.hpp"
#include "sweeps/sweep_spec.hpp"
#include "sweeps/warm_start_handover.hpp"

namespace granular::server {
namespace {

using nlohmann::json;

// An error the client caused: status code, message and the JSON path it concerns.
struct HttpError {
  int status;
  std::string message;
  std::string path;
};

void send_json(httplib::Response& response, const json& body, int status = 200) {
  response.status = status;
  // With a charset, httplib 0.11 does not brotli-compress the answer at its slowest setting
  // (which takes seconds for a large JSON); see web/API_SHAPES.md.
  // Invalid UTF-8 in a message (e.g. an echoed client string) becomes U+FFFD, not an exception.
  response.set_content(body.dump(-1, ' ', false, json::error_handler_t::replace), "application/json; charset=utf-8");
}

void send_error(httplib::Response& response, int status, const std::string& message, const std::string& path = "") {
  send_json(response, {{"error", message}, {"path", path}}, status);
}

// --- conditional reads (ETag / If-None-Match -> 304 without a body) -----------------------------

// A strong validator from a campaign's change counter: the route, the campaign, the counter and
// this build (another build may shape the JSON differently).
std::string version_tag(const char* route, std::int64_t campaign_id, std::int64_t version) {
  static const std::string build = std::to_string(std::hash<std::string_view>{}(store::code_version()) % 1000003);
  std::string tag = "\"";
  tag.append(route).append("-").append(std::to_string(campaign_id)).append("-").append(std::to_string(version));
  return tag.append("-").append(build).append("\"");
}

// A validator from the body itself (FNV-1a, 64 bit), for small answers without a counter.
std::string body_tag(const std::string& body) {
  std::uint64_t hash = 14695981039346656037ull;
  for (unsigned char c : body) hash = (hash ^ c) * 1099511628211ull;
  char text[24];
  std::snprintf(text, sizeof text, "\"%016llx\"", static_cast<unsigned long long>(hash));
  return text;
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

// Answers 304 with no body when the client already holds `tag`; else labels the answer with it.
// Cache-Control no-cache: a browser may keep the answer but must ask (conditionally) every time.
// One ETag header (httplib's set_header adds another).
void set_etag(httplib::Response& response, const std::string& tag) {
  response.headers.erase("ETag");
  response.set_header("ETag", tag);
}

bool answered_not_modified(const httplib::Request& request, httplib::Response& response, const std::string& tag) {
  set_etag(response, tag);
  response.set_header("Cache-Control", "no-cache");
  if (!client_has(request, tag)) return false;
  response.status = 304;
  return true;
}

void send_json_text(httplib::Response& response, const std::string& body) {
  response.status = 200;
  response.set_content(body, "application/json; charset=utf-8");
}

// The change counters of the campaign a route's {id or name} names, or 404: cheap (no progress
// counts), so that an unchanged answer costs one indexed look-up.
store::CampaignRevisions revisions_or_404(const store::Store& reader, const std::string& id_or_name) {
  auto campaign = reader.find_campaign_revisions(id_or_name);
  if (!campaign) throw HttpError{404, "no campaign " + id_or_name, ""};
  return *campaign;
}

// What of the (global) Slurm job list the campaign answer shows, hashed into its tag.
std::uint64_t slurm_jobs_hash(const std::vector<store::SlurmJob>& jobs) {
  std::uint64_t hash = 14695981039346656037ull;
  for (const auto& job : jobs)
    for (const std::string& part : {job.job_id, job.state, job.detail, std::to_string(job.workers),
                                    std::to_string(job.submitted_ms), std::to_string(job.updated_ms)})
      for (unsigned char c : part + '\n') hash = (hash ^ c) * 1099511628211ull;
  return hash % 1000000007;
}

// Every key a run of /runs can have: a pending run's and a finished run's (run_json).
const std::set<std::string>& known_run_keys() {
  static const std::set<std::string> keys = [] {
    std::set<std::string> all = {"campaign_id"};
    store::RunRecord run;
    const json pending = run_json(run);
    run.statistics = engine::RunResults{};
    const json finished = run_json(run);
    for (const json* shape : {&pending, &finished})
      for (auto it = shape->begin(); it != shape->end(); ++it) all.insert(it.key());
    return all;
  }();
  return keys;
}

// ?fields= of /runs: comma-separated keys of the runs' JSON, checked and in a canonical form
// (sorted, no duplicates) so that one answer is cached and tagged per set of keys. A key a run
// lacks (a statistic of a pending run) is absent from that run; one no run can have is a typo: 400.
std::string run_fields_of(const std::string& text) {
  std::set<std::string> keys;
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::string key = text.substr(start, end - start);
    if (key.empty() || key.size() > 64 ||
        key.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") !=
            std::string::npos)
      throw HttpError{
          400,
          "fields: \"" + key +
              "\" must be a run key (letters, digits, _), as in fields=run_id,status,mu",
          "fields"};
    if (!known_run_keys().count(key)) {
      const std::vector<std::string> known(known_run_keys().begin(), known_run_keys().end());
      throw HttpError{400, "fields: " + unknown_value(key, known), "fields"};
    }
    keys.insert(key);
    start = end + 1;
  }
  if (keys.size() > 128) throw HttpError{400, "fields: at most 128 keys", "fields"};
  std::string canonical;
  for (const std::string& key : keys) canonical.append(canonical.empty() ? "" : ",").append(key);
  return canonical;
}

// The campaign a route's {id or name} names (GET and POST alike), or 404.
store::Campaign campaign_or_404(const store::Store& reader, const std::string& id_or_name) {
  auto campaign = reader.find_campaign(std::string_view(id_or_name));
  if (!campaign) throw HttpError{404, "no campaign " + id_or_name, ""};
  return *campaign;
}

// A JSON body (empty: {}), read within the limits of sweeps/json_input.hpp.
json parse_body(const httplib::Request& request) {
  if (request.body.empty()) return json::object();
  try {
    return sweeps::parse_json(request.body);
  } catch (const sweeps::JsonInputError& error) {
    const int status = error.kind() == sweeps::JsonInputError::Kind::too_large ? 413 : 400;
    throw HttpError{status, "the body" + (error.path().empty() ? "" : " at " + error.path()) + ": " + error.rule(),
                    error.path()};
  }
}

// A heartbeat's body {"strain", "mu", "mu_err"}, each a number or null (no estimate yet): strain
// in [0, the run's max_strain], mu finite, mu_err >= 0. Anything else is refused (400), not
// stored: the dashboard would show it as the run's progress.
struct HeartbeatBody {
  double strain = std::numeric_limits<double>::quiet_NaN();
  double mu = std::numeric_limits<double>::quiet_NaN();
  double mu_err = std::numeric_limits<double>::quiet_NaN();
};

// A run stops on the first step at or past its max_strain, so a worker's last strain may pass
// it by that step: 1 % is allowed beyond it, no more.
constexpr double kStrainOvershoot = 1.01;

// The max_strain of the run (infinite for a run the store does not know: the lease check that
// follows refuses it).
double max_strain_of(const store::Store& reader, const std::string& run_id) {
  const auto run = reader.find_run(run_id);
  return run ? run->parameters.convergence.max_strain : std::numeric_limits<double>::infinity();
}

bool strain_within_run(double strain, double max_strain) {
  return strain >= 0 && strain <= kStrainOvershoot * max_strain;
}

HeartbeatBody heartbeat_of(const json& body, const std::function<double()>& max_strain) {
  if (!body.is_object()) throw HttpError{400, "the body must be an object like {\"strain\": 0.5, \"mu\": 0.3}", ""};
  require_keys(body, {"strain", "mu", "mu_err"});
  HeartbeatBody out;
  const auto read = [&](const char* key, double& into) {
    if (!body.contains(key) || body[key].is_null()) return false;
    const json& value = body[key];
    if (!value.is_number() || !std::isfinite(value.get<double>()))
      throw HttpError{400, std::string("/") + key + ": " + value.dump() + " must be a finite number or null",
                      std::string("/") + key};
    into = value.get<double>();
    return true;
  };
  if (read("strain", out.strain) && !strain_within_run(out.strain, max_strain()))
    throw HttpError{400, "/strain: " + body["strain"].dump() + " must be in [0, the run's max_strain " +
                             json(max_strain()).dump() + "]", "/strain"};
  read("mu", out.mu);
  if (read("mu_err", out.mu_err) && out.mu_err < 0)
    throw HttpError{400, "/mu_err: " + body["mu_err"].dump() + " must be >= 0", "/mu_err"};
  return out;
}

// The lease a worker write carries: ?lease=N on the URL.
store::LeaseRef lease_of(const httplib::Request& request) {
  store::LeaseRef lease{request.matches[1], 0};
  std::string text = request.get_param_value("lease");
  try {
    lease.lease_id = std::stoll(text);
  } catch (const std::exception&) {
    throw HttpError{400, "lease " + text + ": must be the lease_id the lease answer gave", "lease"};
  }
  return lease;
}

std::span<const std::byte> bytes_of(const std::string& body) {
  return {reinterpret_cast<const std::byte*>(body.data()), body.size()};
}

json outcome_json(store::WriteOutcome outcome, bool wanted) {
  return {{"outcome", store::to_string(outcome)}, {"continue", wanted && outcome != store::WriteOutcome::stale_lease &&
                                                                   outcome != store::WriteOutcome::run_finished}};
}

// A fault of the disk or the database (full, I/O error, locked, corrupt): 503, so that a client
// (a remote worker, the page) retries later; the service keeps answering what it can read.
void send_unavailable(httplib::Response& response, const std::string& reason) {
  response.set_header("Retry-After", "30");
  send_error(response, 503, "the database cannot serve this request now: " + reason);
}

// What a handler threw, as its answer: client errors their status, store errors their HTTP
// meaning, anything else 500 with its message.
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

}  // namespace

Api::Api(ApiOptions options, store::SharedStore& writer, std::function<void()> work_added)
    : options_(std::move(options)), writer_(writer), work_added_(std::move(work_added)) {}

store::Store& Api::reader() {
  // One read-only connection per server thread, per database file.
  thread_local std::map<std::string, store::Store> readers;
  auto it = readers.find(options_.db_path);
  if (it == readers.end()) it = readers.emplace(options_.db_path, store::Store::open_read_only(options_.db_path)).first;
  return it->second;
}

Api::CachedBodies Api::analysis_of(const store::CampaignRevisions& campaign) {
  return analysis_cache_.get(campaign.id, campaign.results_revision, [&] {
    // Statistics and histograms in one snapshot, no series: the analysis needs neither the
    // series nor one query per run.
    store::CampaignAnalysisInputs inputs = reader().analysis_inputs_of_campaign(campaign.id);
    const engine::GammaHistogram none;
    std::vector<analysis::RunPoint> points;
    json histograms = json::object();
    for (const auto& run : inputs.runs) {
      auto histogram = inputs.gamma_pdfs.find(run.run_id);
      const bool has_histogram = run.statistics && histogram != inputs.gamma_pdfs.end();
      const bool usable = has_histogram && analysis::usable_status(store::to_string(run.state));
      points.push_back(run_point(run, usable ? histogram->second : none));
      if (usable && !histogram->second.density.empty()) {
        const engine::GammaHistogram& h = histogram->second;
        points.back().gamma_pdf_fit = gamma_pdf_fits_.get(
            run.run_id, {h.edges, h.density}, [&] { return analysis::fit_gamma_pdf(h); });
      }
      if (has_histogram) histograms[run.run_id] = gamma_pdf_json(histogram->second);
    }
    const analysis::CampaignAnalysis result = analysis::analyse_campaign(points);
    AnalysisBodies bodies{fits_json(result).dump(), crossovers_json(result).dump(),
                          json{{"results_revision", inputs.results_revision}, {"gamma_pdfs", std::move(histograms)}}.dump()};
    return CachedBodies{inputs.results_revision, std::make_shared<const AnalysisBodies>(std::move(bodies))};
  });
}

analysis::VersionedCache<std::string>::Entry Api::runs_body_of(
    const store::CampaignRevisions& campaign, const std::string& fields) {
  analysis::VersionedCache<std::string>* cache = nullptr;
  {
    std::lock_guard<std::mutex> lock(runs_caches_mutex_);
    auto& slot = runs_caches_[fields];
    if (!slot) slot = std::make_unique<analysis::VersionedCache<std::string>>();
    cache = slot.get();
  }
  std::vector<std::string> keys;
  for (std::size_t start = 0; start < fields.size();) {
    const std::size_t end = std::min(fields.find(',', start), fields.size());
    keys.push_back(fields.substr(start, end - start));
    start = end + 1;
  }
  // campaign.revision was read before the runs: the body is that revision or newer.
  return cache->get(campaign.id, campaign.revision, [&] {
    json list = json::array();
    for (const auto& run : reader().runs_of_campaign(campaign.id)) {
      json entry = run_json(run);
      entry["campaign_id"] = campaign.id;
      if (keys.empty()) {
        list.push_back(std::move(entry));
        continue;
      }
      json picked = json::object();
      for (const std::string& key : keys)
        if (auto it = entry.find(key); it != entry.end()) picked[key] = std::move(*it);
      list.push_back(std::move(picked));
    }
    return analysis::VersionedCache<std::string>::Entry{campaign.revision, std::make_shared<const std::string>(list.dump())};
  });
}

void Api::mount(httplib::Server& server) {
  server.set_payload_max_length(options_.max_body_bytes);
  // httplib writes headers and body separately: with Nagle on, every answer after the first on
  // a keep-alive connection waits for the client's delayed ACK (~40 ms; 29 req/s per connection).
  server.set_tcp_nodelay(true);
  // httplib holds one pool thread per open keep-alive connection and has 8 by default: a browser
  // (6 connections) plus a few remote workers or load clients would queue behind idle ones.
  server.new_task_queue = [] { return new httplib::ThreadPool(64); };

  // Authentication: with a token, every /api/ route but /api/health needs the bearer header.
  // Static files stay public so that the page can load and ask for the token.
  server.set_pre_routing_handler([this](const httplib::Request& request, httplib::Response& response) {
    // The API takes no forms: a body is JSON or a checkpoint whatever its Content-Type. httplib
    // parses an x-www-form-urlencoded body (curl --data-binary's default) as a form and refuses
    // it above 8 kB (413), a multipart one into parts; it reads the body after this handler, so
    // the header is dropped here (the request is httplib's own, not const).
    if (request.path.rfind("/api/", 0) == 0) {
      const std::string type = request.get_header_value("Content-Type");
      if (type.rfind("application/x-www-form-urlencoded", 0) == 0 || type.rfind("multipart/", 0) == 0)
        const_cast<httplib::Request&>(request).headers.erase("Content-Type");
    }
    if (options_.token.empty() || request.path.rfind("/api/", 0) != 0 || request.path == "/api/health")
      return httplib::Server::HandlerResponse::Unhandled;
    if (request.get_header_value("Authorization") == "Bearer " + options_.token)
      return httplib::Server::HandlerResponse::Unhandled;
    send_error(response, 401, "missing or wrong bearer token (Authorization: Bearer <token>)");
    return httplib::Server::HandlerResponse::Handled;
  });
  // The last resort for a handler that is not guarded() (and for the error handler below):
  // httplib would answer 500 with the message in a header and no JSON.
  server.set_exception_handler([](const httplib::Request&, httplib::Response& response, std::exception_ptr thrown) {
    send_exception(response, thrown);
  });
  server.set_error_handler([](const httplib::Request& request, httplib::Response& response) {
    if (!response.body.empty()) return;
    if (response.status == 413)
      send_error(response, 413, "request body too large");
    else if (response.status == 404)
      send_error(response, 404, "no such route: " + request.method + " " + request.path);
    // httplib's answer to a POST with neither Content-Length nor a chunked body (curl -X POST).
    else if (response.status == 400 && request.method == "POST" && request.body.empty())
      send_error(response, 400,
                 std::string("empty body: expected a JSON ") + (request.path == "/api/campaigns" ? "sweep" : "body") +
                     " (sent with its Content-Length)");
    else
      send_error(response, response.status, "HTTP error " + std::to_string(response.status));
  });

  server.Get("/api/health", [](const httplib::Request&, httplib::Response& response) {
    send_json(response, {{"status", "ok"}, {"version", store::code_version()}});
  });

  // --- campaigns -------------------------------------------------------------------------------
  server.Get("/api/campaigns", guarded([this](const httplib::Request& request, httplib::Response& response) {
    json list = json::array();
    for (const auto& campaign : reader().list_campaigns()) list.push_back(campaign_summary_json(campaign));
    const std::string body = list.dump();
    if (!answered_not_modified(request, response, body_tag(body))) send_json_text(response, body);
  }));

  server.Post("/api/campaigns", guarded([this](const httplib::Request& request, httplib::Response& response) {
    if (request.body.find_first_not_of(" \t\r\n") == std::string::npos)
      throw HttpError{400, "empty body: expected a JSON sweep, e.g. {\"name\": \"demo\", \"grid\": {...}}", ""};
    if (request.body.size() > sweeps::kMaxJsonBytes)
      throw HttpError{413, "the sweep is " + std::to_string(request.body.size()) + " bytes, more than the limit of " +
                               std::to_string(sweeps::kMaxJsonBytes), ""};
    // No default name: a campaign is found by its name, and a body has no file to take one from.
    sweeps::SweepSpec spec = sweeps::parse_sweep(request.body, "");
    store::CampaignCreated created = writer_.with([&](store::Store& s) { return sweeps::submit_campaign(s, spec); });
    if (work_added_) work_added_();
    // What the whole campaign costs (sweeps/cost.hpp), the same object as `granular plan --json`
    // without the per-run list.
    const json estimate = campaign_estimate_json(spec.runs, sweeps::estimate_campaign(spec.runs), {}, false);
    send_json(response, {{"id", created.id}, {"runs", created.runs}, {"new_runs", created.new_runs},
                         {"resumed", created.resumed}, {"estimate", estimate}},
              created.resumed ? 200 : 201);
  }));

  server.Get(R"(/api/campaigns/([^/]+))", guarded([this](const httplib::Request& request, httplib::Response& response) {
    // The page's poll: 304 without a body while nothing it shows changed (the campaign's row
    // and runs: revision; the Slurm jobs it lists).
    const auto revisions = revisions_or_404(reader(), request.matches[1]);
    const auto jobs = reader().list_slurm_jobs();
    // Core-hours spent and left by the plan's cost model, and the ETA at the pace since the
    // campaign's first run started (what `granular run` and `serve` log; issue 21, item 17): a
    // small campaign's come with this answer, a huge one's with a later poll (the tag names them).
    const CampaignCosts::Cost cost =
        campaign_costs_.get(revisions.id, revisions.results_revision, std::chrono::milliseconds(500));
    const std::string route = "campaign." + std::to_string(slurm_jobs_hash(jobs)) + "." +
                              std::to_string(cost.results_revision);
    if (answered_not_modified(request, response, version_tag(route.c_str(), revisions.id, revisions.revision))) return;
    // Kept per revision: counting the progress joins every run (0.2–0.7 s at 10 000 runs on a
    // loaded machine), and only a change of revision can change it.
    const auto cached = campaigns_cache_.get(revisions.id, revisions.revision, [&] {
      auto found = reader().find_campaign(revisions.id);
      if (!found) throw HttpError{404, "no campaign " + std::string(request.matches[1]), ""};
      return analysis::VersionedCache<store::Campaign>::Entry{
          found->revision, std::make_shared<const store::Campaign>(*found)};
    });
    const store::Campaign* campaign = cached.value.get();
    json out = campaign_json(*campaign, jobs);
    const bool known = cost.results_revision >= 0;
    const bool eta = known && campaign->status == store::CampaignStatus::active && cost.eta_seconds >= 0;
    out["core_hours_spent"] = known ? json(cost.spent / 3600) : json(nullptr);
    out["core_hours_left"] = known ? json(cost.left / 3600) : json(nullptr);
    out["eta_seconds"] = eta ? json(cost.eta_seconds) : json(nullptr);
    out["estimated_end"] =
        eta ? json(store::iso8601_utc(cost.computed_ms + static_cast<std::int64_t>(cost.eta_seconds * 1000)))
            : json(nullptr);
    set_etag(response, version_tag(route.c_str(), campaign->id, campaign->revision));
    send_json_text(response, out.dump());
  }));

  server.Get(R"(/api/campaigns/([^/]+)/runs)", guarded([this](const httplib::Request& request, httplib::Response& response) {
    const std::string format = request.has_param("format") ? request.get_param_value("format") : "json";
    if (format != "json" && format != "csv")
      throw HttpError{400, "format: " + unknown_value(format, std::vector<std::string>{"json", "csv"}), "format"};
    if (format == "csv") {
      auto campaign = campaign_or_404(reader(), request.matches[1]);
      auto runs = reader().runs_of_campaign(campaign.id);
      std::ostringstream csv;
      std::vector<std::string> keys = scalar_keys();
      keys.insert(keys.begin(), "run_id");
      for (std::size_t k = 0; k < keys.size(); ++k) csv << (k ? "," : "") << keys[k];
      csv << "\n";
      for (const auto& run : runs) {
        json row = run_json(run);
        for (std::size_t k = 0; k < keys.size(); ++k) {
          const json& value = row.contains(keys[k]) ? row[keys[k]] : json(nullptr);
          csv << (k ? "," : "");
          if (value.is_string()) {
            std::string text = value.get<std::string>();
            std::string quoted;
            for (char c : text) quoted += (c == '"') ? std::string("\"\"") : std::string(1, c);
            csv << '"' << quoted << '"';
          } else if (!value.is_null()) {
            csv << value.dump();
          }
        }
        csv << "\n";
      }
      response.set_content(csv.str(), "text/csv");
      return;
    }
    const auto campaign = revisions_or_404(reader(), request.matches[1]);
    // ?fields=a,b: each run with only those keys. The page's grid and figures read 18 of the
    // ~90 keys (a fraction of the bytes to send and parse: 3.6 instead of 21 MB at 10 000 runs
    // with 14 keys).
    const std::string fields =
        request.has_param("fields") ? run_fields_of(request.get_param_value("fields")) : "";
    // (A hash of the keys: an ETag with commas would read as a list in If-None-Match.)
    const std::string route =
        fields.empty() ? "runs"
                       : "runs." + std::to_string(std::hash<std::string>{}(fields) % 1000000007);
    if (answered_not_modified(request, response,
                              version_tag(route.c_str(), campaign.id, campaign.revision)))
      return;
    auto body = runs_body_of(campaign, fields);
    set_etag(response, version_tag(route.c_str(), campaign.id, body.version));
    send_json_text(response, *body.value);
  }));

  // The three analysis answers share one computation per campaign results_revision.
  const auto analysis_route = [this](const char* route, std::string AnalysisBodies::*part) {
    return guarded([this, route, part](const httplib::Request& request, httplib::Response& response) {
      const auto campaign = revisions_or_404(reader(), request.matches[1]);
      if (answered_not_modified(request, response, version_tag(route, campaign.id, campaign.results_revision))) return;
      CachedBodies bodies = analysis_of(campaign);
      set_etag(response, version_tag(route, campaign.id, bodies.version));
      send_json_text(response, (*bodies.value).*part);
    });
  };
  server.Get(R"(/api/campaigns/([^/]+)/fits)", analysis_route("fits", &AnalysisBodies::fits));
  server.Get(R"(/api/campaigns/([^/]+)/crossovers)", analysis_route("crossovers", &AnalysisBodies::crossovers));
  // Every Γ̇ histogram of the campaign in one answer (the page asked once per run before).
  server.Get(R"(/api/campaigns/([^/]+)/gamma_pdfs)", analysis_route("gamma_pdfs", &AnalysisBodies::gamma_pdfs));

  server.Post(R"(/api/campaigns/([^/]+)/cancel)", guarded([this](const httplib::Request& request, httplib::Response& response) {
    const std::int64_t id = campaign_or_404(reader(), request.matches[1]).id;
    int cancelled = writer_.with([&](store::Store& s) { return s.cancel_campaign(id); });
    send_json(response, {{"id", id}, {"cancelled_runs", cancelled}});
  }));

  server.Post(R"(/api/campaigns/([^/]+)/extend)", guarded([this](const httplib::Request& request, httplib::Response& response) {
    const std::int64_t id = campaign_or_404(reader(), request.matches[1]).id;
    json body = parse_body(request);
    if (!body.is_object()) throw HttpError{400, "the body must be an object like {\"max_strain\": 100}", ""};
    require_keys(body, {"max_strain"});
    std::optional<double> max_strain;
    if (body.contains("max_strain")) {
      const json& value = body["max_strain"];
      if (!value.is_number() || !(value.get<double>() > 0) || !std::isfinite(value.get<double>()))
        throw HttpError{400, "/max_strain: " + value.dump() + " must be a number > 0", "/max_strain"};
      max_strain = value.get<double>();
    }
    int reopened = writer_.with([&](store::Store& s) {
      double target = 0;
      if (max_strain) {
        target = *max_strain;
      } else {
        // No target given: twice the largest max_strain among the campaign's runs.
        for (const auto& run : s.runs_of_campaign(id))
          target = std::max(target, run.parameters.convergence.max_strain * options_.default_extend_factor);
      }
      if (target <= 0) throw store::NotFoundError("no campaign " + std::to_string(id));
      return s.extend_campaign(id, target);
    });
    if (work_added_) work_added_();
    send_json(response, {{"id", id}, {"reopened_runs", reopened}});
  }));

  // Resume: the campaign's own sweep submitted again (as `granular run` with its file does): a
  // cancelled campaign becomes active and its cancelled runs pending (store/transitions.hpp).
  server.Post(R"(/api/campaigns/([^/]+)/resume)", guarded([this](const httplib::Request& request, httplib::Response& response) {
    const store::Campaign campaign = campaign_or_404(reader(), request.matches[1]);
    sweeps::SweepSpec spec = sweeps::parse_sweep(campaign.definition, campaign.name);
    spec.name = campaign.name;
    spec.definition = campaign.definition;
    const store::CampaignCreated resumed = writer_.with([&](store::Store& s) { return sweeps::submit_campaign(s, spec); });
    if (work_added_) work_added_();
    const auto after = reader().find_campaign(resumed.id);
    send_json(response, {{"id", resumed.id}, {"status", after ? store::to_string(after->status) : "active"}});
  }));

  server.Post(R"(/api/campaigns/([^/]+)/retry)", guarded([this](const httplib::Request& request, httplib::Response& response) {
    const std::int64_t id = campaign_or_404(reader(), request.matches[1]).id;
    int retried = writer_.with([&](store::Store& s) { return s.retry_failed_runs(id); });
    if (work_added_) work_added_();
    send_json(response, {{"id", id}, {"retried_runs", retried}});
  }));

  // --- runs ------------------------------------------------------------------------------------
  server.Get(R"(/api/runs/([0-9a-f]+))", guarded([this](const httplib::Request& request, httplib::Response& response) {
    auto run = reader().find_run(request.matches[1]);
    if (!run) throw HttpError{404, "no run " + std::string(request.matches[1]), ""};
    json out = run_with_series_json(*run, reader().load_series(run->run_id));
    if (run->statistics)
      if (auto full = reader().load_results(run->run_id)) out["gamma_pdf"] = results_to_json(run->parameters, *full, {})["gamma_pdf"];
    json provenance = json::array();
    for (const auto& p : reader().provenance_of(run->run_id))
      provenance.push_back({{"code_version", p.code_version}, {"compiler_flags", p.compiler_flags},
                            {"host", p.host}, {"seed", p.seed}, {"note", p.note},
                            {"recorded", store::iso8601_utc(p.recorded_ms)}});
    out["provenance"] = std::move(provenance);
    out["campaigns"] = reader().campaigns_of_run(run->run_id);
    send_json(response, out);
  }));

  // --- worker protocol (issue 6) -----------------------------------------------------------------
  // lease -> {run_id, lease_id, parameters (a one-run sweep), has_checkpoint, lease_seconds}; 204
  // when nothing is ready. Checkpoints and results travel as the engine's binary blobs: the
  // result is the finished simulation's checkpoint, from which the server reads the statistics
  // itself, so they are bit-identical to a local run's.
  server.Post("/api/work/lease", guarded([this](const httplib::Request& request, httplib::Response& response) {
    json body = parse_body(request);
    if (body.is_object()) require_keys(body, {"worker"});
    std::string worker = body.is_object() && body.contains("worker") && body["worker"].is_string()
                             ? body["worker"].get<std::string>()
                             : request.remote_addr;
    sweeps::check_name("/worker", worker);  // shown in the run lists as a campaign name is
    store::ClaimRequest claim;
    claim.worker = "remote:" + worker;
    claim.lease = std::chrono::duration_cast<std::chrono::milliseconds>(options_.lease);
    // The worker records its own provenance (its host and build) when it starts the run.
    auto claimed = writer_.with([&](store::Store& s) { return s.claim_next_run(claim); });
    if (!claimed) {
      response.status = 204;
      return;
    }
    send_json(response, {{"run_id", claimed->lease.run_id},
                         {"lease_id", claimed->lease.lease_id},
                         {"attempts", claimed->attempts},
                         {"lease_seconds", options_.lease.count()},
                         {"has_checkpoint", claimed->checkpoint.has_value()},
                         {"parameters", run_parameters_to_json(claimed->parameters)}});
  }));

  server.Get(R"(/api/work/([0-9a-f]+)/checkpoint)", guarded([this](const httplib::Request& request, httplib::Response& response) {
    auto checkpoint = reader().load_checkpoint(request.matches[1]);
    if (!checkpoint) throw HttpError{404, "no checkpoint for run " + std::string(request.matches[1]), ""};
    response.set_header("X-Strain", std::to_string(checkpoint->strain));
    response.set_content(std::string(reinterpret_cast<const char*>(checkpoint->data.data()), checkpoint->data.size()),
                         "application/octet-stream");
  }));

  // A checkpoint also renews the lease; `continue: false` tells the worker to stop (cancelled).
  server.Post(R"(/api/work/([0-9a-f]+)/checkpoint)", guarded([this](const httplib::Request& request, httplib::Response& response) {
    store::LeaseRef lease = lease_of(request);
    // The whole text a number (stod alone takes "0.5abc", "nan", "inf"), in [0, the run's max_strain].
    const std::string strain_text = request.get_param_value("strain");
    double strain = std::numeric_limits<double>::quiet_NaN();
    std::size_t used = 0;
    try {
      strain = std::stod(strain_text, &used);
    } catch (const std::exception&) {
    }
    if (used != strain_text.size() || !std::isfinite(strain))
      throw HttpError{400, "strain " + strain_text + ": must be a number", "strain"};
    // Refuse a blob that is not a checkpoint before it replaces a good one; its samples are
    // the run page's live series, as a local run's checkpoints give them (sweeps/store_sink).
    const engine::RunResults so_far = engine::Simulation::restore(bytes_of(request.body)).results();
    const double max_strain = max_strain_of(reader(), lease.run_id);
    if (!strain_within_run(strain, max_strain))
      throw HttpError{400, "strain " + strain_text + ": must be in [0, the run's max_strain " + json(max_strain).dump() + "]",
                      "strain"};
    auto [outcome, wanted] = writer_.with([&](store::Store& s) {
      store::WriteOutcome renewed = s.renew_lease(lease, std::chrono::duration_cast<std::chrono::milliseconds>(options_.lease));
      store::WriteOutcome saved = renewed == store::WriteOutcome::stored ? s.save_checkpoint(lease, strain, bytes_of(request.body)) : renewed;
      if (saved == store::WriteOutcome::stored) s.append_series(lease, 0, so_far.series);
      return std::pair{saved, s.run_wanted(lease.run_id)};
    });
    send_json(response, outcome_json(outcome, wanted));
  }));

  // Body (optional): {"strain", "mu", "mu_err"}, the run's live progress for the dashboard,
  // checked by heartbeat_of before the lease is renewed.
  server.Post(R"(/api/work/([0-9a-f]+)/heartbeat)", guarded([this](const httplib::Request& request, httplib::Response& response) {
    store::LeaseRef lease = lease_of(request);
    const json body = parse_body(request);
    const HeartbeatBody progress = heartbeat_of(body, [&] { return max_strain_of(reader(), lease.run_id); });
    const double strain = progress.strain;
    auto [outcome, wanted] = writer_.with([&](store::Store& s) {
      store::WriteOutcome renewed = s.renew_lease(lease, std::chrono::duration_cast<std::chrono::milliseconds>(options_.lease));
      if (renewed == store::WriteOutcome::stored && std::isfinite(strain))
        s.report_progress(lease, strain, progress.mu, progress.mu_err);
      return std::pair{renewed, s.run_wanted(lease.run_id)};
    });
    send_json(response, outcome_json(outcome, wanted));
  }));

  // Body {"note", "host", "code_version", "compiler_flags", "seed"}: where and with which build
  // the worker executes the run (one provenance record; renews the lease).
  server.Post(R"(/api/work/([0-9a-f]+)/provenance)", guarded([this](const httplib::Request& request, httplib::Response& response) {
    store::LeaseRef lease = lease_of(request);
    const json body = parse_body(request);
    if (body.is_object()) require_keys(body, {"note", "host", "code_version", "compiler_flags", "seed"});
    const auto text = [&](const char* key) {
      if (!body.is_object() || !body.contains(key) || !body[key].is_string())
        throw HttpError{400, std::string("/") + key + ": must be a string", std::string("/") + key};
      return body[key].get<std::string>();
    };
    store::Provenance provenance;
    provenance.note = text("note");
    provenance.host = text("host");
    provenance.code_version = text("code_version");
    provenance.compiler_flags = text("compiler_flags");
    if (!body.contains("seed") || !body["seed"].is_number_unsigned())
      throw HttpError{400, "/seed: must be an integer >= 0", "/seed"};
    provenance.seed = body["seed"].get<std::uint64_t>();
    auto [outcome, wanted] = writer_.with([&](store::Store& s) {
      store::WriteOutcome renewed = s.renew_lease(lease, std::chrono::duration_cast<std::chrono::milliseconds>(options_.lease));
      if (renewed == store::WriteOutcome::stored) s.add_provenance(lease.run_id, provenance);
      return std::pair{renewed, s.run_wanted(lease.run_id)};
    });
    send_json(response, outcome_json(outcome, wanted));
  }));

  server.Post(R"(/api/work/([0-9a-f]+)/result)", guarded([this](const httplib::Request& request, httplib::Response& response) {
    store::LeaseRef lease = lease_of(request);
    engine::Simulation finished = engine::Simulation::restore(bytes_of(request.body));
    if (!finished.done()) throw HttpError{400, "the simulation in the body has not finished", "body"};
    // With the result, the starting states of the runs that warm-start from this one.
    store::WriteOutcome outcome =
        writer_.with([&](store::Store& s) { return sweeps::finish_and_hand_over(s, lease, finished); });
    if (work_added_) work_added_();
    send_json(response, outcome_json(outcome, false));
  }));

  server.Post(R"(/api/work/([0-9a-f]+)/release)", guarded([this](const httplib::Request& request, httplib::Response& response) {
    store::LeaseRef lease = lease_of(request);
    store::WriteOutcome outcome = writer_.with([&](store::Store& s) { return s.release_run(lease); });
    if (work_added_) work_added_();
    send_json(response, outcome_json(outcome, false));
  }));

  server.Post(R"(/api/work/([0-9a-f]+)/fail)", guarded([this](const httplib::Request& request, httplib::Response& response) {
    store::LeaseRef lease = lease_of(request);
    json body = parse_body(request);
    if (body.is_object()) require_keys(body, {"message"});
    std::string message = body.is_object() && body.contains("message") && body["message"].is_string()
                              ? body["message"].get<std::string>()
                              : "failed on the worker";
    store::WriteOutcome outcome = writer_.with([&](store::Store& s) { return s.fail_run(lease, message); });
    send_json(response, outcome_json(outcome, false));
  }));

  // --- Slurm jobs (issue 6) ----------------------------------------------------------------------
  // `granular slurm submit` records the job array it started, so the service polls it (one
  // batched squeue) and the campaign page lists it. Body {"job_id", "workers", "detail"}.
  server.Post("/api/slurm/jobs", guarded([this](const httplib::Request& request, httplib::Response& response) {
    json body = parse_body(request);
    if (!body.is_object()) throw HttpError{400, "the body must be an object like {\"job_id\": \"123\", \"workers\": 2}", ""};
    require_keys(body, {"job_id", "workers", "detail"});
    store::SlurmJob job;
    const json& job_id = body.value("job_id", json());
    if (!job_id.is_string() || job_id.get<std::string>().empty() ||
        job_id.get<std::string>().find_first_not_of("0123456789_") != std::string::npos)
      throw HttpError{400, "/job_id: " + job_id.dump() + " must be a Slurm job id like \"1234\"", "/job_id"};
    job.job_id = job_id.get<std::string>();
    const json& workers = body.value("workers", json(1));
    if (!workers.is_number_integer() || workers.get<std::int64_t>() < 1)
      throw HttpError{400, "/workers: " + workers.dump() + " must be an integer >= 1", "/workers"};
    job.workers = static_cast<int>(workers.get<std::int64_t>());
    const json& detail = body.value("detail", json(""));
    if (!detail.is_string()) throw HttpError{400, "/detail: " + detail.dump() + " must be a string", "/detail"};
    job.detail = detail.get<std::string>();
    job.state = "submitted";
    writer_.with([&](store::Store& s) { s.record_slurm_job(job); });
    send_json(response, {{"job_id", job.job_id}, {"workers", job.workers}, {"state", job.state}}, 201);
  }));

  // --- the dashboard ---------------------------------------------------------------------------
  // Only the files the dashboard loads (an allow-list, server/web_root.hpp), not the folder:
  // web/ also holds its tests, package files and node_modules. Registered last: every other GET
  // route comes first. Unknown paths get the error handler's 404.
  server.Get(R"(/.*)", [this](const httplib::Request& request, httplib::Response& response) {
    const auto file = dashboard_file(options_.web_root, request.path);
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
