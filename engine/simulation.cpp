// One shear-cell run, stage by stage (README, "Protocol" and "Where measuring starts"): the cell
// prepared under P, the braked transient with V = c I ⟨H⟩, the record with the rate hold, the
// sample and the stopping rule. Each stage is a unit of engine/run/; this file keeps the state,
// the step and the order of the stages.
#include "engine/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "engine/cost.hpp"
#include "engine/dynamics/cell_builder.hpp"
#include "engine/dynamics/instability.hpp"
#include "engine/dynamics/integrator.hpp"
#include "engine/dynamics/pair_loop.hpp"
#include "engine/dynamics/rescale_shear.hpp"
#include "engine/dynamics/verlet_step.hpp"
#include "engine/dynamics/wall_feedback.hpp"
#include "engine/neighbour/verlet_list.hpp"
#include "engine/run/ledger.hpp"
#include "engine/run/preparation.hpp"
#include "engine/run/rate_control.hpp"
#include "engine/run/record.hpp"
#include "engine/run/results.hpp"
#include "engine/run/sampler.hpp"
#include "engine/run/state_fields.hpp"
#include "engine/run/stopping.hpp"
#include "engine/statistics/block_average.hpp"

namespace granular::engine {
namespace {

// The state is scanned for NaN, escaped grains and a runaway wall every kScanSteps steps.
constexpr std::uint64_t kScanSteps = 64;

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
  // transient_strain on V is held on the target I by the rate hold (c follows).
  double strain = 0;
  std::uint64_t samples_taken = 0;
  run::RateControl rate;
  run::WallForceSums wall_sums;  // since the last sample
  run::Record record;            // every sample from the brake's release on, and its steady part
  run::RecordLedger ledger;      // the record's energy balance and wall load
  run::StoppingNotes stopping;
  run::TransientOverlaps transient_overlaps;
  std::vector<Sample> series;       // every sample after the start of shear
  std::vector<std::byte> prepared;  // the packing at the end of preparation

  // Every member above is checkpointed under its name: engine/run/state_fields.hpp.

  // Scratch, rebuilt before every use (never part of the state).
  CellGrid grid;
  run::Sampler sampler;

  bool frictional() const { return parameters.point.friction > 0; }
  double load() const { return system.constants.pressure * system.constants.width; }
  double target_rate() const { return parameters.point.inertial_number; }

  // Grains placed without overlap, to be compressed under P with V = 0.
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
    const PairLoopTotals totals = phase == Phase::measuring ? integrate<Frictional, true>(sample_now)
                                                            : integrate<Frictional, false>(sample_now);
    account(totals, strain_increment);
    if (status == RunStatus::running && sample_now) take_sample();
    if (status == RunStatus::running) next_phase_if_due();
  }

  double next_sample_strain() const {
    return static_cast<double>(samples_taken + 1) * parameters.measure.sample_strain;
  }

  // The Verlet step; while measuring (Accounting) it also collects the energy ledger's sums, and
  // at a sample step the sampler keeps the step's contacts.
  template <bool Frictional, bool Accounting>
  PairLoopTotals integrate(bool sample_now) {
    const PairLoopTotals totals = sample_now
                                      ? verlet_step<Frictional, Accounting>(system, grid, sampler.contact_recorder(system))
                                      : verlet_step<Frictional, Accounting>(system, grid);
    if constexpr (Accounting)
      ledger.add_non_stored_work(totals.non_stored_power, system.constants.dt);
    return totals;
  }

  StabilityContext stability_context() const {
    return {parameters.point.stiffness, strain, built_height};
  }

