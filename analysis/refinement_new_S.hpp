#pragma once
// An S between two measured ones where a line's interpolation is poor (issue 25; the policy's
// part for new S values, analysis/refinement.hpp). Pure: the line's columns in, the S to add
// and the I to run there out.
//
// Between neighbouring columns S_k < S_k+1 (s = ln S, u = ln I*, σ = I_err/I* the error of u),
// both with a located crossing, the line is interpolated in log-log: at the geometric mean
// S_mid = √(S_k S_k+1), u_mid = (u_k + u_k+1)/2 with σ_mid = ½√(σ_k² + σ_k+1²). It is poor when
//   (a) the line bends there: the slope p_k = Δu/Δs of the interval and that of a neighbouring
//       interval (sharing a column) differ by more than twice their combined error, and the
//       chord's error at the midpoint that the bend implies, |c| Δs_k²/8 with the curvature
//       c = 2 (p_j − p_k)/(Δs_j + Δs_k), exceeds the target's precision in I* (an error in u is
//       a relative error in I*); or
//   (b) with max_S_ratio, the interval is wider than it in S (S_k+1/S_k > max_S_ratio): the
//       line is not known to be straight over such a gap.
// Then runs at S_mid (3 significant digits, within the S bounds) bracket the predicted I*:
// I_mid·e^{±h}, h = max(error at the midpoint, 2σ_mid, precision) kept within [ln 1.25, ln √10],
// within the I bounds. An interval whose S_mid repeats a column (within 0.5 %), or whose ends
// are not both located and settled (no run being added for them this round), adds nothing.
#include <optional>
#include <string>
#include <vector>

#include "analysis/refinement.hpp"

namespace granular::analysis {

// One column of the line at one S: its located crossing, if any.
struct LineColumn {
  double S = 0;
  double I_star = 0;     // 0 or NaN: not located
  double ln_error = 0;   // I_err/I*
  bool settled = false;  // no run being added for it this round (met or stalled)
};

struct NewSStep {
  double S_low = 0, S_high = 0, S_mid = 0;
  double I_predicted = 0;
  std::vector<double> I_runs;  // the runs at S_mid, ascending: one or two
  double predicted_error = 0;  // in ln I*: the bend's chord error (0 for a gap alone)
  std::string reason;
};

// The new S values the line asks for, ascending. `columns` sorted by S.
std::vector<NewSStep> new_S_steps(const std::vector<LineColumn>& columns, double precision,
                                  std::optional<double> max_S_ratio, IRange S_bounds,
                                  IRange I_bounds);

}  // namespace granular::analysis
