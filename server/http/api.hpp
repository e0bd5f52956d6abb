#pragma once
// The HTTP API of docs/design.md §3 as one route table (cpp-httplib, regex routes). Reads use a
// read-only SQLite connection per server thread (WAL: they never block the campaign); writes go
// through the service's one writer connection.
#include <chrono>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "server/http/campaign_costs.hpp"
#include "store/store.hpp"
#include "sweeps/analysis/analysis_cache.hpp"
#include "sweeps/analysis/gamma_pdf_fit.hpp"

namespace httplib {
class Server;
}

namespace granular::server {

struct ApiOptions {
  std::string db_path;
  std::string token;                              // empty: no authentication (loopback only)
  std::string web_root;                           // the dashboard's folder (index.html)
  std::size_t max_body_bytes = 64 * 1024 * 1024;  // larger bodies get 413 (checkpoints are MBs)
  std::chrono::seconds lease{180};                // a remote worker must renew within this
  double default_extend_factor = 2;               // POST /extend without max_strain: ×2
};

class Api {
 public:
  // `work_added` is called after a campaign was created, extended or retried (wakes local
  // workers).
  Api(ApiOptions options, store::SharedStore& writer, std::function<void()> work_added);
  void mount(httplib::Server& server);

  const ApiOptions& options() const { return options_; }

 private:
  // What the analysis routes answer, serialised once per campaign results_revision.
  struct AnalysisBodies {
    std::string fits, crossovers, gamma_pdfs;
  };
  using CachedBodies = analysis::VersionedCache<AnalysisBodies>::Entry;

  store::Store& reader();
  CachedBodies analysis_of(const store::CampaignRevisions& campaign);
  // `fields`: the canonical ?fields= list, empty for every key.
  analysis::VersionedCache<std::string>::Entry runs_body_of(
      const store::CampaignRevisions& campaign, const std::string& fields);

  ApiOptions options_;
  store::SharedStore& writer_;
  std::function<void()> work_added_;

  // Per campaign, keyed by its change counters; no lock is shared between campaigns.
  analysis::VersionedCache<AnalysisBodies> analysis_cache_;  // by results_revision
  // Each run's Γ̇ p.d.f. fit, by its histogram (edges, densities): the bulk of a campaign's
  // analysis (~10 ms a run), redone at a new results_revision only for the runs that changed.
  analysis::PerRunMemo<std::pair<std::vector<double>, std::vector<double>>, analysis::GammaPdfFit>
      gamma_pdf_fits_;
  analysis::VersionedCache<store::Campaign>
      campaigns_cache_;  // the campaign answer's row, by revision
  // The campaign answer's core-hours and ETA, off the request path (campaign_costs.hpp).
  CampaignCosts campaign_costs_{options_.db_path};
  // by revision, one cache per ?fields= list ("" = every key)
  std::mutex runs_caches_mutex_;  // only for finding a list's cache
  std::map<std::string, std::unique_ptr<analysis::VersionedCache<std::string>>> runs_caches_;
};

}  // namespace granular::server
