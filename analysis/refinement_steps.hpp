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

// A crossing's column stalled on its runs' noise (the step's noisy_I and strain_factor): the run
// there (the column's nearest in I to noisy_I) goes on to a larger max_strain, so that its
// measured strain grows by strain_factor (σ ∝ 1/√strain), rounded up to a whole strain and at
// most `max_strain_cap`; still stalled, and saying why, where that run cannot go on (it
// converged, crossed its overlap bound, failed or was left out) or is at the cap already.
ColumnStep more_strain_on_run(ColumnStep step, const std::vector<ExistingPoint>& existing,
                              double mu_p, double S, double max_strain_cap);

// A fit's column still stalled at the lower I bound (more_strain_at_bound could not tighten the
// run there: it ended at its max_strain or its overlap bound): the column's lowest-I run that
// ended unconverged at its max_strain goes on, its measured strain 2 (error/tolerance)² times
// (2 to 16; the fit's error is set by its low-I runs, μc's and δZ₀'s by the plateau), rounded
// up to a whole strain, at most `max_strain_cap` (0: never); still stalled, saying why, where
// no run of the column can go on.
ColumnStep more_strain_for_fit(ColumnStep step, const std::vector<ExistingPoint>& existing,
                               double mu_p, double S, double tolerance, double max_strain_cap);

}  // namespace granular::analysis::refinement_steps
