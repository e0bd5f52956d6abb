// One shear-cell run: preparation under P, shear at the target I, samples, convergence.
#include "engine/simulation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <string_view>
#include <utility>

#include "engine/checkpoint/archive.hpp"
#include "engine/cost.hpp"
#include "engine/checkpoint/system_fields.hpp"
#include "engine/dynamics/cell_builder.hpp"
#include "engine/dynamics/coarse_pairs.hpp"
#include "engine/dynamics/energy_ledger.hpp"
#include "engine/dynamics/instability.hpp"
#include "engine/dynamics/rescale_shear.hpp"
#include "engine/dynamics/integrator.hpp"
#include "engine/dynamics/pair_loop.hpp"
#include "engine/dynamics/verlet_step.hpp"
#include "engine/measure/contacts.hpp"
#include "engine/measure/local_shear_rate.hpp"
#include "engine/measure/profile.hpp"
#include "engine/measure/stress.hpp"
#include "engine/neighbour/verlet_list.hpp"
#include "engine/run/preparation.hpp"
#include "engine/run/rate_control.hpp"
#include "engine/run/text.hpp"
#include "engine/statistics/block_average.hpp"
#include "engine/statistics/convergence.hpp"
#include "engine/statistics/steady_state.hpp"

namespace granular::engine {
namespace {

using run::shortest;

// The finite values of a series (a count some samples do not have is NaN there).
std::vector<double> finite(std::span<const double> samples) {
  std::vector<double> kept;
  for (double v : samples)
    if (std::isfinite(v)) kept.push_back(v);
  return kept;
}

// The state is scanned for NaN, escaped grains and a runaway wall every kScanSteps steps.
constexpr std::uint64_t kScanSteps = 64;
// Bin width (in d) of the velocity profile u(y).
constexpr double kProfileBin = 1.0;
// Where the steady part begins is decided again every kTruncationEvery samples, and every 5 % of
// the record once that is longer (the decision costs O(n) per candidate start), and always before
// the run stops.
constexpr std::size_t kTruncationEvery = 25;
// κ of the coarse-grained local shear rate Γ̇ (the paper's κ = d).
constexpr double kCoarseGrainingWidth = 1.0;

// The energy ledger's running sums after a sample (and at the start of the record): the window
// from sample t0 on takes the differences from mark t0 to the last one, so the energy balance
// and the wall load are those of the steady part whatever start the truncation picks.
struct LedgerMark {
  double wall_work = 0, non_stored_work = 0, speed_change_work = 0;
  double energy = 0;       // kinetic plus normal springs' energy at the mark
  double top_fy_sum = 0;   // Σ F_y of the top wall over the recorded steps
  double steps = 0;        // recorded steps
};
template <class A>
void serialize_value(A& a, LedgerMark& m) {
  a(m.wall_work); a(m.non_stored_work); a(m.speed_change_work); a(m.energy); a(m.top_fy_sum); a(m.steps);
}

}  // namespace

struct Simulation::State {
  RunParameters parameters;
  System system;
  Random random{1};
  double built_height = 0;

  Phase phase = Phase::preparing;
  RunStatus status = RunStatus::running;
  std::string message;
  std::uint64_t steps = 0, preparation_steps = 0, shear_steps = 0;

  // Shear: the bulk's measured I = the target. V = c I ⟨H⟩ during the braked transient; from
  // transient_strain on V is held on the target I by hold_rate_on_target (c follows).
  double strain = 0;
  run::RateControl rate;
  std::uint64_t samples_taken = 0;
  // Where the steady part of the record begins (decide_steady_start): the strain, the sample
  // (an index into the recorded series), and why.
  double measuring_start_strain = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t steady_first = 0;
  std::uint64_t next_truncation_at = 0;
  std::string steady_note;
  double record_start_strain = std::numeric_limits<double>::quiet_NaN();
  std::string last_unconverged;  // the statistic that failed the stopping rule most recently
  std::string steady_reason;     // the physical test's last failure

  // Wall forces summed over the steps since the last sample.
  double top_fx_sum = 0, top_fy_sum = 0, bottom_fx_sum = 0, bottom_fy_sum = 0;
  std::uint64_t wall_sum_steps = 0;

  // The record's running sums: wall load and the energy balance (marked after every sample in
  // `ledger`). The energies are kinetic plus the normal springs' (the tangential springs' energy
  // cancels out of the balance: see results()).
  double window_top_fy_sum = 0;
  std::uint64_t window_steps = 0;
  double wall_work = 0, non_stored_work_sum = 0;
  // Kinetic energy the changes of V while recording (the rate hold) gave the free grains: an
  // external work like the walls' (see rescale_wall_speed).
  double speed_change_work = 0;
  double energy_now = 0;
  std::vector<LedgerMark> ledger;

