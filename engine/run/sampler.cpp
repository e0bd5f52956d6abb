#include "engine/run/sampler.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>

#include "engine/dynamics/coarse_pairs.hpp"
#include "engine/measure/stress.hpp"

namespace granular::engine::run {
namespace {

measure::GrainsView grains_view(const System& system) {
  const Bodies& b = system.bodies;
  const auto n = static_cast<std::size_t>(system.grains());
  auto first = [n](const std::vector<double>& v) { return std::span<const double>(v.data(), n); };
  return {first(b.x), first(b.y), first(b.vx), first(b.vy), first(b.omega), first(b.radius), first(b.mass)};
}

measure::CellGeometry cell_geometry(const System& system, double bulk_margin) {
  return {system.constants.width, system.bottom.y, system.top.y, system.bottom.y + bulk_margin,
          system.top.y - bulk_margin, system.top.vx};
}

// γ̇ fitted in the lower and upper halves of the bulk.
std::pair<double, double> bulk_half_rates(const measure::VelocityProfile& profile, const measure::CellGeometry& cell) {
  measure::CellGeometry lower = cell, upper = cell;
  lower.bulk_high = upper.bulk_low = 0.5 * (cell.bulk_low + cell.bulk_high);
  return {measure::bulk_shear_rate(profile, lower), measure::bulk_shear_rate(profile, upper)};
}

// Maxwell counts over the bulk grains, all of them and without rattlers.
std::pair<measure::SetCounts, measure::SetCounts> bulk_contact_counts(int grain_count, const measure::GrainsView& grains,
                                                                      const measure::CellGeometry& cell,
                                                                      std::span<const measure::Contact> contacts,
                                                                      bool frictional) {
  std::vector<bool> in_bulk(static_cast<std::size_t>(grain_count));
  for (int i = 0; i < grain_count; ++i) in_bulk[i] = grains.y[i] >= cell.bulk_low && grains.y[i] <= cell.bulk_high;
  const std::vector<bool> everyone(in_bulk.size(), true);
  const std::vector<bool> kept = measure::non_rattlers(grain_count, contacts, frictional);
  return {measure::count_set(in_bulk, everyone, contacts, frictional),
          measure::count_set(in_bulk, kept, contacts, frictional)};
}

// δ of every touching listed pair (wall grains included), with its two grains.
template <class Visit>
void for_each_listed_overlap(const System& system, Visit&& visit) {
  const Bodies& b = system.bodies;
  for (std::size_t k = 0; k < system.pairs.i.size(); ++k) {
    const int i = system.pairs.i[k], j = system.pairs.j[k];
    const double dx = nearest_image(b.x[j] - b.x[i], system.constants.width), dy = b.y[j] - b.y[i];
    const double overlap = b.radius[i] + b.radius[j] - std::sqrt(dx * dx + dy * dy);
    if (overlap <= 0) continue;
    visit(i, j, overlap);
  }
}

}  // namespace

Sample shear_sample(const SampleMeasures& sample, double strain, double wall_speed) {
  return {strain, sample.mu, sample.mu_bulk, sample.phi, sample.counts.Z, sample.H, sample.dEk, sample.Ep, sample.I,
          wall_speed};
}

SampleMeasures Sampler::measure(const System& system, const WallForceSums& walls, const RunParameters& parameters,
                                measure::VelocityProfile* mean_profile) const {
  const bool frictional = parameters.point.friction > 0;
  SampleMeasures m;
  const double load = system.constants.pressure * system.constants.width;
  const double scale = 1.0 / (load * static_cast<double>(walls.steps));
  // μ = τ/P at each wall: the grains drag the top wall back (−x) and the bottom one forward.
  m.mu_top = -walls.top_fx * scale;
  m.mu_bot = walls.bottom_fx * scale;
  m.mu = 0.5 * (m.mu_top + m.mu_bot);

  const measure::GrainsView grains = grains_view(system);
  const measure::CellGeometry cell = cell_geometry(system, parameters.system.bulk_margin);
  const measure::VelocityProfile profile = measure::velocity_profile(grains, cell, kProfileBin);
  m.I = measure::bulk_shear_rate(profile, cell);
  std::tie(m.I_lower, m.I_upper) = bulk_half_rates(profile, cell);
  if (mean_profile) measure::merge_profile(*mean_profile, profile);
  const measure::VelocityProfile& reference = mean_profile ? *mean_profile : profile;
  m.dEk = measure::fluctuating_kinetic_energy(grains, reference);
  // Issue 24's experiment for the frictional δE_k ∝ I row, per sample:
  //   dEk_rot = (1/N) Σ_i ½ J_i (ω_i − ω̄)²,  ω̄ = −γ̇/2, γ̇ this snapshot's measured bulk rate
  if (parameters.measure.rotational_energy)
    m.dEk_rot = measure::fluctuating_rotational_energy(grains, m.I);
  m.mu_bulk = measure::bulk_friction(measure::bulk_stress(grains, contacts_, cell, reference));
  m.counts = measure::count_contacts(system.grains(), contacts_, frictional);
  m.dZ = measure::distance_to_isostaticity(m.counts, frictional);
  // The seed: "D + 1 + ζ − Z when μp > 0, […] ζ the fraction of sliding contacts"
  m.dZ_zeta_fraction = measure::distance_to_isostaticity_zeta_fraction(m.counts, frictional);
  std::tie(m.bulk, m.backbone) = bulk_contact_counts(system.grains(), grains, cell, contacts_, frictional);
  m.phi = measure::bulk_packing_fraction(grains, cell);
  // The seed names φ ("the reduced packing fraction φc − φ") without its region or overlaps:
  // the whole cell, and the bulk with each overlap lens counted once, beside ours.
  m.phi_cell = measure::cell_packing_fraction(grains, cell);
  m.phi_overlap_corrected =
      measure::bulk_packing_fraction_overlap_corrected(grains, contacts_, cell);
  m.Ep = measure::elastic_energy_per_grain(contacts_, system.grains(), system.constants.kn, system.constants.kt);
  // The seed: "Potential energy per grain E_p (squares) and its standard deviation δE_p", read
  // as the standard deviation over the grains.
  m.dEp_grains = measure::elastic_energy_spread_over_grains(
      contacts_, system.grains(), system.constants.kn, system.constants.kt);
  m.slip = measure::wall_slip(profile, cell);
  m.H = system.height();
  return m;
}

void Sampler::keep_bulk_rates(const measure::GrainsView& grains,
                              const measure::CellGeometry& cell) {
  bulk_rates_.clear();
  for (std::size_t i = 0; i < grains.y.size(); ++i) {
    if (grains.y[i] >= cell.bulk_low && grains.y[i] <= cell.bulk_high)
      bulk_rates_.push_back(rates_[i]);
  }
}

void Sampler::measure_local_shear_rates(const System& system, double bulk_margin, double gamma_dot,
                                        GammaAccumulators gamma, GammaReadings readings) {
  const measure::GrainsView grains = grains_view(system);
  const measure::CellGeometry cell = cell_geometry(system, bulk_margin);
  // κ = d from its own pair search, so that its sums keep their order (and dGamma its bits).
  pairs_within(system, measure::coarse_graining_cutoff(kCoarseGrainingWidth), coarse_grid_, neighbours_);
  measure::local_shear_rates(grains, neighbours_, kCoarseGrainingWidth, rates_);
  keep_bulk_rates(grains, cell);
  // The seed: "rescaled by γ̇ […] By construction, its time average is everywhere equal to γ̇":
  // Γ̇ kept in absolute units with this snapshot's γ̇, to be divided by the record's mean γ̇.
  if (readings.mean_rate) measure::accumulate_absolute(gamma.mean_rate, bulk_rates_, gamma_dot);
  // Ours: Γ̇/γ̇ with this snapshot's own γ̇ (none for a snapshot sheared backwards).
  if (!(gamma_dot > 0)) return;
  measure::accumulate(gamma.kappa1, bulk_rates_, gamma_dot);
  if (!readings.wide_kernels) return;
  // The seed: "we take for the coarse-graining function a Gaussian of width κ […] In all the
  // results presented in this paper, we have set κ = d." Its other readings, κ = 1.5 d and 2 d,
  // from one search at 3 × 2 d; each width truncates its own Gaussian at 3κ.
  pairs_within(system, measure::coarse_graining_cutoff(kCoarseGrainingWidth2), wide_grid_,
               wide_neighbours_);
  measure::local_shear_rates(grains, wide_neighbours_, kCoarseGrainingWidth1p5, rates_);
  keep_bulk_rates(grains, cell);
  measure::accumulate(gamma.kappa1p5, bulk_rates_, gamma_dot);
  measure::local_shear_rates(grains, wide_neighbours_, kCoarseGrainingWidth2, rates_);
  keep_bulk_rates(grains, cell);
  measure::accumulate(gamma.kappa2, bulk_rates_, gamma_dot);
}

void Sampler::measure_displacement_shear_rates(const System& system, double bulk_margin,
                                               double elapsed, DisplacementGamma gamma) {
  const auto n = static_cast<std::size_t>(system.grains());
  const std::vector<double>& travel = system.bodies.x_travel;
  if (!(elapsed > 0) || travel.size() != n) return;
  // u_i = Δx_i / Δt
  displacement_velocities_.resize(n);
  for (std::size_t i = 0; i < n; ++i) displacement_velocities_[i] = travel[i] / elapsed;
  measure::GrainsView grains = grains_view(system);
  grains.vx = displacement_velocities_;
  const measure::CellGeometry cell = cell_geometry(system, bulk_margin);
  const double rate =
      measure::bulk_shear_rate(measure::velocity_profile(grains, cell, kProfileBin), cell);
  pairs_within(system, measure::coarse_graining_cutoff(kCoarseGrainingWidth), coarse_grid_,
               neighbours_);
  measure::local_shear_rates(grains, neighbours_, kCoarseGrainingWidth, rates_);
  keep_bulk_rates(grains, cell);
  measure::accumulate_absolute(gamma.mean_rate, bulk_rates_, rate);
  if (rate > 0) measure::accumulate(gamma.per_sample, bulk_rates_, rate);
}

double Sampler::normal_spring_energy(const System& system) const {
  // k_t = 0: the normal springs' part of E_p only.
  return measure::elastic_energy_per_grain(contacts_, system.grains(), system.constants.kn, 0.0) * system.grains();
}

double normal_spring_energy_of_pairs(const System& system) {
  double energy = 0;
  for_each_listed_overlap(system, [&](int, int, double overlap) {
    // ½ k_n δ²
    energy += 0.5 * system.constants.kn * overlap * overlap;
  });
  return energy;
}

double momentum_x(const System& system) {
  double sum = 0;
  for (int i = 0; i < system.grains(); ++i) sum += system.bodies.mass[i] * system.bodies.vx[i];
  return sum;
}

void tally_overlaps(const System& system, OverlapTally& tally) {
  const Bodies& b = system.bodies;
  for_each_listed_overlap(system, [&](int i, int j, double overlap) {
    const double relative = overlap / std::min(b.radius[i], b.radius[j]);
    tally.deepest = std::max(tally.deepest, relative);
    tally.sum += relative;
    ++tally.contacts;
  });
}

}  // namespace granular::engine::run
