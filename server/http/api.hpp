#pragma once
// The HTTP API of docs/design.md §3: one route table (cpp-httplib, regex routes) over the route
// modules of this folder, one per concern: campaigns, runs, analysis, the worker protocol, Slurm
// jobs and the dashboard's files. Reads use a read-only SQLite connection per server thread (WAL:
// they never block the campaign); writes go through the service's one writer connection.
#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "store/store.hpp"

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
  // Asked when a remote worker's lease finds no run ready: may add runs (a campaign's
  // refinement round, refinement::IdleRefinement); true if it did, and the claim is tried again.
  std::function<bool()> when_idle;
};

// What every route module works with: the options, the service's one writer connection, a
// read-only connection per server thread, and the hook that wakes local workers.
class ApiContext {
 public:
  ApiContext(ApiOptions options, store::SharedStore& writer, std::function<void()> work_added)
      : options_(std::move(options)), writer_(writer), work_added_(std::move(work_added)) {}

  const ApiOptions& options() const { return options_; }
  store::SharedStore& writer() const { return writer_; }
  // This server thread's read-only connection to the database.
  store::Store& reader() const;
  // Called after a campaign was created, extended, resumed or retried, and after a remote
  // worker handed a run back or finished it (wakes local workers).
  void work_added() const {
    if (work_added_) work_added_();
  }

 private:
  ApiOptions options_;
  store::SharedStore& writer_;
  std::function<void()> work_added_;
};

// What the route modules keep between requests (server/http/routes.hpp), for the Api's life.
struct CampaignCaches;
struct RunCaches;
struct AnalysisCaches;

class Api {
 public:
  // `work_added` is called after a campaign was created, extended or retried (wakes local
  // workers).
  Api(ApiOptions options, store::SharedStore& writer, std::function<void()> work_added);
  ~Api();
  // The route modules hold on to this Api's context: it stays where it was built.
  Api(const Api&) = delete;
  Api& operator=(const Api&) = delete;

  void mount(httplib::Server& server);

  const ApiOptions& options() const { return context_.options(); }

 private:
  ApiContext context_;
  std::unique_ptr<CampaignCaches> campaigns_;
  std::unique_ptr<RunCaches> runs_;
  std::unique_ptr<AnalysisCaches> analysis_;
};

}  // namespace granular::server