  // Samples of the record, from transient_strain on, one entry per sample in every series (a
  // count a sample does not have, such as Z_nr without a backbone, is NaN and left out).
  std::vector<double> mu, mu_top, mu_bot, mu_bulk, phi, inertial, Z, Z_nr, zeta, dZ, dEk, Ep, H;
  std::vector<double> slip_bottom, slip_top, non_rattler_fraction;
  // Maxwell counts on the bulk grains (measure::count_set), rattlers in and out.
  std::vector<double> Z_bulk, dZ_bulk, Z_backbone, dZ_backbone, backbone_fraction;
  // Measured I in the lower and upper halves of the bulk: equal in simple shear.
  std::vector<double> inertial_lower, inertial_upper;
  // The grains' x momentum (the walls' momentum-balance bound) and the strain of each sample.
  std::vector<double> momentum, recorded_strain;
  // Overlaps of the record's sampled contacts (in radii of the smaller grain): deepest, sum, count.
  double overlap_deepest = 0, overlap_sum = 0;
  std::uint64_t overlap_contacts = 0;
  // Steps of the shear transient with a contact past overlap_limit, and the strain of the first.
  std::uint64_t transient_overlap_steps = 0;
  double transient_overlap_strain = std::numeric_limits<double>::quiet_NaN();
  // u(y) averaged over the record's samples so far (docs/design.md: δE_k and the kinetic stress take
  // velocities relative to the mean profile, not to each snapshot's own profile). The overlaps,
  // the profile and the Γ̇ histogram are running sums over the whole record, not cut at the
  // steady start: the rate hold keeps u(y) on target from the record's first windows on.
  measure::VelocityProfile mean_profile;
  std::vector<Sample> series;
  measure::GammaAccumulator gamma;
  std::vector<std::byte> prepared;

  // Scratch, rebuilt before every use (never part of the state).
  CellGrid grid, coarse_grid;
  std::vector<measure::Contact> contacts;
  std::vector<measure::NeighbourPair> neighbours;
  std::vector<double> rates, bulk_rates;

  // Every per-sample series of the measuring window (checkpointed).
  std::array<std::vector<double>*, 25> measured_samples() {
    return {&mu, &mu_top, &mu_bot, &mu_bulk, &phi, &inertial, &Z, &Z_nr, &zeta, &dZ, &dEk, &Ep, &H,
            &slip_bottom, &slip_top, &non_rattler_fraction, &Z_bulk, &dZ_bulk, &Z_backbone, &dZ_backbone,
            &backbone_fraction, &inertial_lower, &inertial_upper, &momentum, &recorded_strain};
  }

  template <class A>
  void fields(A& a) {
    a(parameters); a(system); a(random); a(built_height);
    a(phase); a(status); a(message); a(steps); a(preparation_steps); a(shear_steps);
    a(strain); a(samples_taken); a(measuring_start_strain); a(steady_first); a(next_truncation_at);
    a(steady_note); a(rate.brake_note); a(record_start_strain); a(last_unconverged); a(steady_reason); a(rate.correction);
    a(overlap_deepest); a(overlap_sum); a(overlap_contacts);
    a(transient_overlap_steps); a(transient_overlap_strain);
    a(rate.transient_H);
    a(top_fx_sum); a(top_fy_sum); a(bottom_fx_sum); a(bottom_fy_sum); a(wall_sum_steps);
    a(window_top_fy_sum); a(window_steps); a(wall_work); a(non_stored_work_sum);
    a(speed_change_work); a(energy_now); a(ledger);
    for (auto* v : measured_samples())
      a(*v);
    a(mean_profile);
    a(series); a(gamma); a(prepared);
  }

  bool frictional() const { return parameters.point.friction > 0; }
  double load() const { return system.constants.pressure * system.constants.width; }
  double target_rate() const { return parameters.point.inertial_number; }

  void start() {
    system = build_cell(parameters, random);
    built_height = system.height();
    system.top.drag = load() / preparation_wall_speed(parameters.point.stiffness);
    rebuild_pairs(system, grid);
    contact_forces_now();
  }

  // Forces of the current positions, so that the first half kick uses them.
  void contact_forces_now() {
    if (frictional())
      contact_forces<true>(system);
    else
      contact_forces<false>(system);
    wall_forces(system);
  }

  // ---- one time step -------------------------------------------------------------------
  template <bool Frictional>
  void step() {
    const double strain_increment = phase == Phase::preparing ? 0.0 : system.top.vx * system.constants.dt / system.height();
    const bool sample_now = phase != Phase::preparing && strain + strain_increment >= next_sample_strain();
    const PairLoopTotals totals = phase == Phase::measuring ? step_and_account<Frictional, true>(sample_now)
                                                            : step_and_account<Frictional, false>(sample_now);
    account(totals, strain_increment);
    if (status == RunStatus::running && sample_now) measure_sample<Frictional>();
    if (status == RunStatus::running) next_phase_if_due();
  }

  double next_sample_strain() const {
    return static_cast<double>(samples_taken + 1) * parameters.measure.sample_strain;
  }

