// One shear-cell run: preparation under P, shear at the target I, samples, convergence.
#include "engine/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "engine/checkpoint/archive.hpp"
#include "engine/checkpoint/system_fields.hpp"
#include "engine/dynamics/cell_builder.hpp"
#include "engine/dynamics/coarse_pairs.hpp"
#include "engine/dynamics/energy_ledger.hpp"
#include "engine/dynamics/instability.hpp"
#include "engine/dynamics/integrator.hpp"
#include "engine/dynamics/pair_loop.hpp"
#include "engine/dynamics/verlet_step.hpp"
#include "engine/measure/contacts.hpp"
#include "engine/measure/local_shear_rate.hpp"
#include "engine/measure/profile.hpp"
#include "engine/measure/stress.hpp"
#include "engine/neighbour/verlet_list.hpp"
#include "engine/schema/parameter_fields.hpp"
#include "engine/statistics/block_average.hpp"
#include "engine/statistics/convergence.hpp"

namespace granular::engine {
namespace {

// Preparation is over when the packing is at rest: translational kinetic energy per grain
// below kRestKineticEnergy (in P d², i.e. velocities ~ 1e-3 sqrt(P/m); rotation is left out
// because a spinning rattler keeps its spin forever), the wall nearly still and carrying P W
// within kRestLoadTolerance. Checked every kRestCheckTime (in sqrt(m/P)).
constexpr double kRestKineticEnergy = 1e-6;
constexpr double kRestWallSpeed = 1e-4;
constexpr double kRestLoadTolerance = 1e-3;
constexpr double kRestCheckTime = 0.5;
// Preparation gives up waiting for rest after this time and shears what it has.
constexpr double kMaxPreparationTime = 2000.0;
// During preparation only, the wall's fall is braked by a drag c = P W / v_fall with the terminal
// speed v_fall = min(1, 0.05 sqrt(S)) sqrt(P/m): an impact at v_fall overlaps by about
// v_fall sqrt(m/k_n) <= 0.05 d, whatever S.
double preparation_wall_speed(double stiffness) { return std::min(1.0, 0.05 * std::sqrt(stiffness)); }
// The state is scanned for NaN, escaped grains and a runaway wall every kScanSteps steps.
constexpr std::uint64_t kScanSteps = 64;
// Bin width (in d) of the velocity profile u(y).
constexpr double kProfileBin = 1.0;
// κ of the coarse-grained local shear rate Γ̇ (the paper's κ = d).
constexpr double kCoarseGrainingWidth = 1.0;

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

  // Shear: V/⟨H⟩ = I. V follows I·⟨H⟩ during the transient (⟨H⟩ over its second half) and is
  // frozen when measuring starts.
  double strain = 0;
  std::uint64_t samples_taken = 0;

  // Wall forces summed over the steps since the last sample.
  double top_fx_sum = 0, top_fy_sum = 0, bottom_fx_sum = 0, bottom_fy_sum = 0;
  std::uint64_t wall_sum_steps = 0;

  // The measuring window: wall load and the energy balance. The energies are kinetic plus the
  // normal springs' (the tangential springs' energy cancels out of the balance: see results()).
  double window_top_fy_sum = 0;
  std::uint64_t window_steps = 0;
  double wall_work = 0, non_stored_work_sum = 0;
  double energy_at_window_start = 0, energy_now = 0;

  // Samples in the measuring window.
  std::vector<double> mu, mu_top, mu_bot, mu_bulk, phi, inertial, Z, Z_nr, zeta, dZ, dEk, Ep, H;
  std::vector<double> slip_bottom, slip_top, non_rattler_fraction;
  // Maxwell counts on the bulk grains (measure::count_set), rattlers in and out.
  std::vector<double> Z_bulk, dZ_bulk, Z_backbone, dZ_backbone, backbone_fraction;
  // u(y) averaged over the window's samples so far (docs/design.md: δE_k and the kinetic stress take
  // velocities relative to the mean profile, not to each snapshot's own profile).
  measure::VelocityProfile mean_profile;
  std::vector<Sample> series;
  measure::GammaAccumulator gamma;
  std::vector<std::byte> prepared;

  // Scratch, rebuilt before every use (never part of the state).
  CellGrid grid, coarse_grid;
  std::vector<measure::Contact> contacts;
  std::vector<measure::NeighbourPair> neighbours;
  std::vector<double> rates, bulk_rates;

