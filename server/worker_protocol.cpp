#include "server/worker_protocol.hpp"

#include <cmath>
#include <exception>
#include <sstream>

#include "server/json_fields.hpp"
#include "server/results_json.hpp"

namespace granular::server {

using nlohmann::json;

void to_json(json& out, const LeaseRequest& request) {
  out = json::object();
  if (request.worker) out["worker"] = *request.worker;
}

void from_json(const json& in, LeaseRequest& request) {
  request.worker.reset();
  if (!in.is_object()) return;
  require_keys(in, {"worker"});
  if (const auto it = in.find("worker"); it != in.end() && it->is_string())
    request.worker = it->get<std::string>();
}

void to_json(json& out, const Renewal& renewal) {
  out = {{"outcome", renewal.outcome}, {"continue", renewal.wanted}};
}

void from_json(const json& in, Renewal& renewal) {
  renewal.outcome = in.at("outcome").get<std::string>();
  renewal.wanted = in.at("continue").get<bool>();
}

bool strain_within_run(double strain, double max_strain) {
  return strain >= 0 && strain <= kStrainOvershoot * max_strain;
}

std::string cpu_seconds_query(double cpu_seconds) {
  if (!(cpu_seconds > 0) || !std::isfinite(cpu_seconds)) return "";
  std::ostringstream query;
  query.precision(17);
  query << "&cpu_seconds=" << cpu_seconds;
  return query.str();
}

double read_cpu_seconds(const std::string& text) {
  if (text.empty()) return 0;
  // The whole text a number (stod alone takes "0.5abc", "nan", "inf").
  double seconds = std::numeric_limits<double>::quiet_NaN();
  std::size_t used = 0;
  try {
    seconds = std::stod(text, &used);
  } catch (const std::exception&) {
  }
  if (used != text.size() || !std::isfinite(seconds) || seconds < 0)
    throw FieldError("cpu_seconds " + text + ": must be a number >= 0 (thread CPU seconds)",
                     "cpu_seconds");
  return seconds;
}

void to_json(json& out, const Heartbeat& heartbeat) {
  // NaN (no estimate yet) travels as null.
  out = {{"strain", number(heartbeat.strain)},
         {"mu", number(heartbeat.mu)},
         {"mu_err", number(heartbeat.mu_err)}};
}

Heartbeat read_heartbeat(const json& in, const std::function<double()>& max_strain) {
  if (!in.is_object())
    throw FieldError("the body must be an object like {\"strain\": 0.5, \"mu\": 0.3}", "");
  require_keys(in, {"strain", "mu", "mu_err"});
  Heartbeat out;
  // False for a key that is absent or null (the value stays NaN).
  const auto read = [&](const std::string& key, double& into) {
    const auto it = in.find(key);
    if (it == in.end() || it->is_null()) return false;
    if (!it->is_number() || !std::isfinite(it->get<double>()))
      throw FieldError("/" + key + ": " + it->dump() + " must be a finite number or null",
                       "/" + key);
    into = it->get<double>();
    return true;
  };
  if (read("strain", out.strain)) {
    const double limit = max_strain();
    if (!strain_within_run(out.strain, limit))
      throw FieldError("/strain: " + in.at("strain").dump() +
                           " must be in [0, the run's max_strain " + json(limit).dump() + "]",
                       "/strain");
  }
  read("mu", out.mu);
  if (read("mu_err", out.mu_err) && out.mu_err < 0)
    throw FieldError("/mu_err: " + in.at("mu_err").dump() + " must be >= 0", "/mu_err");
  return out;
}

void from_json(const json& in, Heartbeat& heartbeat) {
  heartbeat = read_heartbeat(in, [] { return std::numeric_limits<double>::infinity(); });
}

void to_json(json& out, const ProvenanceReport& report) {
  out = {{"note", report.note},
         {"host", report.host},
         {"code_version", report.code_version},
         {"compiler_flags", report.compiler_flags},
         {"seed", report.seed}};
}

void from_json(const json& in, ProvenanceReport& report) {
  if (in.is_object()) require_keys(in, {"note", "host", "code_version", "compiler_flags", "seed"});
  const auto text = [&](const std::string& key) {
    const auto it = in.is_object() ? in.find(key) : in.end();
    if (it == in.end() || !it->is_string())
      throw FieldError("/" + key + ": must be a string", "/" + key);
    return it->get<std::string>();
  };
  report.note = text("note");
  report.host = text("host");
  report.code_version = text("code_version");
  report.compiler_flags = text("compiler_flags");
  const auto seed = in.find("seed");
  if (seed == in.end() || !seed->is_number_unsigned())
    throw FieldError("/seed: must be an integer >= 0", "/seed");
  report.seed = seed->get<std::uint64_t>();
}

void to_json(json& out, const FailureReport& failure) { out = {{"message", failure.message}}; }

void from_json(const json& in, FailureReport& failure) {
  failure = FailureReport{};
  if (!in.is_object()) return;
  require_keys(in, {"message"});
  if (const auto it = in.find("message"); it != in.end() && it->is_string())
    failure.message = it->get<std::string>();
}

}  // namespace granular::server
