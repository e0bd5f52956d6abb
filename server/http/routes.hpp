#pragma once
// The route modules of the API, one source file per concern, each a mount_* function that
// registers its routes (the Api's route table calls them in this order; the dashboard's catch-all
// GET comes last). What a module keeps between requests is its caches, owned by the Api.
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "analysis/gamma_pdf_fit.hpp"
#include "server/http/analysis_cache.hpp"
#include "server/http/api.hpp"
#include "server/http/campaign_costs.hpp"

namespace httplib {
class Server;
}

namespace granular::server {

// --- campaign_routes.cpp -------------------------------------------------------------------------
// POST and GET /api/campaigns, GET /api/campaigns/{id or name} (the page's poll, with the
// campaign's core-hours and ETA), and POST its /cancel, /extend, /resume and /retry.
struct CampaignCaches {
  explicit CampaignCaches(std::string db_path) : costs(std::move(db_path)) {}
  // The campaign answer's row, by revision.
  VersionedCache<store::Campaign> rows;
  // The campaign answer's core-hours and ETA, off the request path (campaign_costs.hpp).
  CampaignCosts costs;
  // A refined campaign's "refine" (the policy's assessment, server/campaign_refinement.hpp), by
  // results_revision: it runs the analysis.
  VersionedCache<nlohmann::json> refinement;
};
void mount_campaign_routes(httplib::Server& server, const ApiContext& api, CampaignCaches& caches);

// --- run_routes.cpp ------------------------------------------------------------------------------
// GET /api/campaigns/{id or name}/runs (JSON, ?fields= to pick keys, or ?format=csv) and
// GET /api/runs/{run_id} (one run with its series, histogram, provenance and campaigns).
struct RunCaches {
  // A campaign's runs answer by revision, one cache per ?fields= list ("" = every key).
  std::map<std::string, std::unique_ptr<VersionedCache<std::string>>> by_fields;
  std::mutex mutex;  // only for finding a list's cache
};
void mount_run_routes(httplib::Server& server, const ApiContext& api, RunCaches& caches);

// --- analysis_routes.cpp -------------------------------------------------------------------------
// GET /api/campaigns/{id or name}/fits, /crossovers and /gamma_pdfs: three answers of one
// computation per campaign results_revision (analysis/).
struct AnalysisBodies {
  std::string fits, crossovers, gamma_pdfs;
};
struct AnalysisCaches {
  // The three answers, serialised once per campaign results_revision; no lock is shared
  // between campaigns.
  VersionedCache<AnalysisBodies> bodies;
  // Each run's Γ̇ p.d.f. fit, by its histogram (edges, densities): the bulk of a campaign's
  // analysis (~10 ms a run), redone at a new results_revision only for the runs that changed.
  PerRunMemo<std::pair<std::vector<double>, std::vector<double>>, analysis::GammaPdfFit>
      gamma_pdf_fits;
};
void mount_analysis_routes(httplib::Server& server, const ApiContext& api, AnalysisCaches& caches);

// --- work_routes.cpp -----------------------------------------------------------------------------
// The worker protocol (issue 6; its messages are server/worker_protocol.hpp's):
//   POST /api/work/lease                          -> a LeaseGrant, or 204 when nothing is ready
//   GET  /api/work/{run}/checkpoint               -> the run's latest checkpoint (X-Strain), or 404
//   POST /api/work/{run}/checkpoint?lease=L&strain=X  body: a checkpoint          -> Renewal
//   POST /api/work/{run}/heartbeat?lease=L        body: a Heartbeat (optional)     -> Renewal
//   POST /api/work/{run}/provenance?lease=L       body: a ProvenanceReport         -> Renewal
//   POST /api/work/{run}/result?lease=L           body: the finished checkpoint    -> Renewal
//   POST /api/work/{run}/release?lease=L                                           -> Renewal
//   POST /api/work/{run}/fail?lease=L             body: a FailureReport (optional) -> Renewal
// Checkpoints and results travel as the engine's binary blobs: the result is the finished
// simulation's checkpoint, from which the server reads the statistics itself, so they are
// bit-identical to a local run's. Every write carries the lease, so the store refuses a late or
// repeated one (stale_lease, duplicate) instead of applying it twice.
void mount_work_routes(httplib::Server& server, const ApiContext& api);

// --- slurm_routes.cpp ----------------------------------------------------------------------------
// POST /api/slurm/jobs, body {"job_id", "workers", "detail"}: `granular slurm submit` records the
// job array of workers it started, so the service polls it (one batched squeue,
// server/slurm_poller.hpp) and the campaign page lists it.
void mount_slurm_routes(httplib::Server& server, const ApiContext& api);

// --- schema_routes.cpp ---------------------------------------------------------------------------
// GET /api/schema: the parameter table (name, section, unit, help, range, sweep default), the
// statistics (key, unit, meaning, reducer) and the run statuses (name, meaning, kinds), from the
// engine's tables (engine/schema/).
void mount_schema_routes(httplib::Server& server);

// --- dashboard_routes.cpp ------------------------------------------------------------------------
// GET of any other path: the file of the dashboard's allow-list (server/web_root.hpp) under
// ApiOptions::web_root, not the folder: web/ also holds its tests, package files and
// node_modules. Mounted last: every other GET route comes first. Unknown paths get the error
// handler's 404.
void mount_dashboard_routes(httplib::Server& server, const ApiContext& api);

}  // namespace granular::server