  // The Verlet step; while measuring (Accounting) it also collects the energy ledger's sums.
  template <bool Frictional, bool Accounting>
  PairLoopTotals step_and_account(bool sample_now) {
    const PairLoopTotals totals = sample_now ? verlet_step<Frictional, Accounting>(system, grid, contact_recorder())
                                             : verlet_step<Frictional, Accounting>(system, grid);
    if constexpr (Accounting) non_stored_work_sum += non_stored_work(system);
    return totals;
  }

  // Keeps the force-carrying contacts of a sample step for the measurements.
  auto contact_recorder() {
    contacts.clear();
    return [this, grains = system.grains(), first_top = system.first_top()](const ContactRecord& r) {
      const int j = r.j < grains ? r.j : (r.j < first_top ? measure::kBottomWall : measure::kTopWall);
      contacts.push_back({r.i, j, r.nx, r.ny, r.dx, r.dy, r.fn, r.ft, r.overlap, r.sliding});
    };
  }

  StabilityContext stability_context() const {
    return {parameters.point.stiffness, strain, built_height};
  }

  void fail(std::string why, RunStatus how = RunStatus::unstable) {
    // The statistics recorded before the end are kept: their steady part is decided on all of them.
    const bool recorded = phase == Phase::measuring && !mu.empty();
    if (recorded) decide_steady_start();
    status = how;
    phase = Phase::finished;
    message = std::move(why);
    if (recorded && how == RunStatus::overlap_bound) message += "; " + steady_note;
  }

  void account(const PairLoopTotals& totals, double strain_increment) {
    ++steps;
    if (phase == Phase::preparing) {
      ++preparation_steps;
    } else {
      ++shear_steps;
      strain += strain_increment;
    }
    top_fx_sum += system.top.force_x;
    top_fy_sum += system.top.force_y;
    bottom_fx_sum += system.bottom.force_x;
    bottom_fy_sum += system.bottom.force_y;
    ++wall_sum_steps;
    if (phase == Phase::measuring) {
      window_top_fy_sum += system.top.force_y;
      ++window_steps;
      // Work of the top wall on the grains, at its full-step velocity (see energy_ledger.hpp).
      wall_work -= (system.top.force_x * system.top.vx + system.top.force_y * system.top.vy) * system.constants.dt;
    }
    // The validity bound holds for the packing and for what is measured. The shear transient is
    // discarded: a contact past the bound there (at S 20, I 0.06 from strain 1.95, under the
    // transient's wall brake; the steady flow after it stays below 0.497 r) is noted in the
    // message, not the end of the run.
    if (totals.worst_overlap_excess > 0) {
      if (phase != Phase::transient)
        return fail(overlap_message(system, stability_context()), RunStatus::overlap_bound);
      if (transient_overlap_steps++ == 0) transient_overlap_strain = strain;
    }
    if (steps % kScanSteps == 0) {
      if (auto problem = find_instability(system, stability_context())) fail(*problem);
    }
  }

  // ---- phases --------------------------------------------------------------------------
  void next_phase_if_due() {
    if (phase == Phase::preparing) {
      if (run::preparation_over(system, preparation_steps)) finish_preparation();
      return;
    }
    if (phase == Phase::measuring && strain >= parameters.convergence.max_strain) {
      // What the truncation gives, under a status that says the stopping rule was not met.
      decide_steady_start();
      phase = Phase::finished;
      status = RunStatus::unconverged;
      std::ostringstream out;
      out << "reached max_strain " << parameters.convergence.max_strain << " without converging";
      if (parameters.convergence.rel_tol == 0) out << " (rel_tol 0: ran to max_strain as asked)";
      out << "; " << convergence_verdict().verdict.reason << "; " << steady_verdict().reason << "; " << steady_note;
      if (!rate.brake_note.empty()) out << "; " << rate.brake_note;
      message = out.str();
    }
  }

  // The steady part of a recorded series.
  std::span<const double> steady(const std::vector<double>& v) const {
    return std::span<const double>(v).subspan(std::min<std::size_t>(steady_first, v.size()));
  }

  // The strain the steady part's samples stand for, one sample_strain each (the raw strain
  // difference can fall a step short of min_strain when the part holds min_strain/sample_strain
  // samples).
  double measured_strain() const {
    return static_cast<double>(steady(mu).size()) * parameters.measure.sample_strain;
  }

  void finish_preparation() {
    prepared = run::packing_blob({parameters, system, built_height, preparation_steps});
    start_shear();
  }

  void start_shear() {
    phase = Phase::transient;
    run::start_braked_shear(system, target_rate(), load(), frictional());
    reset_wall_sums();
    if (parameters.convergence.transient_strain <= 0) begin_measuring();
  }

  void reset_wall_sums() {
    top_fx_sum = top_fy_sum = bottom_fx_sum = bottom_fy_sum = 0;
    wall_sum_steps = 0;
  }

  double total_energy(double normal_elastic) const { return kinetic_energy(system) + normal_elastic; }

