#include "analysis/fit_curves.hpp"

#include <algorithm>
#include <cmath>

namespace granular::analysis {
namespace {

// `points` abscissae log-spaced over [lo, hi] (one when lo = hi), y = model(x).
template <class Model>
Curve sample(const FitStatus& fit, double lo, double hi, int points, Model model) {
  Curve out;
  if (fit.insufficient_data || !(lo > 0) || !(hi >= lo) || !std::isfinite(hi) || points < 1) return out;
  const int count = hi > lo ? std::max(points, 2) : 1;
  const double a = std::log(lo), b = std::log(hi);
  for (int i = 0; i < count; ++i) {
    // The ends exactly: the curve spans the fitted range.
    const double x = i == 0 ? lo : i == count - 1 ? hi : std::exp(a + (b - a) * i / (count - 1));
    out.x.push_back(x);
    out.y.push_back(model(x));
  }
  return out;
}

template <class Model>
Curve sample(const FitStatus& fit, int points, Model model) {
  return sample(fit, fit.x_min, fit.x_max, points, model);
}

}  // namespace

Curve curve_of(const PowerLawFit& f, int points) {
  return sample(f.fit, points, [&](double x) { return power_law_model(f.prefactor.value, f.exponent.value, x); });
}

Curve curve_of(const MuFit& f, int points) {
  return sample(f.fit, points,
                [&](double x) { return offset_power_law_model(f.mu_c.value, f.a.value, f.alpha.value, x); });
}

Curve curve_of(const PhiFit& f, int points) {
  // φ = φc − b·I^β: the offset power law with amplitude −b (campaign_analysis.cpp phi_fit).
  return sample(f.fit, points,
                [&](double x) { return offset_power_law_model(f.phi_c.value, -f.b.value, f.beta.value, x); });
}

Curve curve_of(const DeltaZFit& f, int points) {
  return sample(f.fit, points,
                [&](double x) { return offset_power_law_model(f.dZ0.value, f.c.value, f.gamma.value, x); });
}

Curve excess_curve_of(const MuFit& f, int points) {
  return sample(f.fit, points, [&](double x) { return offset_power_law_model(0, f.a.value, f.alpha.value, x); });
}

Curve excess_curve_of(const MuCollapseFit& f, int points) {
  return sample(f.fit, points, [&](double x) { return offset_power_law_model(0, f.a.value, f.alpha.value, x); });
}

Curve excess_curve_of(const PhiFit& f, int points) {
  return sample(f.fit, points, [&](double x) { return offset_power_law_model(0, f.b.value, f.beta.value, x); });
}

Curve curve_of(const GammaPdfFit& f, int points) {
  const GammaPdfParameters p{f.A.value, f.B.value, f.C.value, f.a.value, f.b.value};
  return sample(f.fit, std::exp(f.fit.x_min), std::exp(f.fit.x_max), points,
                [&](double r) { return gamma_pdf_model(p, std::log(r)); });
}

}  // namespace granular::analysis
