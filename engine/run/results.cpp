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

// A statistic that is the block average of one recorded series over the steady part; a count
// some samples do not have (NaN there) is averaged over the samples that have it.
struct SteadyMean {
  Estimate RunResults::*statistic;
  std::vector<double> Record::*series;
  bool finite_only = false;
};
constexpr SteadyMean kSteadyMeans[] = {
    // μ of the walls' forces, at each wall, and of the bulk's stress
    {&RunResults::mu, &Record::mu}, {&RunResults::mu_top, &Record::mu_top}, {&RunResults::mu_bot, &Record::mu_bot},
    {&RunResults::mu_bulk, &Record::mu_bulk},
    // the flow: φ, the measured I of the bulk and of its halves, the gap, δE_k and E_p
    {&RunResults::phi, &Record::phi}, {&RunResults::I, &Record::inertial},
    {&RunResults::I_lower, &Record::inertial_lower}, {&RunResults::I_upper, &Record::inertial_upper},
    {&RunResults::H, &Record::H}, {&RunResults::dEk, &Record::dEk}, {&RunResults::Ep, &Record::Ep},
    // the contacts of all free grains (Z_nr over the samples with a non-rattler backbone)
    {&RunResults::Z, &Record::Z}, {&RunResults::Z_nr, &Record::Z_nr, true}, {&RunResults::zeta, &Record::zeta},
    {&RunResults::dZ, &Record::dZ}, {&RunResults::non_rattler_fraction, &Record::non_rattler_fraction},
    // Maxwell counts of the bulk grains, rattlers in and out (the latter over the samples that keep a backbone)
    {&RunResults::Z_bulk, &Record::Z_bulk}, {&RunResults::dZ_bulk, &Record::dZ_bulk},
    {&RunResults::Z_backbone, &Record::Z_backbone, true}, {&RunResults::dZ_backbone, &Record::dZ_backbone, true},
    {&RunResults::backbone_fraction, &Record::backbone_fraction},
};

}  // namespace

RunResults steady_statistics(const Record& record, const RecordLedger& ledger, const Constants& constants,
                             bool gamma_pdf) {
  RunResults r;
  using statistics::block_average;
  auto steady = [&record](const std::vector<double>& series) { return record.steady(series); };
  for (const SteadyMean& mean : kSteadyMeans) {
    const std::span<const double> part = steady(record.*mean.series);
    r.*mean.statistic = mean.finite_only ? block_average(finite(part)) : block_average(part);
  }
  if (record.overlaps.contacts > 0) {
    r.overlap_max = record.overlaps.deepest;
    r.overlap_mean = record.overlaps.sum / static_cast<double>(record.overlaps.contacts);
  }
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
