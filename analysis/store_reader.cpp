#include "analysis/store_reader.hpp"

#include "analysis/campaign_analysis.hpp"

namespace granular::analysis {

RunPoint run_point(const store::RunRecord& run, const engine::GammaHistogram& gamma_pdf) {
  RunPoint point;
  point.run_id = run.run_id;
  point.S = run.parameters.point.stiffness;
  point.I_target = run.parameters.point.inertial_number;
  point.mu_p = run.parameters.point.friction;
  point.status = store::to_string(run.state);
  point.message = run.message;
  point.min_strain = run.parameters.convergence.min_strain;
  if (!run.statistics) return point;
  const engine::RunResults& r = *run.statistics;
  point.measured_strain = r.strain - r.measuring_start_strain;
  point.I = r.I.mean;
  point.I_error = r.I.error;
  point.I_lower = r.I_lower;
  point.I_upper = r.I_upper;
  point.wall_imbalance = {r.wall_imbalance, r.wall_imbalance_err};
  point.mu_top = r.mu_top;
  point.mu_bot = r.mu_bot;
  point.mu = r.mu;
  point.phi = r.phi;
  point.dZ = r.dZ;
  point.dZ_bulk = r.dZ_bulk;
  point.dZ_backbone = r.dZ_backbone;
  point.dEk = r.dEk;
  point.Ep = r.Ep;
  point.dEp = r.dEp;
  point.dEg = r.dEg;
  point.dGamma = r.dGamma;
  point.gamma_pdf = gamma_pdf;
  return point;
}

std::vector<RunPoint> run_points(const store::CampaignAnalysisInputs& inputs,
                                 const std::vector<const Reading*>& chosen_readings) {
  const engine::GammaHistogram none;
  std::vector<RunPoint> points;
  points.reserve(inputs.runs.size());
  for (const auto& run : inputs.runs) {
    auto histogram = inputs.gamma_pdfs.find(run.run_id);
    const bool usable = run.statistics && histogram != inputs.gamma_pdfs.end() &&
                        usable_status(store::to_string(run.state));
    points.push_back(run_point(run, usable ? histogram->second : none));
    if (run.statistics) apply_readings(points.back(), *run.statistics, chosen_readings);
  }
  return points;
}

}  // namespace granular::analysis
