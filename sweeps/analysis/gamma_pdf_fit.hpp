#pragma once
// The paper's phenomenological fit of the local shear-rate p.d.f. (appendix, eq. "fit"):
//   f(x) = A·exp(−B·x²) / (1 + C·x^{a/b})^b,   x = ln(|Γ̇ − γ̇|/γ̇),
// which goes continuously from a pure Gaussian (C = 0) to a Gaussian with algebraic tails.
//
// Domain: x = ln r is negative for r < 1, where x^{a/b} is not real; we read it as |x|^{a/b},
// which keeps f even in x like its Gaussian factor and equals the paper's form for x ≥ 0.
// Data: one point per histogram bin with density > 0, at x = ln of the bin's geometric centre
// (the bins are logarithmic), y = the p.d.f. of r in that bin. The histogram carries no counts,
// so the fit is unweighted in ln f (equal relative errors, as the log axes of Fig. 3 show it)
// and the covariance is scaled by χ²/dof: the parameter errors come from the scatter.
#include <string>

#include "engine/results.hpp"
#include "sweeps/analysis/fit_types.hpp"

namespace granular::analysis {

struct GammaPdfParameters {
  double A = 0, B = 0, C = 0, a = 0, b = 0;
};

struct GammaPdfFit {
  FitStatus fit;
  Parameter A, B, C, a, b;  // A, C, a, b > 0 (fitted as logarithms); B free
  // false when the five-parameter form is degenerate (no visible tail): the result is then the
  // pure Gaussian A·exp(−B x²) and C, a, b are reported as 0 ± 0.
  bool tail_constrained = false;
  std::string note;
};

// f(x) of the paper's form with |x| for x < 0.
double gamma_pdf_model(const GammaPdfParameters& p, double x);

GammaPdfFit fit_gamma_pdf(const engine::GammaHistogram& histogram);

}  // namespace granular::analysis
