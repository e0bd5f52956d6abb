// The worker protocol's routes (routes.hpp lists them; the messages are
// server/worker_protocol.hpp's).
#include <cmath>
#include <exception>
#include <limits>
#include <span>
#include <utility>

#include "engine/simulation.hpp"
#include "server/http/route_helpers.hpp"
#include "server/http/routes.hpp"
#include "server/run_parameters_json.hpp"
#include "server/worker_protocol.hpp"
#include "sweeps/sweep_file.hpp"
#include "sweeps/warm_start_handover.hpp"

namespace granular::server {
namespace {

using httplib::Request;
using httplib::Response;
using nlohmann::json;

// The lease a worker write carries: ?lease=N on the URL.
store::LeaseRef lease_of(const Request& request) {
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

std::chrono::milliseconds lease_length(const ApiContext& api) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(api.options().lease);
}

// The max_strain of the run (infinite for a run the store does not know: the lease check that
// follows refuses it).
double max_strain_of(const store::Store& reader, const std::string& run_id) {
  const auto run = reader.find_run(run_id);
  return run ? run->parameters.convergence.max_strain : std::numeric_limits<double>::infinity();
}

// The answer to a write: go on unless the run is no longer wanted, the lease was lost or the
// run has finished.
void send_renewal(Response& response, store::WriteOutcome outcome, bool wanted) {
  send_json(response, Renewal{store::to_string(outcome),
                              wanted && outcome != store::WriteOutcome::stale_lease &&
                                  outcome != store::WriteOutcome::run_finished});
}

// Renews the lease and, if that was stored, does `also` with the store (its outcome is the
// answer's); answers whether the worker should go on.
template <class Also>
void renew_and(const ApiContext& api, const store::LeaseRef& lease, Response& response, Also also) {
  auto [outcome, wanted] = api.writer().with([&](store::Store& s) {
    store::WriteOutcome renewed = s.renew_lease(lease, lease_length(api));
    if (renewed == store::WriteOutcome::stored) renewed = also(s);
    return std::pair{renewed, s.run_wanted(lease.run_id)};
  });
  send_renewal(response, outcome, wanted);
}

void grant_lease(const ApiContext& api, const Request& request, Response& response) {
  const LeaseRequest asked = parse_body(request).get<LeaseRequest>();
  const std::string worker = asked.worker.value_or(request.remote_addr);
  sweeps::check_name("/worker", worker);  // shown in the run lists as a campaign name is
  store::ClaimRequest claim;
  claim.worker = "remote:" + worker;
  claim.lease = lease_length(api);
  // The worker records its own provenance (its host and build) when it starts the run.
  auto claimed = api.writer().with([&](store::Store& s) { return s.claim_next_run(claim); });
  if (!claimed && api.options().when_idle && api.options().when_idle())
    claimed = api.writer().with([&](store::Store& s) { return s.claim_next_run(claim); });
  if (!claimed) {
    response.status = 204;
    return;
  }
  send_json(response, LeaseGrant{claimed->lease.run_id, claimed->lease.lease_id, claimed->attempts,
                                 api.options().lease.count(), claimed->checkpoint.has_value(),
                                 run_parameters_to_json(claimed->parameters)});
}

void get_checkpoint(const ApiContext& api, const Request& request, Response& response) {
  auto checkpoint = api.reader().load_checkpoint(request.matches[1]);
  if (!checkpoint)
    throw HttpError{404, "no checkpoint for run " + std::string(request.matches[1]), ""};
  response.set_header("X-Strain", std::to_string(checkpoint->strain));
  response.set_content(
      std::string(reinterpret_cast<const char*>(checkpoint->data.data()), checkpoint->data.size()),
      "application/octet-stream");
}

// A checkpoint also renews the lease; `continue: false` tells the worker to stop (cancelled).
void save_checkpoint(const ApiContext& api, const Request& request, Response& response) {
  store::LeaseRef lease = lease_of(request);
  // The whole text a number (stod alone takes "0.5abc", "nan", "inf"), in [0, the run's
  // max_strain].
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
  const double cpu_seconds = read_cpu_seconds(request.get_param_value("cpu_seconds"));
  const engine::RunResults so_far = engine::Simulation::restore(bytes_of(request.body)).results();
  const double max_strain = max_strain_of(api.reader(), lease.run_id);
  if (!strain_within_run(strain, max_strain))
    throw HttpError{400,
                    "strain " + strain_text + ": must be in [0, the run's max_strain " +
                        json(max_strain).dump() + "]",
                    "strain"};
  renew_and(api, lease, response, [&](store::Store& s) {
    store::WriteOutcome saved =
        s.save_checkpoint(lease, strain, bytes_of(request.body), cpu_seconds);
    if (saved == store::WriteOutcome::stored) s.append_series(lease, 0, so_far.series);
    return saved;
  });
}

// The run's live progress for the dashboard, checked before the lease is renewed.
void record_heartbeat(const ApiContext& api, const Request& request, Response& response) {
  store::LeaseRef lease = lease_of(request);
  const Heartbeat progress = read_heartbeat(
      parse_body(request), [&] { return max_strain_of(api.reader(), lease.run_id); });
  renew_and(api, lease, response, [&](store::Store& s) {
    if (std::isfinite(progress.strain))
      s.report_progress(lease, progress.strain, progress.mu, progress.mu_err);
    return store::WriteOutcome::stored;
  });
}

// Where and with which build the worker executes the run (one provenance record).
void record_provenance(const ApiContext& api, const Request& request, Response& response) {
  store::LeaseRef lease = lease_of(request);
  const ProvenanceReport report = parse_body(request).get<ProvenanceReport>();
  store::Provenance record;
  record.note = report.note;
  record.host = report.host;
  record.code_version = report.code_version;
  record.compiler_flags = report.compiler_flags;
  record.seed = report.seed;
  renew_and(api, lease, response, [&](store::Store& s) {
    s.add_provenance(lease.run_id, record);
    return store::WriteOutcome::stored;
  });
}

void take_result(const ApiContext& api, const Request& request, Response& response) {
  store::LeaseRef lease = lease_of(request);
  const double cpu_seconds = read_cpu_seconds(request.get_param_value("cpu_seconds"));
  engine::Simulation finished = engine::Simulation::restore(bytes_of(request.body));
  if (!finished.done()) throw HttpError{400, "the simulation in the body has not finished", "body"};
  // With the result, the starting states of the runs that warm-start from this one.
  store::WriteOutcome outcome = api.writer().with([&](store::Store& s) {
    return sweeps::finish_and_hand_over(s, lease, finished, cpu_seconds);
  });
  api.work_added();
  send_renewal(response, outcome, false);
}

void release_run(const ApiContext& api, const Request& request, Response& response) {
  store::LeaseRef lease = lease_of(request);
  store::WriteOutcome outcome =
      api.writer().with([&](store::Store& s) { return s.release_run(lease); });
  api.work_added();
  send_renewal(response, outcome, false);
}

void fail_run(const ApiContext& api, const Request& request, Response& response) {
  store::LeaseRef lease = lease_of(request);
  const FailureReport failure = parse_body(request).get<FailureReport>();
  store::WriteOutcome outcome =
      api.writer().with([&](store::Store& s) { return s.fail_run(lease, failure.message); });
  send_renewal(response, outcome, false);
}

}  // namespace

void mount_work_routes(httplib::Server& server, const ApiContext& api) {
  server.Post("/api/work/lease", route(grant_lease, api));
  server.Get(R"(/api/work/([0-9a-f]+)/checkpoint)", route(get_checkpoint, api));
  server.Post(R"(/api/work/([0-9a-f]+)/checkpoint)", route(save_checkpoint, api));
  server.Post(R"(/api/work/([0-9a-f]+)/heartbeat)", route(record_heartbeat, api));
  server.Post(R"(/api/work/([0-9a-f]+)/provenance)", route(record_provenance, api));
  server.Post(R"(/api/work/([0-9a-f]+)/result)", route(take_result, api));
  server.Post(R"(/api/work/([0-9a-f]+)/release)", route(release_run, api));
  server.Post(R"(/api/work/([0-9a-f]+)/fail)", route(fail_run, api));
}

}  // namespace granular::server
