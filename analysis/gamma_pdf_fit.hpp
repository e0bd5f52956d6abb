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
#include "analysis/fit_types.hpp"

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

// Whether the p.d.f. of r = |Γ̇ − γ̇|/γ̇ has algebraic tails, from the tail itself: the weight W
// beyond r_t (the first bin edge ≥ k·σ_core) against the Gaussian's, W_G = erfc(r_t/(σ_core√2)).
// The core width comes from the median,
// σ_core = median(r)/0.6745 (r = |z|σ for a Gaussian Γ̇), so that the tail cannot inflate it the
// way it inflates the standard deviation. A Gaussian gives W/W_G ≈ 1; Γ̇⁻² tails of weight w give
// W ≈ w·(r₀/r_t) ≫ W_G. The error of W comes from the bin-to-bin scatter of the tail: the residual
// standard deviation s of ln p about a straight line in ln r over the tail bins (≥ 3 with p > 0),
// σ_W = s·√(Σ_k (p_k Δr_k)²). The share of values outside the histogram's range is not stored and
// is left out of both the median and W.
struct TailWeight {
  bool measured = false;
  std::string reason;        // why not measured
  double k_sigma = 3;        // r_t = k·σ_core
  double sigma_core = 0;     // median(r)/0.6745
  double threshold = 0;      // r_t, a bin edge
  double weight = 0;         // W = ∫_{r_t} p(r) dr
  double weight_error = 0;   // NaN when fewer than 3 tail bins have p > 0
  double gaussian_weight = 0;  // erfc(r_t/(σ_core√2))
  // ln(W/W_G) − ln 2: positive when the tail carries more than twice a Gaussian's weight, the
  // compared quantity of the tails line; error σ_W/W.
  double log_excess = 0;
  double log_excess_error = 0;
};

TailWeight tail_weight(const engine::GammaHistogram& histogram, double k_sigma = 3);

}  // namespace granular::analysis
