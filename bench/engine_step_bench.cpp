// Google Benchmark of the shear step on the paper's scene (N = 2000, H = 50 d, S = 1000,
// I = 0.01, dt = t_c/50), of each of its stages, of its scaling with N, and of what every
// "skip what a scene doesn't need" buys. Rates are per CPU second (Google Benchmark's default),
// so that load from other processes on a shared machine disturbs them less than wall time.
//
//   build-bench/bin/engine_step_bench [--benchmark_filter=...] [--benchmark_format=json]
//
// Prepared packings are cached in $GRANULAR_BENCH_CACHE (default ./bench_packings): the first
// run prepares N = 500, 1000, 2000 and 4000 (at μp = 0.4 and 0) with the engine itself; larger N
// are the N = 2000 packing tiled side by side along x (the cell is periodic in x, so the copies
// join seamlessly), which keeps set-up minutes, not hours, on a shared machine.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include "engine/checkpoint/archive.hpp"
#include "engine/checkpoint/system_fields.hpp"
#include "engine/dynamics/coarse_pairs.hpp"
#include "engine/dynamics/integrator.hpp"
#include "engine/dynamics/pair_loop.hpp"
#include "engine/measure/contacts.hpp"
#include "engine/measure/local_shear_rate.hpp"
#include "engine/measure/profile.hpp"
#include "engine/measure/stress.hpp"
#include "engine/neighbour/spatial_order.hpp"
#include "engine/neighbour/verlet_list.hpp"
#include "engine/rng.hpp"
#include "engine/simulation.hpp"
#include "bench/packing_cache.hpp"

