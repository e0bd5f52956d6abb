#pragma once
// Where a crossing not yet bracketed is predicted to lie (issue 25; the extension of
// analysis/refinement.hpp): the zero of g beyond the column's end, read on the line's shape where
// the line has one known a priori, else on the slope at the end, else on the chord through the
// column's two ends. Pure: the same samples give the same prediction.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/crossovers.hpp"

namespace granular::analysis {

// The isostatic line's g = δZ_bulk = A((I/I*)^γ − 1) near its crossing: convex in ln I, it
// flattens toward its plateau (−A = δZ₀) at low I, so a straight line in ln I falls short of the
// zero from above and creeps. γ is the median over 49 runs of the committed stores
// (docs/results/data/validation_e11: validation_e11 joined with stiff_corner and
// validation_e11_low_I), each run's ln(δZ_bulk/δZ₀ + 1)/ln(I/I*) with δZ₀ the fitted plateau at
// its (μp, S) and I* the measured crossing (bench/paper_full_refined.py, isostatic_shape).
inline constexpr double kIsostaticShapeExponent = 0.47;

// γ of the line's shape g = A((I/I*)^γ − 1), for the lines that have one; none for the others,
// whose g are logarithms (ln(δE_k/δE_p), …), about straight in ln I where measured.
std::optional<double> shape_exponent_of(std::string_view line);

// The predicted zero of g beyond a column's end.
struct PredictedZero {
  bool found = false;       // false: no rule points to a zero beyond the end
  double log_distance = 0;  // |ln(I_zero / I_end)| (found)
  std::string rule;         // which rule predicted it, as the decision's reason says
  double gamma = 0;  // g is straight in τ = ((I/I_end)^γ − 1)/γ along that rule (0: ln I)
};

// `samples`: the column's runs sorted by I, at least two, g of one sign. `go_down`: the end is the
// lowest I (else the highest). The shape (γ given) solves its two unknowns A and I* from the end
// run and its neighbour; where it gives no zero beyond the end (the runs' noise, or a g that
// does not follow it), the slope in ln I of those two runs; where that points nowhere either, the
// chord through the column's two ends.
PredictedZero zero_beyond_end(const std::vector<CrossingSample>& samples, bool go_down,
                              std::optional<double> shape_exponent);

}  // namespace granular::analysis