  // The record starts with the wall brake off: every sample from here on is kept, and where the
  // steady part begins is decided from them afterwards (decide_steady_start).
  void begin_measuring() {
    phase = Phase::measuring;
    system.top.drag = 0;
    measuring_start_strain = record_start_strain = strain;
    steady_first = 0;
    steady_note = "measured from the start of the record";
    rate.transient_H = {};
    energy_now = total_energy(normal_elastic_energy_now());
    wall_work = non_stored_work_sum = speed_change_work = 0;
    window_top_fy_sum = 0;
    mean_profile = {};
    window_steps = 0;
    ledger = {ledger_mark()};
  }

  LedgerMark ledger_mark() const {
    return {wall_work, non_stored_work_sum, speed_change_work, energy_now, window_top_fy_sum,
            static_cast<double>(window_steps)};
  }

  // Energy in the normal springs of the current positions (used at the window start).
  double normal_elastic_energy_now() const {
    const Bodies& b = system.bodies;
    double energy = 0;
    for (std::size_t k = 0; k < system.pairs.i.size(); ++k) {
      const int i = system.pairs.i[k], j = system.pairs.j[k];
      const double dx = nearest_image(b.x[j] - b.x[i], system.constants.width), dy = b.y[j] - b.y[i];
      const double overlap = b.radius[i] + b.radius[j] - std::sqrt(dx * dx + dy * dy);
      if (overlap <= 0) continue;
      // ½ k_n δ²
      energy += 0.5 * system.constants.kn * overlap * overlap;
    }
    return energy;
  }

  // The rate hold (run::rate_hold_factor); the energy ledger books the work of its affine increment.
  void hold_rate_on_target() {
    if (const auto factor = run::rate_hold_factor(inertial, target_rate(), parameters.measure.sample_strain))
      speed_change_work += run::rescale_wall_speed(system, rate, *factor, frictional());
  }

  // ---- where the steady part begins ----------------------------------------------------
  // t0 = the latest of the steady starts (statistics::steady_start, Chodera's rule) of the
  // statistics the run stops on, and always of the measured I (the control's target) and H (the
  // compaction), at most at max_transient_strain (0: no truncation, the record from
  // transient_strain on is the measurement). Decided from the whole record so far.
  void decide_steady_start() {
    const std::size_t n = mu.size();
    next_truncation_at = n + std::max(kTruncationEvery, n / 20);
    const double cap = parameters.convergence.max_transient_strain;
    std::size_t latest = 0;
    if (cap > 0) latest = static_cast<std::size_t>(std::upper_bound(recorded_strain.begin(), recorded_strain.end(), cap) -
                                                    recorded_strain.begin());
    const std::array<const std::vector<double>*, statistics::kStoppingStatistics.size()> stopping = stopping_series();
    std::vector<std::span<const double>> candidates;
    std::vector<std::string_view> names;
    for (std::size_t k = 0; k < stopping.size(); ++k) {
      if (!statistics::stops_on(parameters.convergence.stopping_statistics, k) && stopping[k] != &inertial) continue;
      candidates.emplace_back(*stopping[k]);
      names.push_back(statistics::kStoppingStatistics[k].name);
    }
    candidates.emplace_back(H);
    names.push_back("H");
    const statistics::SteadyStart start = statistics::steady_start(candidates, latest);
    steady_first = start.start;
    measuring_start_strain = steady_first == 0 ? record_start_strain : recorded_strain[steady_first - 1];
    std::ostringstream out;
    out << "measured from strain " << shortest(measuring_start_strain) << " (";
    if (steady_first == 0)
      out << "every statistic steady from the start of the record at " << shortest(record_start_strain) << ")";
    else if (start.capped == statistics::SteadyStart::Cap::latest)
      out << names[start.deciding] << " settles later: capped at max_transient_strain " << shortest(cap) << ")";
    else if (start.capped == statistics::SteadyStart::Cap::half)
      out << names[start.deciding] << " settles later: capped at half the record)";
    else
      out << names[start.deciding] << " the last to settle)";
    steady_note = out.str();
  }

  // The physical test of the steady part (statistics::check_steady_window).
  statistics::SteadyVerdict steady_verdict() const {
    const std::span<const double> samples = steady(H);
    // T = n sample_strain / γ̇
    const double duration = static_cast<double>(samples.size()) * parameters.measure.sample_strain / target_rate();
    return statistics::check_steady_window(
        {steady(mu_top), steady(mu_bot), samples, steady(momentum), duration, load(),
         2 * statistics::block_average(steady(mu)).error});
  }

  // ---- measurements at a sample step -----------------------------------------------------
  measure::GrainsView grains_view() const {
    const Bodies& b = system.bodies;
    const auto n = static_cast<std::size_t>(system.grains());
    auto first = [n](const std::vector<double>& v) { return std::span<const double>(v.data(), n); };
    return {first(b.x), first(b.y), first(b.vx), first(b.vy), first(b.omega), first(b.radius), first(b.mass)};
  }

  measure::CellGeometry cell_geometry() const {
    const double margin = parameters.system.bulk_margin;
    return {system.constants.width, system.bottom.y, system.top.y, system.bottom.y + margin, system.top.y - margin,
            system.top.vx};
  }