namespace {

using namespace granular::engine;
using namespace granular::bench;

// Steps per benchmark iteration of the whole step (spans a sample step: 1/(I dt) ≈ 877 steps
// per 0.01 of strain at S = 1000).
constexpr std::uint64_t kStepsPerIteration = 1000;

// Counters: particle-steps per CPU second, and CPU nanoseconds per particle-step (a count of
// 1e-9 per particle-step, as a rate, inverted).
void particle_steps(benchmark::State& state, int grains, std::uint64_t steps_per_iteration) {
  const double count = static_cast<double>(grains) * static_cast<double>(steps_per_iteration);
  state.counters["particle_steps_per_s"] = benchmark::Counter(count, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["ns_per_particle_step"] =
      benchmark::Counter(count * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// Neighbour-list rebuilds so far (read from the checkpoint, like sheared_system).
double rebuild_count(const Simulation& simulation) {
  const std::vector<std::byte> blob = simulation.checkpoint();
  checkpoint::Reader body(blob, checkpoint::Kind::full_state);
  checkpoint::KeyedReader keyed(body);
  System system;
  keyed("system", system);
  return static_cast<double>(system.pairs.rebuilds);
}

// ---- the whole step ------------------------------------------------------------------------
// range(0) = N, range(1) = 1000 μp, range(2) = Γ̇ measured (1) or not (0).
// Times kStepsPerIteration steps of the scene per iteration, with its steps per neighbour rebuild.
void time_whole_steps(benchmark::State& state, Simulation& simulation, int grains) {
  const double rebuilds_before = rebuild_count(simulation);
  for (auto _ : state) {
    const Progress p = simulation.advance(kStepsPerIteration);
    benchmark::DoNotOptimize(p.strain);
    if (simulation.done()) state.SkipWithError("the run ended during the benchmark");
  }
  const double steps = static_cast<double>(state.iterations() * kStepsPerIteration);
  state.counters["steps_per_rebuild"] = steps / std::max(1.0, rebuild_count(simulation) - rebuilds_before);
  particle_steps(state, grains, kStepsPerIteration);
}

void BM_ShearStep(benchmark::State& state) {
  const int grains = static_cast<int>(state.range(0));
  const double friction = static_cast<double>(state.range(1)) / 1000.0;
  Simulation simulation = sheared_simulation(grains, friction, state.range(2) != 0);
  time_whole_steps(state, simulation, grains);
}
BENCHMARK(BM_ShearStep)
    ->ArgNames({"N", "mu_p_x1000", "gamma_pdf"})
    ->Args({kSceneGrains, 400, 1})
    ->Args({kSceneGrains, 400, 0})
    ->Args({kSceneGrains, 0, 1})
    ->Args({kSceneGrains, 0, 0})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);

// The same in the steady flow (the record's phase: the step also keeps the energy ledger), from
// a cached checkpoint 1 strain into the record; what a run spends most of its steps on.
void BM_SteadyShearStep(benchmark::State& state) {
  const int grains = static_cast<int>(state.range(0));
  const double friction = static_cast<double>(state.range(1)) / 1000.0;
  Simulation simulation = steady_simulation(grains, friction, state.range(2) != 0);
  time_whole_steps(state, simulation, grains);
}
BENCHMARK(BM_SteadyShearStep)
    ->ArgNames({"N", "mu_p_x1000", "gamma_pdf"})
    ->Args({kSceneGrains, 400, 1})
    ->Args({kSceneGrains, 400, 0})
    ->Args({500, 400, 1})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);

// Scaling with N at fixed H = 50 d (W grows with N); Γ̇ off so that only the dynamics scale.
BENCHMARK(BM_ShearStep)
    ->Name("BM_ShearStepScaling")
    ->ArgNames({"N", "mu_p_x1000", "gamma_pdf"})
    ->Args({500, 400, 0})
    ->Args({1000, 400, 0})
    ->Args({2000, 400, 0})
    ->Args({4000, 400, 0})
    ->Args({8000, 400, 0})
    ->Args({20000, 400, 0})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

// ---- stages of a step (on a copy of a sheared state) ---------------------------------------
double friction_of(const benchmark::State& state) { return static_cast<double>(state.range(1)) / 1000.0; }

template <bool Frictional>
void BM_Stage_HalfKick(benchmark::State& state) {
  System s = sheared_system(static_cast<int>(state.range(0)), friction_of(state));
  for (auto _ : state) {
    half_kick<Frictional>(s);
    benchmark::ClobberMemory();
  }
  particle_steps(state, s.grains(), 1);
}

void BM_Stage_Drift(benchmark::State& state) {
  System s = sheared_system(static_cast<int>(state.range(0)), friction_of(state));
  for (auto _ : state) {
    drift(s);
    benchmark::ClobberMemory();
  }
  particle_steps(state, s.grains(), 1);
}

void BM_Stage_SkinCheck(benchmark::State& state) {
  System s = sheared_system(static_cast<int>(state.range(0)), friction_of(state));
  for (auto _ : state) benchmark::DoNotOptimize(moved_beyond_skin(s));
  particle_steps(state, s.grains(), 1);
}

void BM_Stage_Rebuild(benchmark::State& state) {
  System s = sheared_system(static_cast<int>(state.range(0)), friction_of(state));
  CellGrid grid;
  for (auto _ : state) {
    rebuild_pairs(s, grid);
    benchmark::ClobberMemory();
  }
  state.counters["pairs_per_grain"] = static_cast<double>(s.pairs.i.size()) / s.grains();
  particle_steps(state, s.grains(), 1);
}

// range(2) = 1: the kernel compiled for this friction; range(2) = 0 on a μp > 0 state: the
// μp = 0 kernel on the same geometry, which isolates what the frictionless kernel saves.
template <bool Frictional>
void BM_Stage_ContactForces(benchmark::State& state) {
  System s = sheared_system(static_cast<int>(state.range(0)), friction_of(state));
  for (auto _ : state) benchmark::DoNotOptimize(contact_forces<Frictional>(s));
  std::size_t touching = 0;
  contact_forces<Frictional>(s, [&](const ContactRecord&) { ++touching; });
  state.counters["contacts_per_grain"] = static_cast<double>(touching) / s.grains();
  particle_steps(state, s.grains(), 1);
}

// The contact stage at a sample step: the same kernel recording every contact for the
// measurements (what "measure only at sample steps" avoids on the other steps).
template <bool Frictional>
void BM_Stage_ContactForcesRecording(benchmark::State& state) {
  System s = sheared_system(static_cast<int>(state.range(0)), friction_of(state));
  std::vector<measure::Contact> contacts;
  const int grains = s.grains(), first_top = s.first_top();
  for (auto _ : state) {
    contacts.clear();
    benchmark::DoNotOptimize(contact_forces<Frictional>(s, [&](const ContactRecord& r) {
      const int j = r.j < grains ? r.j : (r.j < first_top ? measure::kBottomWall : measure::kTopWall);
      contacts.push_back({r.i, j, r.nx, r.ny, r.dx, r.dy, r.fn, r.ft, r.overlap, r.sliding});
    }));
  }
  particle_steps(state, s.grains(), 1);
}

void BM_Stage_WallForces(benchmark::State& state) {
  System s = sheared_system(static_cast<int>(state.range(0)), friction_of(state));
  for (auto _ : state) {
    wall_forces(s);
    benchmark::ClobberMemory();
  }
  particle_steps(state, s.grains(), 1);
}

struct SampleInputs {
  System system;
  std::vector<measure::Contact> contacts;
  measure::GrainsView grains;
  measure::CellGeometry cell;
};

SampleInputs sample_inputs(int grains, double friction) {
  SampleInputs in{sheared_system(grains, friction), {}, {}, {}};
  System& s = in.system;
  const int first_top = s.first_top();
  auto record = [&](const ContactRecord& r) {
    const int j = r.j < grains ? r.j : (r.j < first_top ? measure::kBottomWall : measure::kTopWall);
    in.contacts.push_back({r.i, j, r.nx, r.ny, r.dx, r.dy, r.fn, r.ft, r.overlap, r.sliding});
  };
  if (friction > 0)
    contact_forces<true>(s, record);
  else
    contact_forces<false>(s, record);
  const Bodies& b = s.bodies;
  const auto n = static_cast<std::size_t>(s.grains());
  auto first = [n](const std::vector<double>& v) { return std::span<const double>(v.data(), n); };
  in.grains = {first(b.x), first(b.y), first(b.vx), first(b.vy), first(b.omega), first(b.radius), first(b.mass)};
  in.cell = {s.constants.width, s.bottom.y, s.top.y, s.bottom.y + 5.0, s.top.y - 5.0, s.top.vx};
  return in;
}

// What engine/run/sampler.cpp measures at a sample step, but Γ̇, the bulk's Maxwell counts and
// the half-bulk rates (same calls, same order).
void BM_Stage_MeasureSample(benchmark::State& state) {
  const double friction = friction_of(state);
  const SampleInputs in = sample_inputs(static_cast<int>(state.range(0)), friction);
  const bool frictional = friction > 0;
  for (auto _ : state) {
    const measure::VelocityProfile profile = measure::velocity_profile(in.grains, in.cell, 1.0);
    benchmark::DoNotOptimize(measure::bulk_shear_rate(profile, in.cell));
    benchmark::DoNotOptimize(measure::fluctuating_kinetic_energy(in.grains, profile));
    benchmark::DoNotOptimize(measure::bulk_friction(measure::bulk_stress(in.grains, in.contacts, in.cell, profile)));
    const measure::ContactCounts counts = measure::count_contacts(in.system.grains(), in.contacts, frictional);
    benchmark::DoNotOptimize(measure::distance_to_isostaticity(counts, frictional));
    benchmark::DoNotOptimize(measure::bulk_packing_fraction(in.grains, in.cell));
    benchmark::DoNotOptimize(measure::elastic_energy_per_grain(in.contacts, in.system.grains(), in.system.constants.kn,
                                                              in.system.constants.kt));
    benchmark::DoNotOptimize(measure::wall_slip(profile, in.cell));
  }
  particle_steps(state, in.system.grains(), 1);
}

// Γ̇ at a sample step: neighbours within the coarse-graining cutoff, then the paper's ratio.
void BM_Stage_LocalShearRate(benchmark::State& state) {
  const SampleInputs in = sample_inputs(static_cast<int>(state.range(0)), friction_of(state));
  CellGrid grid;
  std::vector<measure::NeighbourPair> neighbours;
  std::vector<double> rates;
  measure::GammaAccumulator gamma;
  for (auto _ : state) {
    pairs_within(in.system, measure::coarse_graining_cutoff(1.0), grid, neighbours);
    measure::local_shear_rates(in.grains, neighbours, 1.0, rates);
    measure::accumulate(gamma, rates, kInertialNumber);
  }
  particle_steps(state, in.system.grains(), 1);
}

// Spatial order: the contact kernel on the same state with the free grains in the engine's own
// cell order (engine/neighbour/spatial_order.hpp, applied at every list rebuild) against a
// random order (what shear makes of any fixed numbering after a few strain units).
void BM_Order_ContactForces(benchmark::State& state) {
  System s = sheared_system(static_cast<int>(state.range(0)), kFriction);
  const int n = s.grains();
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  CellGrid grid;
  if (state.range(2) == 0) {
    Random random(7);
    for (int k = n - 1; k > 0; --k) std::swap(order[k], order[random.next() % static_cast<std::uint64_t>(k + 1)]);
  } else {
    sort_grains_by_cell(s, grid);
  }
  System permuted = s;
  for (auto field : {&Bodies::x, &Bodies::y, &Bodies::vx, &Bodies::vy, &Bodies::omega, &Bodies::fx, &Bodies::fy,
                     &Bodies::torque, &Bodies::radius, &Bodies::mass, &Bodies::inverse_mass, &Bodies::inverse_inertia})
    for (int k = 0; k < n; ++k) (permuted.bodies.*field)[k] = (s.bodies.*field)[order[k]];
  permuted.pairs = PairList{};
  rebuild_pairs(permuted, grid);
  for (auto _ : state) benchmark::DoNotOptimize(contact_forces<true>(permuted));
  particle_steps(state, n, 1);
}

#define STAGE_ARGS                                             \
  ArgNames({"N", "mu_p_x1000"})->Args({kSceneGrains, 400})->Args({kSceneGrains, 0}) \
      ->Unit(benchmark::kMicrosecond)->MinTime(1.0)

BENCHMARK(BM_Stage_HalfKick<true>)->ArgNames({"N", "mu_p_x1000"})->Args({kSceneGrains, 400})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Stage_HalfKick<false>)->ArgNames({"N", "mu_p_x1000"})->Args({kSceneGrains, 0})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Stage_Drift)->STAGE_ARGS;
BENCHMARK(BM_Stage_SkinCheck)->STAGE_ARGS;
BENCHMARK(BM_Stage_Rebuild)->STAGE_ARGS;
BENCHMARK(BM_Stage_ContactForces<true>)->ArgNames({"N", "mu_p_x1000"})->Args({kSceneGrains, 400})->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK(BM_Stage_ContactForces<false>)->STAGE_ARGS;
BENCHMARK(BM_Stage_ContactForcesRecording<true>)->ArgNames({"N", "mu_p_x1000"})->Args({kSceneGrains, 400})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Stage_ContactForcesRecording<false>)->ArgNames({"N", "mu_p_x1000"})->Args({kSceneGrains, 0})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Stage_WallForces)->STAGE_ARGS;
BENCHMARK(BM_Stage_MeasureSample)->STAGE_ARGS;
BENCHMARK(BM_Stage_LocalShearRate)->STAGE_ARGS;
BENCHMARK(BM_Order_ContactForces)
    ->ArgNames({"N", "mu_p_x1000", "sorted"})
    ->Args({kSceneGrains, 400, 1})
    ->Args({kSceneGrains, 400, 0})
    ->Args({20000, 400, 1})
    ->Args({20000, 400, 0})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
