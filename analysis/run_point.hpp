#pragma once
// One run of a campaign as the analysis sees it: where it is on the grid, its outcome and the
// statistics the fits, the crossovers and the simple-shear test read.
#include <limits>
#include <memory>
#include <string>

#include "engine/results.hpp"
#include "analysis/gamma_pdf_fit.hpp"

namespace granular::analysis {

struct RunPoint {
  std::string run_id;
  double S = 0;
  double I = std::numeric_limits<double>::quiet_NaN();  // the measured bulk inertial number (not
                                                        // the target)
  double I_error = std::numeric_limits<double>::quiet_NaN();  // its standard error
  double I_target = 0;
  double mu_p = 0;
  std::string status;   // the store's state: converged, unconverged, overlap_bound, unstable, ...
  std::string message;  // why it stopped
  engine::Estimate mu, phi, dZ, dEk, Ep;
  // δZ by the two other counting rules (engine/schema/statistic_fields.cpp): the bulk grains
  // with and without rattlers. dZ above counts every free grain. The analysis fits all three
  // (MuPAnalysis::dZ_by_count); counting_rules.hpp names the one the fits use.
  engine::Estimate dZ_bulk, dZ_backbone;
  double dEp = std::numeric_limits<double>::quiet_NaN();
  double dEg = std::numeric_limits<double>::quiet_NaN();
  double dGamma = std::numeric_limits<double>::quiet_NaN();
  engine::GammaHistogram gamma_pdf;
  // fit_gamma_pdf(gamma_pdf) when the caller already has it (a run's fit depends on its
  // histogram alone, so the server keeps one per run); null: the analysis fits it.
  std::shared_ptr<const GammaPdfFit> gamma_pdf_fit;
  // The simple-shear diagnostics (analysis/simple_shear.hpp); NaN when the run's engine
  // did not report them.
  engine::Estimate I_lower, I_upper;  // measured I in the lower and upper halves of the bulk
  engine::Estimate wall_imbalance;    // μ_top − μ_bot over the measured window
  engine::Estimate mu_top, mu_bot;    // for runs without wall_imbalance (engines ≤ 3)
  // Strain measured after the transient, and the stopping rule's min_strain (NaN: not known).
  double measured_strain = std::numeric_limits<double>::quiet_NaN();
  double min_strain = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace granular::analysis
