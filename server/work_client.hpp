#pragma once
// The worker's side of the worker protocol (/api/work/..., docs/design.md §3) over HTTP: one call
// per route, each answering what the server said or that it could not be reached. Retrying is
// the caller's business (server/backoff.hpp); every write carries the lease, so the server
// refuses a late or repeated one and a retry is always safe. The messages are
// server/worker_protocol.hpp's, as the server's routes read and write them.
#include <httplib.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/parameters.hpp"
#include "server/worker_protocol.hpp"
#include "store/store.hpp"

namespace granular::server {

// 401: the token is wrong or missing. Retrying cannot help.
class UnauthorizedError : public std::runtime_error {
 public:
  UnauthorizedError() : std::runtime_error("401 from server: wrong or missing token") {}
};

struct WorkLease {
  std::string run_id;
  std::int64_t lease_id = 0;
  int attempts = 0;
  std::chrono::seconds lease_length{180};
  bool has_checkpoint = false;
  engine::RunParameters parameters;
};

// How a call went.
enum class Reach {
  answered,     // 2xx
  unreachable,  // no connection, a timeout, or a 5xx: the server may come back
  refused,      // another 4xx: repeating the same request will not change the answer
};

template <class T>
struct Reply {
  Reach reach = Reach::unreachable;
  T value{};
  std::string error;  // what went wrong when not answered
};

class WorkClient {
 public:
  // `server_url`: http://HOST:PORT. One client per thread (httplib::Client is not shared).
  WorkClient(const std::string& server_url, const std::string& token, std::string worker_name);

  // A run to do, or none (204) in value. Throws UnauthorizedError.
  Reply<std::optional<WorkLease>> lease();
  // The run's latest checkpoint with its strain; none if the server has none (404).
  Reply<std::optional<store::Checkpoint>> checkpoint_of(const std::string& run_id);

  // Each write below carries the lease; its answer's `wanted` false means stop this run
  // (cancelled, or the lease was lost to another worker).
  // Records where and with which build this worker executes the run (renews the lease).
  Reply<Renewal> provenance(const WorkLease& lease, const store::Provenance& provenance);
  // `cpu_seconds` (checkpoint, result): the thread CPU seconds spent on the run since the last
  // write the server stored (?cpu_seconds=, worker_protocol.hpp); 0 sends none.
  Reply<Renewal> checkpoint(const WorkLease& lease, double strain, std::span<const std::byte> state,
                            double cpu_seconds = 0);
  // Renews the lease and reports the run's strain and μ ± error (the dashboard's live progress).
  Reply<Renewal> heartbeat(const WorkLease& lease, double strain, double mu, double mu_err);
  // `finished_state`: the finished simulation's checkpoint (the server reads the results).
  Reply<Renewal> result(const WorkLease& lease, std::span<const std::byte> finished_state,
                        double cpu_seconds = 0);
  Reply<Renewal> release(const WorkLease& lease);
  Reply<Renewal> fail(const WorkLease& lease, const std::string& message);

 private:
  Reply<Renewal> post_for_renewal(const WorkLease& lease, const std::string& route, const std::string& query,
                                  const std::string& body, const std::string& content_type);

  httplib::Client http_;
  std::string worker_name_;
};

}  // namespace granular::server
