#pragma once
// The fitted models sampled as points (x, y) over each fit's range (FitStatus::x_min … x_max),
// log-spaced, for the dashboard to draw as given: the curves are evaluated here, by the model
// functions the fits use (power_laws.hpp, gamma_pdf_fit.hpp), never re-derived in JavaScript.
// A fit that is insufficient, or whose range is not finite and positive, gives an empty curve.
#include <vector>

#include "analysis/campaign_analysis.hpp"

namespace granular::analysis {

struct Curve {
  std::vector<double> x, y;
};

inline constexpr int kCurvePoints = 60;         // a fit of the campaign figures
inline constexpr int kGammaPdfCurvePoints = 24;  // per run (a campaign may have thousands)

// K·x^p (δE_k(I), −δZ0(S), the crossover lines I*(S)).
Curve curve_of(const PowerLawFit& fit, int points = kCurvePoints);
// μ = μc + a·I^α.
Curve curve_of(const MuFit& fit, int points = kCurvePoints);
// φ = φc − b·I^β.
Curve curve_of(const PhiFit& fit, int points = kCurvePoints);
// δZ = δZ0 + c·I^γ.
Curve curve_of(const DeltaZFit& fit, int points = kCurvePoints);

// The part above the offset, which the reduced figures plot: a·I^α = μ − μc (Fig. 1a; for the
// collapse the a, α shared by every S) and b·I^β = φc − φ (Fig. 2a).
Curve excess_curve_of(const MuFit& fit, int points = kCurvePoints);
Curve excess_curve_of(const MuCollapseFit& fit, int points = kCurvePoints);
Curve excess_curve_of(const PhiFit& fit, int points = kCurvePoints);

// The appendix's f against r = |Γ̇ − γ̇|/γ̇ (the fit's x is ln r): x = r over the bins it used,
// y = gamma_pdf_model(ln r).
Curve curve_of(const GammaPdfFit& fit, int points = kGammaPdfCurvePoints);

}  // namespace granular::analysis
