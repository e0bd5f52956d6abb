#include "server/results_json.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <type_traits>
#include <variant>

#include "engine/schema/parameter_fields.hpp"
#include "engine/schema/statistic_fields.hpp"
#include "engine/statistics/block_average.hpp"

namespace granular::server {
nlohmann::json number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

namespace {

// A parameter's key in the output: its table name, except where a measured statistic or the
// histogram has that name (the measured I, the gap H, the gamma_pdf histogram).
std::string output_key(const engine::schema::ParameterField& field) { return parameter_output_key(field.name); }

}  // namespace

std::string parameter_output_key(std::string_view name) {
  if (name == "I") return "I_target";
  if (name == "height") return "height_target";
  if (name == "gamma_pdf") return "gamma_pdf_measured";
  return std::string(name);
}

std::vector<std::pair<std::string, nlohmann::json>> scalar_fields(
    const engine::RunParameters& parameters, const engine::RunResults& results,
    const RunCost& cost) {
  std::vector<std::pair<std::string, nlohmann::json>> fields;
  // The run's parameters (engine/schema/parameter_fields.hpp), then its outcome, then every
  // statistic (engine/schema/statistic_fields.hpp), then the cost.
  for (const auto& field : engine::schema::parameter_fields()) {
    std::visit(
        [&](auto* member) {
          using Value = std::remove_cvref_t<decltype(*member)>;
          if constexpr (std::is_same_v<Value, double>)
            fields.emplace_back(output_key(field), number(*member));
          else
            fields.emplace_back(output_key(field), *member);
        },
        field.const_member(parameters));
  }
  fields.emplace_back("status", engine::to_string(results.status));
  fields.emplace_back("message", results.message);
  fields.emplace_back("steps", results.steps);
  fields.emplace_back("preparation_steps", results.preparation_steps);
  for (const auto& field : engine::schema::statistic_fields()) {
    if (field.estimate) {
      fields.emplace_back(std::string(field.key), number((results.*field.estimate).mean));
      fields.emplace_back(std::string(field.key) + "_err", number((results.*field.estimate).error));
    } else {
      fields.emplace_back(std::string(field.key), number(results.*field.scalar));
    }
  }
  fields.emplace_back("wall_seconds", number(cost.wall_seconds));
  fields.emplace_back("particle_steps_per_second", number(cost.particle_steps_per_second));
  fields.emplace_back("cpu_seconds", number(cost.cpu_seconds));
  return fields;
}

void put_state_point(nlohmann::json& out, const engine::RunParameters& parameters) {
  for (const auto& field : engine::schema::parameter_fields())
    if (field.section == engine::schema::Section::point)
      out[output_key(field)] = number(engine::schema::value_of(field, parameters));
}

std::vector<std::string> scalar_keys() {
  std::vector<std::string> keys;
  for (auto& [key, value] : scalar_fields(engine::RunParameters{}, engine::RunResults{}, RunCost{}))
    keys.push_back(key);
  return keys;
}

nlohmann::json results_to_json(const engine::RunParameters& parameters,
                               const engine::RunResults& results, const RunCost& cost) {
  nlohmann::json object = nlohmann::json::object();
  for (auto& [key, value] : scalar_fields(parameters, results, cost))
    object[key] = std::move(value);
  nlohmann::json edges = nlohmann::json::array(), density = nlohmann::json::array();
  for (double e : results.gamma_pdf.edges) edges.push_back(number(e));
  for (double d : results.gamma_pdf.density) density.push_back(number(d));
  object["gamma_pdf"] = {{"edges", std::move(edges)}, {"density", std::move(density)}};
  return object;
}

nlohmann::json series_to_json(const std::vector<engine::Sample>& samples) {
  nlohmann::json series = nlohmann::json::object();
  for (const auto& field : engine::schema::sample_fields()) {
    nlohmann::json values = nlohmann::json::array();
    for (const engine::Sample& sample : samples) values.push_back(number(sample.*field.member));
    series[std::string(field.key)] = std::move(values);
  }
  return series;
}

nlohmann::json running_mean_json(const std::vector<engine::Sample>& series, double from_strain,
                                 std::size_t max_points) {
  std::vector<double> strain, mu;
  for (const engine::Sample& sample : series) {
    // NaN from_strain (nothing decided yet): every sample.
    if (sample.strain < from_strain) continue;
    strain.push_back(sample.strain);
    mu.push_back(sample.mu);
  }
  nlohmann::json out_strain = nlohmann::json::array(), out_mean = nlohmann::json::array(),
                 out_error = nlohmann::json::array();
  const std::size_t n = mu.size();
  const std::size_t step = std::max<std::size_t>(1, n / std::max<std::size_t>(1, max_points));
  for (std::size_t end = 1; end <= n; ++end) {
    if (end % step != 0 && end != n) continue;
    if (end < kRunningMeanMinSamples) continue;
    const engine::Estimate estimate =
        engine::statistics::block_average(std::span<const double>(mu.data(), end));
    out_strain.push_back(number(strain[end - 1]));
    out_mean.push_back(number(estimate.mean));
    out_error.push_back(number(estimate.error));
  }
  return {{"strain", std::move(out_strain)},
          {"mean", std::move(out_mean)},
          {"error", std::move(out_error)},
          {"from_strain", number(from_strain)}};
}

}  // namespace granular::server
