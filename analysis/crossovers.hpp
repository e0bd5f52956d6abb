#pragma once
// Crossovers in the (S, I) plane (paper Fig. 5): the contour g = 0 of a compared quantity g(S, I)
// over the whole grid of runs in (ln S, ln I). Every edge of the grid whose two runs have g of
// opposite signs gives one point of the line, by linear interpolation along the edge: the edges
// along I at one S (a line crossing that S) and the edges along S between neighbouring S values
// at matching I (a line passing between them: vertical and steep parts). The power law
// I* = K·S^−β is fitted only where the line is a function of S: one crossing along I at each S.
#include <string>
#include <utility>
#include <vector>

#include "analysis/fit_types.hpp"
#include "analysis/power_laws.hpp"

namespace granular::analysis {

// One run's value of the compared quantity, e.g. g = δZ, ln(δE_k/δE_p), μ − 2μc.
struct CrossingSample {
  double I = 0;
  double g = 0;
  double g_error = 0;  // standard error of g; 0 or non-finite when the run stores none
  // Standard error of the run's measured I (0 or non-finite: none). A run's I is measured as g
  // is, so where g = 0 lies in ln I carries both: an error of ln I at either end moves I*.
  double I_error = 0;
  double I_target = 0;  // the run's target I (0: not known): which run it is
};

struct CrossingPoint {
  double S = 0;
  double I = 0;        // I* where g = 0
  double I_error = 0;  // standard error of I*: g's and I's noise and the interpolation
  // The interpolation's part of I_error, in ln I (along I only; 0 along S or with no third run):
  // the chord's zero against the zero of the parabola through the bracket and a run beyond it,
  // the larger of the two sides (g bends in ln I: δZ_bulk is convex, so the chord's zero lies low).
  double interpolation_error = 0;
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
  // Which edge of the grid the point lies on: along I at one S (S_error = 0, S_below = S_above =
  // S), or along S between the runs (S_below, I_below) and (S_above, I_above) of neighbouring S.
  bool along_S = false;
  double S_error = 0;  // standard error of S* (along S only)
  double S_below = 0, S_above = 0;
};

struct CrossingSearch {
  bool found = false;
  CrossingPoint point;
  std::string reason;  // why there is no crossing at this S
};

// Locates the sign change of g(I) at one S. With u = ln I and the bracketing runs (u₁, g₁),
// (u₂, g₂): u* = u₁ + g₁(u₂ − u₁)/(g₁ − g₂), and with D = g₁ − g₂, Δ = u₂ − u₁,
//   σ_u² = Δ²/D⁴ (g₂²σ₁² + g₁²σ₂²) + (Δ/D)² σ_c²,
// where σ_c is the error of a constant common to every g (e.g. 2σ_μc in μ − 2μc), and in quadrature
// with it the two runs' own ln I errors and the interpolation's (CrossingPoint's
// interpolation_error). I* = e^{u*}, σ_I = I* σ_u. Runs with a non-finite g or I ≤ 0 are ignored.
// The first sign change's edge is computed as the contour's along-I points are (one function), so
// the refinement and GET /crossovers agree by construction; several sign changes widen σ_u to
// their span (the contour gives each its own point instead).
CrossingSearch locate_crossing(double S, std::vector<CrossingSample> samples, double common_error = 0);

// One run's value of the compared quantity on the (S, I) grid.
struct GridSample {
  double S = 0;
  double I = 0;
  double g = 0;
  double g_error = 0;       // standard error of g; 0 or non-finite: edges use the bracket's resolution
  double common_error = 0;  // error of a constant shared by every run at this S (e.g. 2σ_μc)
  double I_error = 0;       // standard error of the run's measured I (CrossingSample::I_error)
  double I_target = 0;      // the run's target I (0: not known)
};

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
  int n_runs = 0;   // runs with a finite value of the compared quantity: what the line was located from
  // The compared quantity at every run it was located from, as given to locate_contour (the
  // refinement policy, analysis/refinement.hpp, reads where g changes sign and where it is
  // still one-signed).
  std::vector<GridSample> samples;
  PowerLawFit fit;  // I* = K·S^p over points (weighted by I_error); fit.fit says if insufficient
  Parameter beta;   // β = −p, so that I* ∝ S^−β
  // How the line runs over the grid: "function of S" (at most one crossing along I at every S,
  // at least one), "vertical" (no S crossed, only passages between S values), "not a function of
  // S" (several crossings along I at one S: no power law), or "not found" (no edge changes sign).
  std::string shape = "not found";
  std::string not_found_reason;  // when shape is "not found" or the power law is not fitted
  // Where the line runs between two S values without crossing either over a range of I (a
  // vertical or steep part, e.g. δE_p = δE_g at S ≈ 30): S* from the along-S points outside the I
  // range of the runs bracketing the along-I points, when at least 2 of them share one pair of
  // neighbouring S values.
  Parameter S_star;  // weighted mean in ln S, as S* ± σ; 0 ± 0 when there is no such part
  int S_star_points = 0;
  double S_star_I_min = 0, S_star_I_max = 0;
};

// A line not located yet, named.
inline CrossoverLine named_line(std::string name, std::string definition, std::string note) {
  CrossoverLine line;
  line.name = std::move(name);
  line.definition = std::move(definition);
  line.note = std::move(note);
  return line;
}


// Locates the contour g = 0 over the grid: fills line.points (along I and along S), line.missing
// (per S without a crossing along I), the shape, S* of a vertical part, and the power law over
// the along-I crossings when the line is a function of S (needs ≥ 3 S values).
// Runs at the same S (relative tolerance 1e-9) form a column; an along-S edge joins a run of one
// column to the run of the next column nearest in ln I, when each is the other's nearest.
// On an edge from (s₁, u₁, g₁) to (s₂, u₂, g₂), s = ln S, u = ln I, D = g₁ − g₂:
//   t* = g₁/D,  σ_t² = (g₂²σ₁² + g₁²σ₂²)/D⁴ + σ_c²/D²  (σ_c: a constant shared by both ends),
//   (s*, u*) = (s₁, u₁) + t*(Δs, Δu),  σ_s = |Δs|σ_t,  σ_u = |Δu|σ_t;
// along S the two ends' common errors are independent and add to σ₁, σ₂. Without stored errors
// σ_t = 1/√12 (t* uniform on the edge).
void locate_contour(CrossoverLine& line, const std::vector<GridSample>& samples);

// Fills points and missing from one search per S, then fits the power law (needs ≥ 3 crossings).
void fit_crossover_line(CrossoverLine& line, const std::vector<CrossingSearch>& searches_by_S,
                        const std::vector<double>& S_values);

}  // namespace granular::analysis
