#include "analysis/refinement_extension.hpp"

#include <cmath>
#include <cstdio>

namespace granular::analysis {
namespace {

// ln(I_zero / I_end) on the straight line through the end run and `other` in
// τ = ((I/I_end)^γ − 1)/γ (ln(I/I_end) at γ 0): g = A((I/I*)^γ − 1) is straight in τ whatever
// A and I*, so two runs fix both. None where the two runs give no zero at all (same g, or the
// shape's plateau −A on the end's side of zero).
std::optional<double> zero_through(const CrossingSample& end, const CrossingSample& other,
                                   double gamma) {
  const double ratio = other.I / end.I;
  const double tau = gamma > 0 ? (std::pow(ratio, gamma) - 1) / gamma : std::log(ratio);
  if (tau == 0 || other.g == end.g) return std::nullopt;
  const double tau_zero = -end.g * tau / (other.g - end.g);
  if (gamma == 0) return tau_zero;
  const double power_at_zero = 1 + gamma * tau_zero;  // (I_zero / I_end)^γ
  if (!(power_at_zero > 0)) return std::nullopt;
  return std::log(power_at_zero) / gamma;
}

}  // namespace

std::optional<double> shape_exponent_of(std::string_view line) {
  if (line == "isostatic") return kIsostaticShapeExponent;
  return std::nullopt;
}

PredictedZero zero_beyond_end(const std::vector<CrossingSample>& samples, bool go_down,
                              std::optional<double> shape_exponent) {
  const CrossingSample& end = go_down ? samples.front() : samples.back();
  const CrossingSample& neighbour = go_down ? samples[1] : samples[samples.size() - 2];
  const CrossingSample& other_end = go_down ? samples.back() : samples.front();
  struct Rule {
    const CrossingSample* through;
    double gamma;
    std::string name;
  };
  std::vector<Rule> rules;
  if (shape_exponent) {
    char exponent[32];
    std::snprintf(exponent, sizeof exponent, "%.3g", *shape_exponent);
    rules.push_back({&neighbour, *shape_exponent,
                     "the line's shape (I/I*)^" + std::string(exponent) +
                         " - 1 through the end run and its neighbour"});
  }
  rules.push_back({&neighbour, 0.0, "the slope in ln I of the end run and its neighbour"});
  rules.push_back({&other_end, 0.0, "the chord through the column's two ends"});
  for (const Rule& rule : rules) {
    const std::optional<double> to_zero = zero_through(end, *rule.through, rule.gamma);
    if (to_zero && std::isfinite(*to_zero) && *to_zero != 0 && (*to_zero < 0) == go_down)
      return {true, std::abs(*to_zero), rule.name, rule.gamma};
  }
  return {};
}

}  // namespace granular::analysis
