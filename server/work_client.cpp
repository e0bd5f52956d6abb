#include "server/work_client.hpp"

#include <limits>

#include <nlohmann/json.hpp>
#include <sstream>

#include "server/run_parameters_json.hpp"
#include "server/worker_protocol.hpp"
#include "sweeps/json_input.hpp"

namespace granular::server {
namespace {

using nlohmann::json;

// Sorts an httplib result into answered / unreachable / refused; 401 throws.
template <class T>
bool classify(const httplib::Result& result, Reply<T>& reply) {
  if (!result) {
    reply.reach = Reach::unreachable;
    reply.error = "cannot reach the server: " + httplib::to_string(result.error());
    return false;
  }
  if (result->status == 401) throw UnauthorizedError();
  if (result->status >= 200 && result->status < 300) {
    reply.reach = Reach::answered;
    return true;
  }
  reply.reach = result->status >= 500 ? Reach::unreachable : Reach::refused;
  reply.error = "HTTP " + std::to_string(result->status) + " from server: " + result->body;
  return false;
}

std::string bytes_as_body(std::span<const std::byte> bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

}  // namespace

WorkClient::WorkClient(const std::string& server_url, const std::string& token, std::string worker_name)
    : http_(server_url), worker_name_(std::move(worker_name)) {
  if (!token.empty()) http_.set_bearer_token_auth(token);
  http_.set_connection_timeout(5);
  // The server restores every checkpoint it receives (MBs for large cells) before answering.
  http_.set_read_timeout(120);
  http_.set_write_timeout(120);
}

Reply<std::optional<WorkLease>> WorkClient::lease() {
  Reply<std::optional<WorkLease>> reply;
  auto result =
      http_.Post("/api/work/lease", json(LeaseRequest{worker_name_}).dump(), "application/json");
  if (!classify(result, reply)) return reply;
  if (result->status == 204) return reply;
  try {
    // Within sweeps/json_input.hpp's limits: a server answer is input too.
    const LeaseGrant grant = sweeps::parse_json(result->body).get<LeaseGrant>();
    WorkLease lease;
    lease.run_id = grant.run_id;
    lease.lease_id = grant.lease_id;
    lease.attempts = grant.attempts;
    lease.lease_length = std::chrono::seconds(grant.lease_seconds);
    lease.has_checkpoint = grant.has_checkpoint;
    lease.parameters = run_parameters_from_json(grant.parameters);
    reply.value = std::move(lease);
  } catch (const std::exception& e) {
    // A server of another version: its leases cannot be understood, retrying will not help.
    reply.reach = Reach::refused;
    reply.error = std::string("cannot read the lease answer: ") + e.what();
  }
  return reply;
}

Reply<std::optional<store::Checkpoint>> WorkClient::checkpoint_of(const std::string& run_id) {
  Reply<std::optional<store::Checkpoint>> reply;
  auto result = http_.Get("/api/work/" + run_id + "/checkpoint");
  if (result && result->status == 404) {
    reply.reach = Reach::answered;
    return reply;
  }
  if (!classify(result, reply)) return reply;
  const auto* data = reinterpret_cast<const std::byte*>(result->body.data());
  store::Checkpoint checkpoint;
  checkpoint.data.assign(data, data + result->body.size());
  try {
    checkpoint.strain = std::stod(result->get_header_value("X-Strain"));
  } catch (const std::exception&) {
    checkpoint.strain = std::numeric_limits<double>::quiet_NaN();  // a server that did not say
  }
  reply.value = std::move(checkpoint);
  return reply;
}

Reply<Renewal> WorkClient::post_for_renewal(const WorkLease& lease, const std::string& route, const std::string& query,
                                            const std::string& body, const std::string& content_type) {
  Reply<Renewal> reply;
  std::string path = "/api/work/" + lease.run_id + "/" + route + "?lease=" + std::to_string(lease.lease_id) + query;
  auto result = http_.Post(path, body, content_type);
  if (!classify(result, reply)) return reply;
  try {
    // Within sweeps/json_input.hpp's limits: a server answer is input too.
    reply.value = sweeps::parse_json(result->body).get<Renewal>();
  } catch (const std::exception& e) {
    reply.reach = Reach::refused;
    reply.error = std::string("cannot read the answer to ") + route + ": " + e.what();
  }
  return reply;
}

Reply<Renewal> WorkClient::checkpoint(const WorkLease& lease, double strain,
                                      std::span<const std::byte> state, double cpu_seconds) {
  std::ostringstream query;
  query.precision(17);
  query << "&strain=" << strain << cpu_seconds_query(cpu_seconds);
  return post_for_renewal(lease, "checkpoint", query.str(), bytes_as_body(state), "application/octet-stream");
}

Reply<Renewal> WorkClient::heartbeat(const WorkLease& lease, double strain, double mu, double mu_err) {
  const json progress = Heartbeat{strain, mu, mu_err};  // NaN (no estimate yet) as null
  return post_for_renewal(lease, "heartbeat", "", progress.dump(), "application/json");
}

Reply<Renewal> WorkClient::provenance(const WorkLease& lease, const store::Provenance& provenance) {
  const json record = ProvenanceReport{provenance.note, provenance.host, provenance.code_version,
                                        provenance.compiler_flags, provenance.seed};
  return post_for_renewal(lease, "provenance", "", record.dump(), "application/json");
}

Reply<Renewal> WorkClient::result(const WorkLease& lease, std::span<const std::byte> finished_state,
                                  double cpu_seconds) {
  return post_for_renewal(lease, "result", cpu_seconds_query(cpu_seconds),
                          bytes_as_body(finished_state), "application/octet-stream");
}

Reply<Renewal> WorkClient::release(const WorkLease& lease) {
  return post_for_renewal(lease, "release", "", "", "application/json");
}

Reply<Renewal> WorkClient::fail(const WorkLease& lease, const std::string& message) {
  return post_for_renewal(lease, "fail", "", json(FailureReport{message}).dump(), "application/json");
}

}  // namespace granular::server