  template <bool Frictional>
  void measure_sample() {
    ++samples_taken;
    if (auto problem = find_instability(system, stability_context())) return fail(*problem);

    const double scale = 1.0 / (load() * static_cast<double>(wall_sum_steps));
    // μ = τ/P at each wall: the grains drag the top wall back (−x) and the bottom one forward.
    const double sample_mu_top = -top_fx_sum * scale, sample_mu_bot = bottom_fx_sum * scale;
    const double sample_mu = 0.5 * (sample_mu_top + sample_mu_bot);
    reset_wall_sums();

    const measure::GrainsView grains = grains_view();
    const measure::CellGeometry cell = cell_geometry();
    const measure::VelocityProfile profile = measure::velocity_profile(grains, cell, kProfileBin);
    const double sample_rate = measure::bulk_shear_rate(profile, cell);
    // While measuring, fluctuations are taken against the mean profile of the window (this
    // sample included); the transient's series uses the snapshot's own profile, as u(y) is
    // still changing there.
    if (phase == Phase::measuring) measure::merge_profile(mean_profile, profile);
    const measure::VelocityProfile& reference = phase == Phase::measuring ? mean_profile : profile;
    const double sample_dEk = measure::fluctuating_kinetic_energy(grains, reference);
    const double sample_mu_bulk =
        measure::bulk_friction(measure::bulk_stress(grains, contacts, cell, reference));
    const measure::ContactCounts counts = measure::count_contacts(system.grains(), contacts, Frictional);
    const double sample_dZ = measure::distance_to_isostaticity(counts, Frictional);
    const auto [bulk_counts, backbone_counts] = bulk_contact_counts(grains, cell);
    const double sample_phi = measure::bulk_packing_fraction(grains, cell);
    const double sample_Ep =
        measure::elastic_energy_per_grain(contacts, system.grains(), system.constants.kn, system.constants.kt);
    const measure::WallSlip slip = measure::wall_slip(profile, cell);
    const double height = system.height();
    series.push_back(
        {strain, sample_mu, sample_mu_bulk, sample_phi, counts.Z, height, sample_dEk, sample_Ep, sample_rate, system.top.vx});

    if (phase == Phase::transient) {
      rate.transient_H.push_back(height);
      if (const auto speed = run::transient_wall_speed(rate, parameters)) run::change_wall_speed(system, *speed, frictional());
      if (auto note = run::brake_release(strain, rate.transient_H, parameters)) {
        rate.brake_note = std::move(*note);
        begin_measuring();
      }
      return;
    }

    mu.push_back(sample_mu);
    mu_top.push_back(sample_mu_top);
    mu_bot.push_back(sample_mu_bot);
    mu_bulk.push_back(sample_mu_bulk);
    phi.push_back(sample_phi);
    inertial.push_back(sample_rate);
    hold_rate_on_target();
    Z.push_back(counts.Z);
    // Z_nr exists only for samples with a non-rattler backbone (NaN otherwise, left out).
    Z_nr.push_back(counts.Z_nr);
    non_rattler_fraction.push_back(counts.non_rattler_fraction);
    zeta.push_back(counts.zeta);
    dZ.push_back(sample_dZ);
    Z_bulk.push_back(bulk_counts.Z);
    dZ_bulk.push_back(bulk_counts.dZ);
    // Like Z_nr: a sample whose bulk backbone dissolved has no count (left out).
    Z_backbone.push_back(backbone_counts.Z);
    dZ_backbone.push_back(backbone_counts.dZ);
    backbone_fraction.push_back(backbone_counts.fraction);
    dEk.push_back(sample_dEk);
    Ep.push_back(sample_Ep);
    H.push_back(height);
    slip_bottom.push_back(slip.bottom);
    slip_top.push_back(slip.top);
    const auto [rate_lower, rate_upper] = bulk_half_rates(profile, cell);
    inertial_lower.push_back(rate_lower);
    inertial_upper.push_back(rate_upper);
    momentum.push_back(total_momentum_x());
    recorded_strain.push_back(strain);
    accumulate_overlaps();
    // k_t = 0: the normal springs' part of E_p only.
    energy_now = total_energy(measure::elastic_energy_per_grain(contacts, system.grains(), system.constants.kn, 0.0) *
                              system.grains());
    // Γ̇ against this sample's measured bulk rate (a snapshot sheared backwards has none).
    if (parameters.measure.gamma_pdf && sample_rate > 0) measure_local_shear_rates(grains, cell, sample_rate);

    ledger.push_back(ledger_mark());
    stop_if_converged();
  }