  void account(const PairLoopTotals& totals, double strain_increment) {
    ++steps;
    if (phase == Phase::preparing) {
      ++preparation_steps;
    } else {
      ++shear_steps;
      strain += strain_increment;
    }
    wall_sums.add(system);
    if (phase == Phase::measuring) ledger.add_wall_step(system);
    // The validity bound holds for the packing and for what is measured. The shear transient is
    // discarded: a contact past the bound there (at S 20, I 0.06 from strain 1.95, under the
    // transient's wall brake; the steady flow after it stays below 0.497 r) is noted in the
    // message, not the end of the run.
    if (totals.worst_overlap_excess > 0) {
      if (phase != Phase::transient)
        return fail(overlap_message(system, stability_context()), RunStatus::overlap_bound);
      transient_overlaps.count(strain);
    }
    if (steps % kScanSteps == 0) {
      if (auto problem = find_instability(system, stability_context())) fail(*problem);
    }
  }

  // ---- the protocol (README, "Protocol" and "Where measuring starts"), stage by stage ----
  // preparing: compressed under P with V = 0 until at rest, the packing kept;
  // transient: sheared from the affine flow under the braked wall, V = c I ⟨H⟩, until the layer
  //            has settled;
  // measuring: every sample recorded with V held on the target, until the record's steady part
  //            passes the stopping rule and the physical test, or at max_strain.
  void next_phase_if_due() {
    if (phase == Phase::preparing) {
      if (run::preparation_over(system, preparation_steps)) finish_preparation();
      return;
    }
    if (phase == Phase::measuring && strain >= parameters.convergence.max_strain) stop_at_max_strain();
  }

  void finish_preparation() {
    prepared = run::packing_blob({parameters, system, built_height, preparation_steps});
    start_shear();
  }

  void start_shear() {
    phase = Phase::transient;
    apply_wall_control(system, parameters);
    run::start_braked_shear(system, target_rate(), load(), frictional());
    wall_sums = {};
    if (parameters.convergence.transient_strain <= 0) begin_measuring();
  }

  // Every sample_strain: the sample, then the transient's or the record's stage.
  void take_sample() {
    ++samples_taken;
    if (auto problem = find_instability(system, stability_context())) return fail(*problem);
    const bool recording = phase == Phase::measuring;
    const run::SampleMeasures sample =
        sampler.measure(system, wall_sums, parameters, recording ? &record.mean_profile : nullptr);
    wall_sums = {};
    series.push_back(run::shear_sample(sample, strain, system.top.vx));
    if (recording)
      record_sample(sample);
    else
      transient_sample(sample);
  }

  // In the braked transient: V = c I ⟨H⟩, and the brake released once the layer has settled.
  void transient_sample(const run::SampleMeasures& sample) {
    rate.transient_H.push_back(sample.H);
    if (const auto speed = run::transient_wall_speed(rate, parameters)) run::change_wall_speed(system, *speed, frictional());
    if (auto note = run::brake_release(strain, rate.transient_H, parameters)) {
      rate.brake_note = std::move(*note);
      begin_measuring();
    }
  }

  // The record starts with the wall brake off: every sample from here on is kept, and where the
  // steady part begins is decided from them afterwards (decide_steady_start).
  void begin_measuring() {
    phase = Phase::measuring;
    system.top.drag = 0;
    record.begin(strain);
    rate.transient_H = {};
    ledger.begin(kinetic_energy(system) + run::normal_spring_energy_of_pairs(system));
    if (parameters.measure.gamma_pdf && parameters.measure.gamma_displacement) start_travel();
  }

  // The grains' x displacements (Bodies::x_travel) from zero, and the time they start at: the
  // drift adds v_x dt to them every step from here on.
  void start_travel() {
    system.bodies.x_travel.assign(static_cast<std::size_t>(system.grains()), 0.0);
    record.travel_start_time = system.time;
  }

