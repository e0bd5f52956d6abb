#pragma once
// The worker protocol's JSON messages (/api/work/..., docs/design.md §3), each defined once here
// and used by both sides: the server's routes (server/http/work_routes.cpp) and the worker's
// client (server/work_client.cpp). Checkpoints and results are not JSON: they travel as the
// engine's binary checkpoint, a checkpoint's strain as ?strain= on the way up and as the
// X-Strain header on the way down, the lease as ?lease= on every write.
//
// What the server reads from a worker is checked as it is read: from_json throws FieldError
// (server/json_fields.hpp) naming the JSON pointer and the rule, and the server answers 400 with
// them. What the worker reads from the server is read by nlohmann's own rules (a missing key or a
// wrong type throws nlohmann::json::exception): extra keys are allowed, so a server may add some.
#include <cstdint>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace granular::server {

// POST /api/work/lease, the worker to the server. The whole body is optional: without a name (or
// with one that is not a string) the server names the worker by its address. The name is shown
// in the run lists, so it is a name as a campaign's is (sweeps::check_name, the server's check).
struct LeaseRequest {
  std::optional<std::string> worker;
};
void to_json(nlohmann::json& out, const LeaseRequest& request);
void from_json(const nlohmann::json& in, LeaseRequest& request);

// The answer to a lease (200; 204 without a body when no run is ready): the run, the lease every
// write carries, how often the run was claimed before, how long the lease lasts unless renewed,
// whether GET /api/work/{run}/checkpoint has a state to continue from, and the run's parameters
// as a one-run sweep file (server/run_parameters_json.hpp).
struct LeaseGrant {
  std::string run_id;
  std::int64_t lease_id = 0;
  int attempts = 0;
  std::int64_t lease_seconds = 0;
  bool has_checkpoint = false;
  nlohmann::json parameters;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(LeaseGrant, run_id, lease_id, attempts, lease_seconds,
                                   has_checkpoint, parameters)

// The answer to every write of a lease (checkpoint, heartbeat, provenance, result, release,
// fail): the store's outcome ("stored", "duplicate", "stale_lease", ...) and, as "continue",
// whether the worker should go on with the run (false: cancelled, or the lease was lost).
struct Renewal {
  std::string outcome;
  bool wanted = true;
};
void to_json(nlohmann::json& out, const Renewal& renewal);
void from_json(const nlohmann::json& in, Renewal& renewal);

// A run stops on the first step at or past its max_strain, so a worker's last strain may pass it
// by that step: 1 % is allowed beyond it, no more.
inline constexpr double kStrainOvershoot = 1.01;
// A strain a worker reports (a heartbeat's, a checkpoint's): in [0, 1.01 × the run's max_strain].
bool strain_within_run(double strain, double max_strain);

// ?cpu_seconds= on POST /api/work/{run}/checkpoint and /result: the thread CPU seconds the
// worker's simulation used on the run since the previous write the server stored, added to the
// run's (store::RunRecord::cpu_seconds). Optional: a worker of an older build sends none, and its
// runs stay unmeasured. cpu_seconds_query gives "&cpu_seconds=X" ("" for 0: nothing measured);
// read_cpu_seconds reads the parameter's text ("" reads as 0) and throws FieldError unless it is
// a finite number >= 0.
std::string cpu_seconds_query(double cpu_seconds);
double read_cpu_seconds(const std::string& text);

// POST /api/work/{run}/heartbeat: the run's live progress for the dashboard (it renews the lease
// too; an empty body only renews it). Each is a number or null (NaN here: no estimate yet): the
// strain within the run (strain_within_run), μ finite, its error >= 0.
struct Heartbeat {
  double strain = std::numeric_limits<double>::quiet_NaN();
  double mu = std::numeric_limits<double>::quiet_NaN();
  double mu_err = std::numeric_limits<double>::quiet_NaN();
};
void to_json(nlohmann::json& out, const Heartbeat& heartbeat);
// The server's read: checks the keys in the order strain, mu, mu_err, and the strain against the
// run's max_strain, asked only when the heartbeat carries a strain. Throws FieldError.
Heartbeat read_heartbeat(const nlohmann::json& in, const std::function<double()>& max_strain);
// The same without a run to hold the strain to (any strain >= 0).
void from_json(const nlohmann::json& in, Heartbeat& heartbeat);

// POST /api/work/{run}/provenance: where and with which build the worker executes the run (the
// store's record of it, store::Provenance, without the time the server stamps it with). Every
// key is required: the strings as strings, the seed an integer >= 0.
struct ProvenanceReport {
  std::string note;
  std::string host;
  std::string code_version;
  std::string compiler_flags;
  std::uint64_t seed = 0;
};
void to_json(nlohmann::json& out, const ProvenanceReport& report);
void from_json(const nlohmann::json& in, ProvenanceReport& report);

// POST /api/work/{run}/fail: why the run failed on the worker. The body is optional: without a
// message (or with one that is not a string) the run failed "on the worker".
struct FailureReport {
  std::string message = "failed on the worker";
};
void to_json(nlohmann::json& out, const FailureReport& failure);
void from_json(const nlohmann::json& in, FailureReport& failure);

}  // namespace granular::server