  // The run stops once the steady part passes the stopping rule (every statistic it holds) and
  // the physical test; where the part begins is decided again on the whole record first.
  void stop_if_converged() {
    if (mu.size() >= next_truncation_at) decide_steady_start();
    statistics::MultiVerdict verdict = convergence_verdict();
    if (verdict.verdict.converged) {
      decide_steady_start();
      verdict = convergence_verdict();
    }
    if (!verdict.verdict.converged) {
      if (!verdict.statistic.empty()) last_unconverged = verdict.statistic;
      return;
    }
    const statistics::SteadyVerdict steady = steady_verdict();
    if (!steady.steady) {
      last_unconverged = "the steady test";
      steady_reason = steady.reason;
      return;
    }
    phase = Phase::finished;
    status = RunStatus::converged;
    // μ's figures, then what decided.
    message = verdict.verdict.reason + "; " + held_statistics_text() + " within tolerance and steady";
    if (!last_unconverged.empty()) message += ", " + last_unconverged + " the last to pass";
    message += "; " + steady.reason + "; " + steady_note;
    if (!rate.brake_note.empty()) message += "; " + rate.brake_note;
  }

  // The recorded series of statistics::kStoppingStatistics, in its order.
  std::array<const std::vector<double>*, statistics::kStoppingStatistics.size()> stopping_series() const {
    return {&mu, &inertial, &phi, &Z, &dZ, &Ep, &dEk};
  }

  // The stopping rule over every statistic of statistics::kStoppingStatistics (μ first, each
  // with its tolerance factor and scale floor; README, "Convergence").
  statistics::MultiVerdict convergence_verdict() const {
    const std::array<const std::vector<double>*, statistics::kStoppingStatistics.size()> series = stopping_series();
    std::vector<statistics::StatisticSeries> held;  // the ones the run's stopping_statistics names
    for (std::size_t k = 0; k < series.size(); ++k) {
      if (!statistics::stops_on(parameters.convergence.stopping_statistics, k)) continue;
      const statistics::StoppingStatistic& rule = statistics::kStoppingStatistics[k];
      held.push_back({rule.name.data(), steady(*series[k]), rule.tolerance_factor, rule.scale_floor});
    }
    return statistics::check_convergence(held, measured_strain(), parameters.convergence);
  }

  // "mu, I, phi, Z, dZ, Ep and dEk all" or "mu" / "mu and I": what the stopping rule held.
  std::string held_statistics_text() const {
    std::vector<std::string_view> names;
    for (std::size_t k = 0; k < statistics::kStoppingStatistics.size(); ++k)
      if (statistics::stops_on(parameters.convergence.stopping_statistics, k))
        names.push_back(statistics::kStoppingStatistics[k].name);
    std::string text;
    for (std::size_t k = 0; k < names.size(); ++k)
      text.append(k == 0 ? "" : k + 1 == names.size() ? " and " : ", ").append(names[k]);
    return names.size() == statistics::kStoppingStatistics.size() ? text + " all" : text;
  }

  // P_x = Σ m_i v_x,i over the free grains
  double total_momentum_x() const {
    double sum = 0;
    for (int i = 0; i < system.grains(); ++i) sum += system.bodies.mass[i] * system.bodies.vx[i];
    return sum;
  }

  // δ / min(r_i, r_j) of every touching listed pair (wall grains included).
  void accumulate_overlaps() {
    const Bodies& b = system.bodies;
    for (std::size_t k = 0; k < system.pairs.i.size(); ++k) {
      const int i = system.pairs.i[k], j = system.pairs.j[k];
      const double dx = nearest_image(b.x[j] - b.x[i], system.constants.width), dy = b.y[j] - b.y[i];
      const double overlap = b.radius[i] + b.radius[j] - std::sqrt(dx * dx + dy * dy);
      if (overlap <= 0) continue;
      const double relative = overlap / std::min(b.radius[i], b.radius[j]);
      overlap_deepest = std::max(overlap_deepest, relative);
      overlap_sum += relative;
      ++overlap_contacts;
    }
  }

  // γ̇ fitted in the lower and upper halves of the bulk.
  static std::pair<double, double> bulk_half_rates(const measure::VelocityProfile& profile,
                                                   const measure::CellGeometry& cell) {
    measure::CellGeometry lower = cell, upper = cell;
    lower.bulk_high = upper.bulk_low = 0.5 * (cell.bulk_low + cell.bulk_high);
    return {measure::bulk_shear_rate(profile, lower), measure::bulk_shear_rate(profile, upper)};
  }

  // Maxwell counts over the bulk grains, all of them and without rattlers.
  std::pair<measure::SetCounts, measure::SetCounts> bulk_contact_counts(const measure::GrainsView& grains,
                                                                        const measure::CellGeometry& cell) const {
    std::vector<bool> in_bulk(static_cast<std::size_t>(system.grains()));
    for (int i = 0; i < system.grains(); ++i) in_bulk[i] = grains.y[i] >= cell.bulk_low && grains.y[i] <= cell.bulk_high;
    const std::vector<bool> everyone(in_bulk.size(), true);
    const std::vector<bool> kept = measure::non_rattlers(system.grains(), contacts, frictional());
    return {measure::count_set(in_bulk, everyone, contacts, frictional()),
            measure::count_set(in_bulk, kept, contacts, frictional())};
  }

