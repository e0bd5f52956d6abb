#pragma once
// Crossovers in the (S, I) plane (paper Fig. 5): at each S, the I where a compared quantity g(I)
// changes sign, located by linear interpolation in ln I between the two neighbouring runs, then a
// power law I* = K·S^−β over the S values that have a crossing.
#include <string>
#include <vector>

#include "sweeps/analysis/fit_types.hpp"
#include "sweeps/analysis/power_laws.hpp"

namespace granular::analysis {

// One run's value of the compared quantity, e.g. g = δZ, ln(δE_k/δE_p), μ − 2μc.
struct CrossingSample {
  double I = 0;
  double g = 0;
  double g_error = 0;  // standard error of g; 0 or non-finite when the run stores none
};

struct CrossingPoint {
  double S = 0;
  double I = 0;        // I* where g = 0
  double I_error = 0;  // standard error of I*
  double I_below = 0;  // the two runs that bracket the sign change
  double I_above = 0;
  // true when the compared quantity has no stored error at the bracketing runs (δE_p, δE_g, δΓ̇
  // are stored without one): I_error is then the bracket's resolution, ln I* uniform between
  // the two runs, σ_lnI = ln(I_above/I_below)/√12.
  bool error_from_bracket = false;
  int sign_changes = 1;  // > 1: noisy or non-monotone g; the first is reported, the error spans all
  // true when the step g₁ − g₂ across the bracket is below twice its own error: the linearised
  // error is then unreliable and I_error is at least the bracket's resolution.
  bool poorly_resolved = false;
};

struct CrossingSearch {
  bool found = false;
  CrossingPoint point;
  std::string reason;  // why there is no crossing at this S
};

// Locates the sign change of g(I) at one S. With u = ln I and the bracketing runs (u₁, g₁),
// (u₂, g₂): u* = u₁ + g₁(u₂ − u₁)/(g₁ − g₂), and with D = g₁ − g₂, Δ = u₂ − u₁,
//   σ_u² = Δ²/D⁴ (g₂²σ₁² + g₁²σ₂²) + (Δ/D)² σ_c²,
// where σ_c is the error of a constant common to every g (e.g. 2σ_μc in μ − 2μc).
// I* = e^{u*}, σ_I = I* σ_u. Runs with a non-finite g or I ≤ 0 are ignored.
CrossingSearch locate_crossing(double S, std::vector<CrossingSample> samples, double common_error = 0);

struct MissingCrossing {
  double S = 0;
  std::string reason;
};

struct CrossoverLine {
  std::string name;        // e.g. "isostatic"
  std::string definition;  // e.g. "dZ = 0"
  std::string note;        // how g was built, where its errors come from
  std::vector<CrossingPoint> points;
  std::vector<MissingCrossing> missing;
  PowerLawFit fit;  // I* = K·S^p over points (weighted by I_error); fit.fit says if insufficient
  Parameter beta;   // β = −p, so that I* ∝ S^−β
};

// Fills points and missing from one search per S, then fits the power law (needs ≥ 3 crossings).
void fit_crossover_line(CrossoverLine& line, const std::vector<CrossingSearch>& searches_by_S,
                        const std::vector<double>& S_values);

}  // namespace granular::analysis
