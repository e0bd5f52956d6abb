#pragma once
// The HTTP API of docs/design.md §3 as one route table (cpp-httplib, regex routes). Reads use a
// read-only SQLite connection per server thread (WAL: they never block the campaign); writes go
// through the service's one writer connection.
#include <chrono>
#include <cstddef>
#include <functional>
#include <map>
#include <mutex>
#include <string>

#include "store/store.hpp"
#include "sweeps/analysis/campaign_analysis.hpp"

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
  store::Store& reader();
  analysis::CampaignAnalysis analysis_of(std::int64_t campaign_id);

  ApiOptions options_;
  store::SharedStore& writer_;
  std::function<void()> work_added_;

  struct CachedAnalysis {
    std::string signature;  // what the analysis was computed from (progress + update time)
    analysis::CampaignAnalysis analysis;
  };
  std::mutex compute_mutex_;  // held while an analysis is computed
  std::mutex cache_mutex_;
  std::map<std::int64_t, CachedAnalysis> analysis_cache_;
};

}  // namespace granular::server
