#include "engine/run/results.hpp"

#include <cmath>
#include <sstream>
#include <vector>

#include "engine/run/text.hpp"
#include "engine/statistics/block_average.hpp"

namespace granular::engine::run {
namespace {

// The finite values of a series (a count some samples do not have is NaN there).
std::vector<double> finite(std::span<const double> samples) {
  std::vector<double> kept;
  for (double v : samples)
    if (std::isfinite(v)) kept.push_back(v);
  return kept;
}

}  // namespace

RunResults steady_statistics(const Record& record, const RecordLedger& ledger, const Constants& constants,
                             bool gamma_pdf) {
  RunResults r;
  using statistics::block_average;
  auto steady = [&record](const std::vector<double>& series) { return record.steady(series); };
  r.mu = block_average(steady(record.mu));
  r.mu_top = block_average(steady(record.mu_top));
  r.mu_bot = block_average(steady(record.mu_bot));
  r.mu_bulk = block_average(steady(record.mu_bulk));
  r.phi = block_average(steady(record.phi));
  r.I = block_average(steady(record.inertial));
  r.Z = block_average(steady(record.Z));
  r.Z_nr = block_average(finite(steady(record.Z_nr)));
  r.non_rattler_fraction = block_average(steady(record.non_rattler_fraction));
  r.zeta = block_average(steady(record.zeta));
  r.dZ = block_average(steady(record.dZ));
  r.Z_bulk = block_average(steady(record.Z_bulk));
  r.dZ_bulk = block_average(steady(record.dZ_bulk));
  r.Z_backbone = block_average(finite(steady(record.Z_backbone)));
  r.dZ_backbone = block_average(finite(steady(record.dZ_backbone)));
  r.backbone_fraction = block_average(steady(record.backbone_fraction));
  r.dEk = block_average(steady(record.dEk));
  r.Ep = block_average(steady(record.Ep));
  r.H = block_average(steady(record.H));
  if (record.overlaps.contacts > 0) {
    r.overlap_max = record.overlaps.deepest;
    r.overlap_mean = record.overlaps.sum / static_cast<double>(record.overlaps.contacts);
  }
  r.I_lower = block_average(steady(record.inertial_lower));
  r.I_upper = block_average(steady(record.inertial_upper));
  if (!record.H.empty()) {
    const Estimate dEp = statistics::fluctuation_amplitude(steady(record.Ep));
    const Estimate dH = statistics::fluctuation_amplitude(steady(record.H));
    r.dEp = dEp.mean;
    r.dEp_err = dEp.error;
    r.dH = dH.mean;
    r.dH_err = dH.error;
    // δE_g = P W δH / N
    r.dEg = constants.pressure * constants.width * r.dH / constants.grains;
    const std::span<const double> top = steady(record.mu_top), bottom = steady(record.mu_bot);
    std::vector<double> imbalance(top.size());
    for (std::size_t k = 0; k < top.size(); ++k) imbalance[k] = top[k] - bottom[k];
    const Estimate balance = block_average(imbalance);
    // The walls' momentum balance: μ_top − μ_bot, 0 in steady simple shear.
    r.wall_imbalance = balance.mean;
    r.wall_imbalance_err = balance.error;
    r.slip_bottom = block_average(steady(record.slip_bottom)).mean;
    r.slip_top = block_average(steady(record.slip_top)).mean;
    r.slip = r.slip_bottom + r.slip_top;
  }
  if (const auto balance = steady_balance(ledger, record.steady_first, constants.pressure * constants.width)) {
    r.wall_pressure_ratio = balance->wall_pressure_ratio;
    r.energy_balance_residual = balance->energy_balance_residual;
  }
  if (gamma_pdf && record.gamma.samples > 0) {
    r.gamma_pdf = measure::histogram(record.gamma);
    r.dGamma = measure::relative_spread(record.gamma);
  }
  return r;
}

std::string transient_overlap_note(const TransientOverlaps& overlaps, double overlap_limit) {
  if (overlaps.steps == 0) return "";
  std::ostringstream out;
  out << "; the transient (discarded) went past the validity bound overlap_limit " << overlap_limit << " r on "
      << overlaps.steps << " steps from strain " << shortest(overlaps.first_strain);
  return out.str();
}

}  // namespace granular::engine::run
