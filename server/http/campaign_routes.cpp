// The campaign routes (routes.hpp lists them): create, list, describe, cancel, extend, resume,
// retry.
#include <algorithm>
#include <optional>

#include "engine/hash.hpp"
#include "server/campaign_refinement.hpp"
#include "server/cost_json.hpp"
#include "server/results_json.hpp"
#include "server/http/api_json.hpp"
#include "server/http/refinement_json.hpp"
#include "server/http/route_helpers.hpp"
#include "server/http/routes.hpp"
#include "server/json_fields.hpp"
#include "sweeps/cost.hpp"
#include "sweeps/json_input.hpp"
#include "sweeps/machine_calibration.hpp"
#include "sweeps/sweep_file.hpp"
#include "sweeps/warm_start_handover.hpp"

namespace granular::server {
namespace {

using httplib::Request;
using httplib::Response;
using nlohmann::json;

// What of the (global) Slurm job list the campaign answer shows, hashed into its tag.
std::uint64_t slurm_jobs_hash(const std::vector<store::SlurmJob>& jobs) {
  engine::Fnv1a hash;
  for (const auto& job : jobs)
    for (const std::string& part :
         {job.job_id, job.state, job.detail, std::to_string(job.workers),
          std::to_string(job.submitted_ms), std::to_string(job.updated_ms)})
      hash.add(part).add("\n");
  return hash.value() % 1000000007;
}

void list_campaigns(const ApiContext& api, const Request& request, Response& response) {
  json list = json::array();
  for (const auto& campaign : api.reader().list_campaigns())
    list.push_back(campaign_summary_json(campaign));
  const std::string body = list.dump();
  if (!answered_not_modified(request, response, body_tag(body))) send_json_text(response, body);
}

void create_campaign(const ApiContext& api, const Request& request, Response& response) {
  if (request.body.find_first_not_of(" \t\r\n") == std::string::npos)
    throw HttpError{
        400, "empty body: expected a JSON sweep, e.g. {\"name\": \"demo\", \"grid\": {...}}", ""};
  if (request.body.size() > sweeps::kMaxJsonBytes)
    throw HttpError{413,
                    "the sweep is " + std::to_string(request.body.size()) +
                        " bytes, more than the limit of " + std::to_string(sweeps::kMaxJsonBytes),
                    ""};
  // No default name: a campaign is found by its name, and a body has no file to take one from.
  sweeps::SweepSpec spec = sweeps::parse_sweep(request.body, "");
  const sweeps::Submission created =
      api.writer().with([&](store::Store& s) { return sweeps::submit_campaign(s, spec); });
  api.work_added();
  // What the whole campaign costs (sweeps/cost.hpp), the same object as `granular plan --json`
  // without the per-run list, on the same calibration as `plan --db` (never probing here: a
  // request does not spend seconds of a core; `plan --db` records the probe).
  const sweeps::MachineCalibration calibration =
      api.writer().with([&](store::Store& s) { return sweeps::cached_store_calibration(s); });
  const json estimate = campaign_estimate_json(spec.runs, sweeps::estimate_campaign(spec.runs, calibration.constants),
                                               {}, false, calibration);
  json body = {{"id", created.id},
               {"runs", created.runs},
               {"new_runs", created.new_runs},
               {"resumed", created.resumed},
               {"estimate", estimate}};
  // A refined campaign resumed with only its budget changed
  if (created.budget_changed)
    body["budget_changed"] = {{"from", created.budget_changed->from},
                              {"to", created.budget_changed->to}};
  send_json(response, body, created.resumed ? 200 : 201);
}

// The campaign's core-hours spent (measured where runs have their CPU time) and left, its ETA and
// the calibration they were priced with, null while not known.
void add_costs(json& out, const CampaignCosts::Cost& cost, const store::Campaign& campaign) {
  const bool known = cost.results_revision >= 0;
  const bool eta =
      known && campaign.status == store::CampaignStatus::active && cost.eta_seconds >= 0;
  out["core_hours_spent"] = known ? json(cost.spent / 3600) : json(nullptr);
  out["core_hours_spent_measured_runs"] = known ? json(cost.measured_runs) : json(nullptr);
  out["core_hours_left"] = known ? json(cost.left / 3600) : json(nullptr);
  out["calibration"] = known ? calibration_source_json(cost.calibration) : json(nullptr);
  out["eta_seconds"] = eta ? json(cost.eta_seconds) : json(nullptr);
  out["estimated_end"] =
      eta ? json(store::iso8601_utc(cost.computed_ms +
                                    static_cast<std::int64_t>(cost.eta_seconds * 1000)))
          : json(nullptr);
}

void get_campaign(const ApiContext& api, CampaignCaches& caches, const Request& request,
                  Response& response) {
  // The page's poll: 304 without a body while nothing it shows changed (the campaign's row
  // and runs: revision; the Slurm jobs it lists).
  const auto revisions = revisions_or_404(api.reader(), request.matches[1]);
  const auto jobs = api.reader().list_slurm_jobs();
  // Core-hours spent and left by the plan's cost model, and the ETA at the pace since the
  // campaign's first run started (what `granular run` and `serve` log; issue 21, item 17): a
  // small campaign's come with this answer, a huge one's with a later poll (the tag names them).
  const CampaignCosts::Cost cost =
      caches.costs.get(revisions.id, revisions.results_revision, std::chrono::milliseconds(500));
  const std::string route = "campaign." + std::to_string(slurm_jobs_hash(jobs)) + "." +
                            std::to_string(cost.results_revision);
  if (answered_not_modified(request, response,
                            version_tag(route.c_str(), revisions.id, revisions.revision)))
    return;
  // Kept per revision: counting the progress joins every run (0.2–0.7 s at 10 000 runs on a
  // loaded machine), and only a change of revision can change it.
  const auto cached = caches.rows.get(revisions.id, revisions.revision, [&] {
    auto found = api.reader().find_campaign(revisions.id);
    if (!found) throw HttpError{404, "no campaign " + std::string(request.matches[1]), ""};
    return VersionedCache<store::Campaign>::Entry{
        found->revision, std::make_shared<const store::Campaign>(*found)};
  });
  const store::Campaign* campaign = cached.value.get();
  json out = campaign_json(*campaign, jobs);
  add_costs(out, cost, *campaign);
  if (campaign->definition.find("\"refine\"") != std::string::npos) {
    const auto refine = caches.refinement.get(campaign->id, campaign->results_revision, [&] {
      return VersionedCache<json>::Entry{campaign->results_revision,
                                         std::make_shared<const json>(refinement_json(api.reader(), *campaign))};
    });
    if (!refine.value->is_null()) out["refine"] = *refine.value;
  }
  set_etag(response, version_tag(route.c_str(), campaign->id, campaign->revision));
  send_json_text(response, out.dump());
}

void cancel_campaign(const ApiContext& api, const Request& request, Response& response) {
  const std::int64_t id = campaign_or_404(api.reader(), request.matches[1]).id;
  int cancelled = api.writer().with([&](store::Store& s) { return s.cancel_campaign(id); });
  send_json(response, {{"id", id}, {"cancelled_runs", cancelled}});
}

// Body {"max_strain"} (optional: twice the largest max_strain among the campaign's runs).
void extend_campaign(const ApiContext& api, const Request& request, Response& response) {
  const std::int64_t id = campaign_or_404(api.reader(), request.matches[1]).id;
  json body = parse_body(request);
  if (!body.is_object())
    throw HttpError{400, "the body must be an object like {\"max_strain\": 100}", ""};
  require_keys(body, {"max_strain"});
  std::optional<double> max_strain;
  if (body.contains("max_strain")) {
    const json& value = body["max_strain"];
    if (!value.is_number() || !(value.get<double>() > 0) || !std::isfinite(value.get<double>()))
      throw HttpError{400, "/max_strain: " + value.dump() + " must be a number > 0", "/max_strain"};
    max_strain = value.get<double>();
  }
  int reopened = api.writer().with([&](store::Store& s) {
    double target = 0;
    if (max_strain) {
      target = *max_strain;
    } else {
      // No target given: twice the largest max_strain among the campaign's runs.
      for (const auto& run : s.runs_of_campaign(id))
        target = std::max(
            target, run.parameters.convergence.max_strain * api.options().default_extend_factor);
    }
    if (target <= 0) throw store::NotFoundError("no campaign " + std::to_string(id));
    return s.extend_campaign(id, target);
  });
  api.work_added();
  send_json(response, {{"id", id}, {"reopened_runs", reopened}});
}

// Resume: the campaign's own sweep submitted again (as `granular run` with its file does): a
// cancelled campaign becomes active and its cancelled runs pending (store/transitions.hpp).
void resume_campaign(const ApiContext& api, const Request& request, Response& response) {
  const store::Campaign campaign = campaign_or_404(api.reader(), request.matches[1]);
  sweeps::SweepSpec spec = sweeps::parse_sweep(campaign.definition, campaign.name);
  spec.name = campaign.name;
  spec.definition = campaign.definition;
  const store::CampaignCreated resumed =
      api.writer().with([&](store::Store& s) { return sweeps::submit_campaign(s, spec); });
  api.work_added();
  const auto after = api.reader().find_campaign(resumed.id);
  send_json(response,
            {{"id", resumed.id}, {"status", after ? store::to_string(after->status) : "active"}});
}

void retry_campaign(const ApiContext& api, const Request& request, Response& response) {
  const std::int64_t id = campaign_or_404(api.reader(), request.matches[1]).id;
  int retried = api.writer().with([&](store::Store& s) { return s.retry_failed_runs(id); });
  api.work_added();
  send_json(response, {{"id", id}, {"retried_runs", retried}});
}

}  // namespace

void mount_campaign_routes(httplib::Server& server, const ApiContext& api, CampaignCaches& caches) {
  server.Get("/api/campaigns", route(list_campaigns, api));
  server.Post("/api/campaigns", route(create_campaign, api));
  server.Get(R"(/api/campaigns/([^/]+))", route(get_campaign, api, caches));
  server.Post(R"(/api/campaigns/([^/]+)/cancel)", route(cancel_campaign, api));
  server.Post(R"(/api/campaigns/([^/]+)/extend)", route(extend_campaign, api));
  server.Post(R"(/api/campaigns/([^/]+)/resume)", route(resume_campaign, api));
  server.Post(R"(/api/campaigns/([^/]+)/retry)", route(retry_campaign, api));
}

}  // namespace granular::server