  // Γ̇ of the bulk grains, against the measured bulk shear rate γ̇ of the same snapshot.
  void measure_local_shear_rates(const measure::GrainsView& grains, const measure::CellGeometry& cell,
                                 double gamma_dot) {
    pairs_within(system, measure::coarse_graining_cutoff(kCoarseGrainingWidth), coarse_grid, neighbours);
    measure::local_shear_rates(grains, neighbours, kCoarseGrainingWidth, rates);
    bulk_rates.clear();
    for (int i = 0; i < system.grains(); ++i) {
      if (grains.y[i] >= cell.bulk_low && grains.y[i] <= cell.bulk_high) bulk_rates.push_back(rates[i]);
    }
    measure::accumulate(gamma, bulk_rates, gamma_dot);
  }

  // ---- results ---------------------------------------------------------------------------
  std::string transient_overlap_note() const {
    if (transient_overlap_steps == 0) return "";
    std::ostringstream out;
    out << "; the transient (discarded) went past the validity bound overlap_limit " << system.constants.overlap_limit
        << " r on " << transient_overlap_steps << " steps from strain " << shortest(transient_overlap_strain);
    return out.str();
  }

  RunResults results() const {
    RunResults r;
    r.status = status;
    r.message = message + transient_overlap_note();
    r.strain = strain;
    r.measuring_start_strain = measuring_start_strain;
    r.wall_speed_factor = rate.correction;
    r.steps = shear_steps;
    r.preparation_steps = preparation_steps;
    r.dt = system.constants.dt;
    r.wall_mass = system.top.mass;
    using statistics::block_average;
    r.mu = block_average(steady(mu));
    r.mu_top = block_average(steady(mu_top));
    r.mu_bot = block_average(steady(mu_bot));
    r.mu_bulk = block_average(steady(mu_bulk));
    r.phi = block_average(steady(phi));
    r.I = block_average(steady(inertial));
    r.Z = block_average(steady(Z));
    r.Z_nr = block_average(finite(steady(Z_nr)));
    r.non_rattler_fraction = block_average(steady(non_rattler_fraction));
    r.zeta = block_average(steady(zeta));
    r.dZ = block_average(steady(dZ));
    r.Z_bulk = block_average(steady(Z_bulk));
    r.dZ_bulk = block_average(steady(dZ_bulk));
    r.Z_backbone = block_average(finite(steady(Z_backbone)));
    r.dZ_backbone = block_average(finite(steady(dZ_backbone)));
    r.backbone_fraction = block_average(steady(backbone_fraction));
    r.dEk = block_average(steady(dEk));
    r.Ep = block_average(steady(Ep));
    r.H = block_average(steady(H));
    if (overlap_contacts > 0) {
      r.overlap_max = overlap_deepest;
      r.overlap_mean = overlap_sum / static_cast<double>(overlap_contacts);
    }
    r.I_lower = block_average(steady(inertial_lower));
    r.I_upper = block_average(steady(inertial_upper));
    if (!H.empty()) {
      const Estimate dEp = statistics::fluctuation_amplitude(steady(Ep)), dH = statistics::fluctuation_amplitude(steady(H));
      r.dEp = dEp.mean;
      r.dEp_err = dEp.error;
      r.dH = dH.mean;
      r.dH_err = dH.error;
      // δE_g = P W δH / N
      r.dEg = system.constants.pressure * system.constants.width * r.dH / system.grains();
      const std::span<const double> top = steady(mu_top), bottom = steady(mu_bot);
      std::vector<double> imbalance(top.size());
      for (std::size_t k = 0; k < top.size(); ++k) imbalance[k] = top[k] - bottom[k];
      const Estimate balance = block_average(imbalance);
      // The walls' momentum balance: μ_top − μ_bot, 0 in steady simple shear.
      r.wall_imbalance = balance.mean;
      r.wall_imbalance_err = balance.error;
      r.slip_bottom = block_average(steady(slip_bottom)).mean;
      r.slip_top = block_average(steady(slip_top)).mean;
      r.slip = r.slip_bottom + r.slip_top;
    }
    if (!ledger.empty() && ledger.back().steps > ledger[std::min<std::size_t>(steady_first, ledger.size() - 1)].steps) {
      // The steady part's sums: from the mark before its first sample to the last one.
      const LedgerMark& from = ledger[std::min<std::size_t>(steady_first, ledger.size() - 1)];
      const LedgerMark& to = ledger.back();
      r.wall_pressure_ratio = (to.top_fy_sum - from.top_fy_sum) / (to.steps - from.steps) / load();
      // (W_walls − D_dashpot − D_friction − ΔE_stored)/W_walls over the window, where
      // D_dashpot + D_friction = D_non-stored − ΔE_t (friction's work, less what went into the
      // tangential springs) and ΔE_stored = ΔE_k + ΔE_n + ΔE_t: ΔE_t cancels.
      const double walls = to.wall_work - from.wall_work;
      const double stored_change = to.energy - from.energy;
      r.energy_balance_residual = (walls + (to.speed_change_work - from.speed_change_work) -
                                   (to.non_stored_work - from.non_stored_work) - stored_change) /
                                  walls;
    }
    if (parameters.measure.gamma_pdf && gamma.samples > 0) {
      r.gamma_pdf = measure::histogram(gamma);
      r.dGamma = measure::relative_spread(gamma);
    }
    r.series = series;
    return r;
  }

