// The run routes (routes.hpp lists them): a campaign's runs as JSON or CSV, and one run.
#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "server/http/api_json.hpp"
#include "server/http/route_helpers.hpp"
#include "server/http/routes.hpp"
#include "server/json_fields.hpp"
#include "server/results_json.hpp"

namespace granular::server {
namespace {

using httplib::Request;
using httplib::Response;
using nlohmann::json;

// Every key a run of /runs can have: a pending run's and a finished run's (run_json).
const std::set<std::string>& known_run_keys() {
  static const std::set<std::string> keys = [] {
    std::set<std::string> all = {"campaign_id", "refinement"};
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

// The campaign's runs as JSON with only the keys of `fields` (the canonical ?fields= list, empty
// for every key), serialised once per campaign revision.
VersionedCache<std::string>::Entry runs_body_of(const ApiContext& api, RunCaches& caches,
                                                          const store::CampaignRevisions& campaign,
                                                          const std::string& fields) {
  VersionedCache<std::string>* cache = nullptr;
  {
    std::lock_guard<std::mutex> lock(caches.mutex);
    auto& slot = caches.by_fields[fields];
    if (!slot) slot = std::make_unique<VersionedCache<std::string>>();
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
    // Why the campaign's refinement added a run, from its provenance (a grid run has none).
    std::map<std::string, std::string> added;
    for (const auto& record : api.reader().refinements_of_campaign(campaign.id))
      added[record.run_id] = record.why;
    json list = json::array();
    for (const auto& run : api.reader().runs_of_campaign(campaign.id)) {
      json entry = run_json(run);
      entry["campaign_id"] = campaign.id;
      if (auto why = added.find(run.run_id); why != added.end())
        entry["refinement"] = refinement_decision_json(why->second);
      if (keys.empty()) {
        list.push_back(std::move(entry));
        continue;
      }
      json picked = json::object();
      for (const std::string& key : keys)
        if (auto it = entry.find(key); it != entry.end()) picked[key] = std::move(*it);
      list.push_back(std::move(picked));
    }
    return VersionedCache<std::string>::Entry{
        campaign.revision, std::make_shared<const std::string>(list.dump())};
  });
}

// The campaign's runs as CSV: run_id and the scalar keys (results_json.hpp), strings quoted.
void send_runs_csv(const ApiContext& api, const std::string& id_or_name, Response& response) {
  auto campaign = campaign_or_404(api.reader(), id_or_name);
  auto runs = api.reader().runs_of_campaign(campaign.id);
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
}

void list_runs(const ApiContext& api, RunCaches& caches, const Request& request,
               Response& response) {
  const std::string format =
      request.has_param("format") ? request.get_param_value("format") : "json";
  if (format != "json" && format != "csv")
    throw HttpError{400, "format: " + unknown_value(format, {"json", "csv"}), "format"};
  if (format == "csv") {
    send_runs_csv(api, request.matches[1], response);
    return;
  }
  const auto campaign = revisions_or_404(api.reader(), request.matches[1]);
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
  auto body = runs_body_of(api, caches, campaign, fields);
  set_etag(response, version_tag(route.c_str(), campaign.id, body.version));
  send_json_text(response, *body.value);
}

void get_run(const ApiContext& api, const Request& request, Response& response) {
  store::Store& reader = api.reader();
  auto run = reader.find_run(request.matches[1]);
  if (!run) throw HttpError{404, "no run " + std::string(request.matches[1]), ""};
  json out = run_with_series_json(*run, reader.load_series(run->run_id));
  if (run->statistics)
    if (auto full = reader.load_results(run->run_id))
      out["gamma_pdf"] = results_to_json(run->parameters, *full, {})["gamma_pdf"];
  json provenance = json::array();
  for (const auto& p : reader.provenance_of(run->run_id))
    provenance.push_back({{"code_version", p.code_version},
                          {"compiler_flags", p.compiler_flags},
                          {"host", p.host},
                          {"seed", p.seed},
                          {"note", p.note},
                          {"recorded", store::iso8601_utc(p.recorded_ms)}});
  out["provenance"] = std::move(provenance);
  out["campaigns"] = reader.campaigns_of_run(run->run_id);
  send_json(response, out);
}

}  // namespace

void mount_run_routes(httplib::Server& server, const ApiContext& api, RunCaches& caches) {
  server.Get(R"(/api/campaigns/([^/]+)/runs)", route(list_runs, api, caches));
  server.Get(R"(/api/runs/([0-9a-f]+))", route(get_run, api));
}

}  // namespace granular::server
