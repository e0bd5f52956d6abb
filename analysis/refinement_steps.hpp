#pragma once
// The refinement policy's steps at one column (analysis/refinement.hpp): toward a crossing
// (crossing_step, declared there), toward a fit's error (error_step), and a fit's more strain
// at the lower I bound; with the few rules the decision that assembles them shares.
#include <limits>
#include <string>
#include <vector>

#include "analysis/refinement.hpp"

namespace granular::analysis::refinement_steps {

inline constexpr double kSameRun = 5e-3;  // relative: a proposal this close to a run repeats it

bool same_S(double a, double b);
std::string text(double x);  // "x" with 3 significant digits, as the reasons write it
ColumnStep stalled(std::string reason, double now = std::numeric_limits<double>::infinity());

// A fit's column stalled at the lower I bound (error_step's at_lower_bound): its error there is
// its lowest runs' noise, so the same I again with half the tightest rel_tol among the runs
// there (σ ∝ 1/√strain: about 4× the strain, half the error), unless that run ended without
// converging or has the finest tolerance.
ColumnStep more_strain_at_bound(ColumnStep step, const std::vector<ExistingPoint>& existing,
                                double mu_p, double S);

}  // namespace granular::analysis::refinement_steps