  template <class A>
  void fields(A& a) {
    a(parameters); a(system); a(random); a(built_height);
    a(phase); a(status); a(message); a(steps); a(preparation_steps); a(shear_steps);
    a(strain); a(samples_taken);
    a(top_fx_sum); a(top_fy_sum); a(bottom_fx_sum); a(bottom_fy_sum); a(wall_sum_steps);
    a(window_top_fy_sum); a(window_steps); a(wall_work); a(non_stored_work_sum);
    a(energy_at_window_start); a(energy_now);
    for (auto* v : {&mu, &mu_top, &mu_bot, &mu_bulk, &phi, &inertial, &Z, &Z_nr, &zeta, &dZ, &dEk, &Ep, &H,
                    &slip_bottom, &slip_top, &non_rattler_fraction, &Z_bulk, &dZ_bulk, &Z_backbone, &dZ_backbone,
                    &backbone_fraction})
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

  void fail(std::string why) {
    status = RunStatus::unstable;
    phase = Phase::finished;
    message = std::move(why);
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
    if (totals.worst_overlap_excess > 0) return fail(overlap_message(system, stability_context()));
    if (steps % kScanSteps == 0) {
      if (auto problem = find_instability(system, stability_context())) fail(*problem);
    }
  }

  // ---- phases --------------------------------------------------------------------------
  void next_phase_if_due() {
    if (phase == Phase::preparing) {
      const auto check_every = static_cast<std::uint64_t>(std::ceil(kRestCheckTime / system.constants.dt));
      if (preparation_steps % check_every == 0 && (at_rest() || system.time >= kMaxPreparationTime)) finish_preparation();
      return;
    }
    if (phase == Phase::measuring && strain >= parameters.convergence.max_strain) {
      phase = Phase::finished;
      status = RunStatus::unconverged;
      std::ostringstream out;
      out << "reached max_strain " << parameters.convergence.max_strain << " without converging";
      if (parameters.convergence.rel_tol == 0) out << " (rel_tol 0: ran to max_strain as asked)";
      const auto verdict = statistics::check_convergence(mu, measured_strain(), parameters.convergence);
      out << "; " << verdict.reason;
      message = out.str();
    }
  }

  // The strain the window's samples stand for, one sample_strain each: the window starts at the
  // first sample at or after transient_strain, so the raw strain difference can fall a step
  // short of min_strain even when the window holds min_strain/sample_strain samples.
  double measured_strain() const { return static_cast<double>(mu.size()) * parameters.measure.sample_strain; }

  bool at_rest() const {
    const double kinetic_per_grain = translational_kinetic_energy(system) / system.grains();
    return kinetic_per_grain < kRestKineticEnergy && std::abs(system.top.vy) < kRestWallSpeed &&
           std::abs(system.top.force_y / load() - 1.0) < kRestLoadTolerance;
  }

  void finish_preparation() {
    prepared = packing_blob();
    start_shear();
  }

  void start_shear() {
    phase = Phase::transient;
    system.top.drag = 0;
    system.top.vx = target_rate() * system.height();
    place_wall_grains(system);
    reset_wall_sums();
    if (parameters.convergence.transient_strain <= 0) begin_measuring();
  }

  void reset_wall_sums() {
    top_fx_sum = top_fy_sum = bottom_fx_sum = bottom_fy_sum = 0;
    wall_sum_steps = 0;
  }

  double total_energy(double normal_elastic) const { return kinetic_energy(system) + normal_elastic; }

  void begin_measuring() {
    phase = Phase::measuring;
    energy_at_window_start = energy_now = total_energy(normal_elastic_energy_now());
    wall_work = non_stored_work_sum = 0;
    window_top_fy_sum = 0;
    mean_profile = {};
    window_steps = 0;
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

  // During the transient V follows I·⟨H⟩, ⟨H⟩ over the second half of the transient so far.
  void adapt_wall_velocity() {
    double sum = 0;
    int count = 0;
    for (const Sample& s : series) {
      if (s.strain >= 0.5 * strain) sum += s.H, ++count;
    }
    if (count > 0) system.top.vx = target_rate() * sum / count;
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
    series.push_back({strain, sample_mu, sample_mu_bulk, sample_phi, counts.Z, height, sample_dEk, sample_Ep});

    if (phase == Phase::transient) {
      if (strain >= parameters.convergence.transient_strain) {
        adapt_wall_velocity();
        begin_measuring();
      } else {
        adapt_wall_velocity();
      }
      return;
    }

    mu.push_back(sample_mu);
    mu_top.push_back(sample_mu_top);
    mu_bot.push_back(sample_mu_bot);
    mu_bulk.push_back(sample_mu_bulk);
    phi.push_back(sample_phi);
    inertial.push_back(sample_rate);
    Z.push_back(counts.Z);
    // Z_nr exists only for samples with a non-rattler backbone (NaN otherwise, left out).
    if (std::isfinite(counts.Z_nr)) Z_nr.push_back(counts.Z_nr);
    non_rattler_fraction.push_back(counts.non_rattler_fraction);
    zeta.push_back(counts.zeta);
    dZ.push_back(sample_dZ);
    Z_bulk.push_back(bulk_counts.Z);
    dZ_bulk.push_back(bulk_counts.dZ);
    // Like Z_nr: a sample whose bulk backbone dissolved has no count (left out).
    if (std::isfinite(backbone_counts.Z)) Z_backbone.push_back(backbone_counts.Z);
    if (std::isfinite(backbone_counts.dZ)) dZ_backbone.push_back(backbone_counts.dZ);
    backbone_fraction.push_back(backbone_counts.fraction);
    dEk.push_back(sample_dEk);
    Ep.push_back(sample_Ep);
    H.push_back(height);
    slip_bottom.push_back(slip.bottom);
    slip_top.push_back(slip.top);
    // k_t = 0: the normal springs' part of E_p only.
    energy_now = total_energy(measure::elastic_energy_per_grain(contacts, system.grains(), system.constants.kn, 0.0) *
                              system.grains());
    // Γ̇ against this sample's measured bulk rate (a snapshot sheared backwards has none).
    if (parameters.measure.gamma_pdf && sample_rate > 0) measure_local_shear_rates(grains, cell, sample_rate);

    const auto verdict = statistics::check_convergence(mu, measured_strain(), parameters.convergence);
    if (verdict.converged) {
      phase = Phase::finished;
      status = RunStatus::converged;
      message = verdict.reason;
    }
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
  RunResults results() const {
    RunResults r;
    r.status = status;
    r.message = message;
    r.strain = strain;
    r.steps = shear_steps;
    r.preparation_steps = preparation_steps;
    r.dt = system.constants.dt;
    r.wall_mass = system.top.mass;
    using statistics::block_average;
    r.mu = block_average(mu);
    r.mu_top = block_average(mu_top);
    r.mu_bot = block_average(mu_bot);
    r.mu_bulk = block_average(mu_bulk);
    r.phi = block_average(phi);
    r.I = block_average(inertial);
    r.Z = block_average(Z);
    r.Z_nr = block_average(Z_nr);
    r.non_rattler_fraction = block_average(non_rattler_fraction);
    r.zeta = block_average(zeta);
    r.dZ = block_average(dZ);
    r.Z_bulk = block_average(Z_bulk);
    r.dZ_bulk = block_average(dZ_bulk);
    r.Z_backbone = block_average(Z_backbone);
    r.dZ_backbone = block_average(dZ_backbone);
    r.backbone_fraction = block_average(backbone_fraction);
    r.dEk = block_average(dEk);
    r.Ep = block_average(Ep);
    r.H = block_average(H);
    if (!H.empty()) {
      r.dEp = statistics::standard_deviation(Ep);
      r.dH = statistics::standard_deviation(H);
      // δE_g = P W δH / N
      r.dEg = system.constants.pressure * system.constants.width * r.dH / system.grains();
      r.slip_bottom = block_average(slip_bottom).mean;
      r.slip_top = block_average(slip_top).mean;
      r.slip = r.slip_bottom + r.slip_top;
    }
    if (window_steps > 0) {
      r.wall_pressure_ratio = window_top_fy_sum / static_cast<double>(window_steps) / load();
      // (W_walls − D_dashpot − D_friction − ΔE_stored)/W_walls over the window, where
      // D_dashpot + D_friction = D_non-stored − ΔE_t (friction's work, less what went into the
      // tangential springs) and ΔE_stored = ΔE_k + ΔE_n + ΔE_t: ΔE_t cancels.
      const double stored_change = energy_now - energy_at_window_start;
      r.energy_balance_residual = (wall_work - non_stored_work_sum - stored_change) / wall_work;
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
    const Estimate e = statistics::block_average(mu);
    p.mu = e.mean;
    p.mu_err = e.error;
    return p;
  }

  // ---- packings --------------------------------------------------------------------------
  std::vector<std::byte> packing_blob() const {
    checkpoint::Writer w;
    RunParameters key = parameters;
    w(key);
    System packed = system;
    w(packed);
    double height = built_height;
    w(height);
    std::uint64_t prep = preparation_steps;
    w(prep);
    return w.finish(checkpoint::Kind::prepared_packing);
  }

  void load_packing(std::span<const std::byte> blob) {
    checkpoint::Reader r(blob, checkpoint::Kind::prepared_packing);
    RunParameters made_for;
    r(made_for);
    r(system);
    r(built_height);
    r(preparation_steps);
    r.expect_end();
    check_same_preparation(made_for);
    steps = preparation_steps;
    prepared.assign(blob.begin(), blob.end());
    configure_dynamics(system, parameters);
    start_shear();
  }

  // Every field the table marks `preparation` must match (grains, height, polydispersity, S,
  // mu_p, seed, e, k_t/k_n, dt_fraction, wall_mass_ratio): the packing was integrated with them.
  void check_same_preparation(const RunParameters& made_for) const {
    for (const schema::ParameterField& field : schema::parameter_fields()) {
      if (!field.preparation) continue;
      const double was = schema::value_of(field, made_for), is = schema::value_of(field, parameters);
      if (was == is) continue;
      std::ostringstream out;
      out << "prepared packing: made with " << field.name << " = " << was << ", this run has " << is;
      throw CheckpointError(out.str());
    }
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
  if (s.phase == Phase::finished && s.status != RunStatus::unstable && s.strain < raised.convergence.max_strain) {
    s.phase = Phase::measuring;
    s.status = RunStatus::running;
    s.message.clear();
  }
}

}  // namespace granular::engine