  Progress progress() const {
    Progress p;
    p.phase = phase;
    p.status = status;
    p.strain = strain;
    p.target_strain = parameters.convergence.max_strain;
    p.steps = steps;
    const Estimate e = statistics::block_average(steady(mu));
    p.mu = e.mean;
    p.mu_err = e.error;
    return p;
  }

  // ---- packings --------------------------------------------------------------------------
  void load_packing(std::span<const std::byte> blob) {
    run::PreparedPacking packing = run::read_packing(blob);
    run::check_same_preparation(packing.made_for, parameters);
    system = std::move(packing.system);
    built_height = packing.built_height;
    preparation_steps = packing.preparation_steps;
    steps = preparation_steps;
    prepared.assign(blob.begin(), blob.end());
    configure_dynamics(system, parameters);
    start_shear();
  }

  // The warm start: the source's grains, walls and springs at the end of its shear, every
  // velocity × I/I_source, then this run's own transient from strain 0. V = c I ⟨H⟩ keeps the
  // source's slip correction c (neighbouring I slip alike), so the corrections that remain are few.
  void warm_start_from(const State& source) {
    run::check_same_preparation(source.parameters, parameters, "warm start source");
    if (source.phase == Phase::preparing) throw CheckpointError("warm start: the source state has not been sheared");
    system = source.system;
    random = source.random;
    built_height = source.built_height;
    prepared = source.prepared;
    configure_dynamics(system, parameters);
    rate.correction = source.rate.correction;
    rescale_shear(system, target_rate() / source.target_rate());
    phase = Phase::transient;
    system.top.drag = 0;
    reset_wall_sums();
    if (parameters.convergence.transient_strain <= 0) begin_measuring();
  }
};

// ---- the public face ---------------------------------------------------------------------
Simulation::Simulation(const RunParameters& parameters) : state_(std::make_unique<State>()) {
  validate(parameters);
  state_->parameters = parameters;
  state_->random = Random(parameters.system.seed);
  state_->start();
}

Simulation::Simulation(const RunParameters& parameters, std::span<const std::byte> prepared_packing)
    : state_(std::make_unique<State>()) {
  validate(parameters);
  state_->parameters = parameters;
  state_->random = Random(parameters.system.seed);
  state_->load_packing(prepared_packing);
}

Simulation::Simulation(std::unique_ptr<State> state) : state_(std::move(state)) {}
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;
Simulation::~Simulation() = default;

Simulation Simulation::restore(std::span<const std::byte> blob) {
  checkpoint::Reader r(blob, checkpoint::Kind::full_state);
  auto state = std::make_unique<State>();
  state->fields(r);
  r.expect_end();
  return Simulation(std::move(state));
}

Simulation Simulation::warm_start(const RunParameters& parameters, std::span<const std::byte> sheared_end_state) {
  validate(parameters);
  const Simulation source = restore(sheared_end_state);
  auto state = std::make_unique<State>();
  state->parameters = parameters;
  state->warm_start_from(*source.state_);
  return Simulation(std::move(state));
}

std::vector<std::byte> Simulation::checkpoint() const {
  checkpoint::Writer w;
  state_->fields(w);
  return w.finish(checkpoint::Kind::full_state);
}

std::vector<std::byte> Simulation::prepared_packing() const { return state_->prepared; }

Progress Simulation::advance(std::uint64_t max_steps) {
  State& s = *state_;
  if (s.frictional()) {
    for (std::uint64_t k = 0; k < max_steps && s.phase != Phase::finished; ++k) s.step<true>();
  } else {
    for (std::uint64_t k = 0; k < max_steps && s.phase != Phase::finished; ++k) s.step<false>();
  }
  return s.progress();
}

bool Simulation::done() const { return state_->phase == Phase::finished; }
Progress Simulation::progress() const { return state_->progress(); }
RunResults Simulation::results() const { return state_->results(); }
const RunParameters& Simulation::parameters() const { return state_->parameters; }

void Simulation::extend(double max_strain) {
  State& s = *state_;
  RunParameters raised = s.parameters;
  raised.convergence.max_strain = std::max(max_strain, s.parameters.convergence.max_strain);
  validate(raised);
  s.parameters = raised;
  // A run stopped by an instability or the overlap bound would stop again at once: it stays.
  const bool stopped = s.status == RunStatus::unstable || s.status == RunStatus::overlap_bound;
  if (s.phase == Phase::finished && !stopped && s.strain < raised.convergence.max_strain) {
    // A run that ended in its transient (nothing measured) goes on with the transient.
    s.phase = std::isnan(s.measuring_start_strain) ? Phase::transient : Phase::measuring;
    s.status = RunStatus::running;
    s.message.clear();
  }
}

}  // namespace granular::engine