  // In the record: the sample into every series, the rate hold, what the sample leaves once the
  // hold has acted (the grains' momentum, the overlaps, Γ̇ and the ledger's mark), the stopping
  // rule.
  void record_sample(const run::SampleMeasures& sample) {
    record.append(sample, strain);
    hold_rate_on_target();
    record.momentum.push_back(run::momentum_x(system));
    run::tally_overlaps(system, record.overlaps);
    // Γ̇ against this sample's measured bulk rate (a snapshot sheared backwards has none), and
    // with gamma_mean_rate every sample's Γ̇ for the record's mean rate.
    const MeasureParameters& asked = parameters.measure;
    if (asked.gamma_pdf && (sample.I > 0 || asked.gamma_mean_rate))
      sampler.measure_local_shear_rates(
          system, parameters.system.bulk_margin, sample.I,
          {record.gamma, record.gamma_kappa1p5, record.gamma_kappa2, record.gamma_mean_rate},
          {asked.gamma_wide_kernels, asked.gamma_mean_rate});
    // With gamma_displacement, Γ̇ again with u_i = Δx_i/Δt over the time since the previous sample
    // (the seed's "u_i the horizontal velocity of grain i at time t" as a snapshot velocity).
    if (asked.gamma_pdf && asked.gamma_displacement) {
      sampler.measure_displacement_shear_rates(
          system, parameters.system.bulk_margin, system.time - record.travel_start_time,
          {record.gamma_displacement, record.gamma_displacement_mean_rate});
      start_travel();
    }
    ledger.mark(kinetic_energy(system) + sampler.normal_spring_energy(system));
    stop_if_converged();
  }

  // The rate hold (run::rate_hold_factor); the ledger books the work of its affine increment.
  void hold_rate_on_target() {
    if (const auto factor = run::rate_hold_factor(record["I"], target_rate(), parameters.measure.sample_strain))
      ledger.speed_change_work += run::rescale_wall_speed(system, rate, *factor, frictional());
  }

  void stop_if_converged() {
    auto converged = run::stop_if_converged(record, stopping, parameters, load(), rate.brake_note);
    if (!converged) return;
    phase = Phase::finished;
    status = RunStatus::converged;
    message = std::move(*converged);
  }

  // What the truncation gives, under a status that says the stopping rule was not met.
  void stop_at_max_strain() {
    message = run::stop_unconverged(record, parameters, load(), rate.brake_note);
    phase = Phase::finished;
    status = RunStatus::unconverged;
  }

  void fail(std::string why, RunStatus how = RunStatus::unstable) {
    // The statistics recorded before the end are kept: their steady part is decided on all of them.
    const bool recorded = phase == Phase::measuring && record.samples() > 0;
    if (recorded) run::decide_steady_start(record, parameters.convergence);
    status = how;
    phase = Phase::finished;
    message = std::move(why);
    if (recorded && how == RunStatus::overlap_bound) message += "; " + record.steady_note;
  }

  // ---- results -------------------------------------------------------------------------
  RunResults results() const {
    RunResults r = run::steady_statistics(record, ledger, system.constants, parameters.measure.gamma_pdf);
    r.status = status;
    r.message = message + run::transient_overlap_note(transient_overlaps, system.constants.overlap_limit);
    r.strain = strain;
    r.measuring_start_strain = record.measuring_start_strain;
    r.wall_speed_factor = rate.correction;
    r.steps = shear_steps;
    r.preparation_steps = preparation_steps;
    r.dt = system.constants.dt;
    r.wall_mass = system.top.mass;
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
    const Estimate e = statistics::block_average(record.steady(record["mu"]));
    p.mu = e.mean;
    p.mu_err = e.error;
    return p;
  }

  // ---- starts from another run's state -------------------------------------------------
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
    // The source's displacements are its own record's; this run starts its own with its record.
    system.bodies.x_travel.clear();
    random = source.random;
    built_height = source.built_height;
    prepared = source.prepared;
    configure_dynamics(system, parameters);
    apply_wall_control(system, parameters);
    rate.correction = source.rate.correction;
    rescale_shear(system, target_rate() / source.target_rate());
    phase = Phase::transient;
    system.top.drag = 0;
    wall_sums = {};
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
  auto state = std::make_unique<State>();
  run::read_state(blob, *state);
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
  return run::write_state(*state_);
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
    s.phase = std::isnan(s.record.measuring_start_strain) ? Phase::transient : Phase::measuring;
    s.status = RunStatus::running;
    s.message.clear();
  }
}

}  // namespace granular::engine
