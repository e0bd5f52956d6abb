#include "engine/run/results.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "engine/run/text.hpp"
#include "engine/schema/statistic_fields.hpp"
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

// Samples per block of one strain in the steady part, from its strains' mean spacing (0 if it
// has fewer than two samples).
std::size_t samples_per_strain(std::span<const double> strains) {
  if (strains.size() < 2) return 0;
  const double spacing =
      (strains.back() - strains.front()) / static_cast<double>(strains.size() - 1);
  return spacing > 0 ? static_cast<std::size_t>(std::max(1.0, std::round(1.0 / spacing))) : 0;
}

// The statistic's row applied to the steady part of its column (strains: the part's strains).
void reduce(const schema::StatisticField& field, std::span<const double> part,
            std::span<const double> strains, RunResults& r) {
  using schema::Reducer;
  using statistics::block_average;
  switch (field.reducer) {
    case Reducer::mean_with_block_error: r.*field.estimate = block_average(part); return;
    case Reducer::finite_mean_with_block_error: r.*field.estimate = block_average(finite(part)); return;
    case Reducer::block_mean: r.*field.scalar = block_average(part).mean; return;
    case Reducer::time_standard_deviation: r.*field.scalar = statistics::fluctuation_amplitude(part).mean; return;
    case Reducer::time_standard_deviation_error: r.*field.scalar = statistics::fluctuation_amplitude(part).error; return;
    case Reducer::strain_block_standard_deviation:
      // The seed: "the amplitude of its fluctuations δE_p", read over 1-strain blocks of time.
      r.*field.scalar = statistics::block_means_spread(part, samples_per_strain(strains), 3);
      return;
    case Reducer::histogram:
    case Reducer::scalar: return;
  }
}

// Whether the reducer gives a number for an empty record (the means' NaN), or leaves it unset.
bool reduces_empty_record(schema::Reducer reducer) {
  return reducer == schema::Reducer::mean_with_block_error || reducer == schema::Reducer::finite_mean_with_block_error;
}

}  // namespace

RunResults steady_statistics(const Record& record, const RecordLedger& ledger, const Constants& constants,
                             bool gamma_pdf) {
  RunResults r;
  auto steady = [&record](const std::vector<double>& series) { return record.steady(series); };
  // Every statistic of the table reduced from a recorded column.
  for (const schema::StatisticField& field : schema::statistic_fields()) {
    if (field.series.empty() || (record.samples() == 0 && !reduces_empty_record(field.reducer))) continue;
    reduce(field, steady(*record.find(field.series)), steady(record.recorded_strain), r);
  }
  if (record.overlaps.contacts > 0) {
    r.overlap_max = record.overlaps.deepest;
    r.overlap_mean = record.overlaps.sum / static_cast<double>(record.overlaps.contacts);
  }
  if (record.samples() > 0) {
    // δE_g = P W δH / N
    r.dEg = constants.pressure * constants.width * r.dH / constants.grains;
    const std::span<const double> top = steady(record["mu_top"]), bottom = steady(record["mu_bot"]);
    std::vector<double> imbalance(top.size());
    for (std::size_t k = 0; k < top.size(); ++k) imbalance[k] = top[k] - bottom[k];
    const Estimate balance = statistics::block_average(imbalance);
    // The walls' momentum balance: μ_top − μ_bot, 0 in steady simple shear.
    r.wall_imbalance = balance.mean;
    r.wall_imbalance_err = balance.error;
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
  if (gamma_pdf && record.gamma_kappa1p5.samples > 0)
    r.dGamma_kappa1p5 = measure::relative_spread(record.gamma_kappa1p5);
  if (gamma_pdf && record.gamma_kappa2.samples > 0)
    r.dGamma_kappa2 = measure::relative_spread(record.gamma_kappa2);
  // The seed: "We display in Fig. 3 the probability distribution function of Γ̇, rescaled by γ̇
  // […] By construction, its time average is everywhere equal to γ̇": δΓ̇ over the flow's rate.
  if (gamma_pdf && record.gamma_mean_rate.values > 0)
    r.dGamma_mean_rate = measure::spread_over_mean_rate(record.gamma_mean_rate);
  // The seed's u_i, "the horizontal velocity of grain i at time t", read as the velocity between
  // two saved snapshots: Γ̇ of the displacements since the previous sample (sampler.hpp).
  if (gamma_pdf && record.gamma_displacement.samples > 0)
    r.dGamma_displacement = measure::relative_spread(record.gamma_displacement);
  if (gamma_pdf && record.gamma_displacement_mean_rate.values > 0)
    r.dGamma_displacement_mean_rate =
        measure::spread_over_mean_rate(record.gamma_displacement_mean_rate);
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
