#pragma once
// Prepared packings for the benchmarks, cached on disk in $GRANULAR_BENCH_CACHE (default
// ./bench_packings): N <= 4000 are prepared by the engine itself; larger multiples of 2000 are
// the N = 2000 packing tiled side by side along x (the cell is periodic in x, so the copies join
// seamlessly), which keeps the set-up minutes, not hours, on a shared machine. Also the sheared
// runs and states the benchmarks start from. Header-only: every bench/*.cpp is an executable.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "engine/checkpoint/archive.hpp"
#include "engine/checkpoint/system_fields.hpp"
#include "engine/neighbour/verlet_list.hpp"
#include "engine/run/preparation.hpp"
#include "engine/simulation.hpp"

namespace granular::bench {

using namespace granular::engine;

inline constexpr double kStiffness = 1000.0;
inline constexpr double kInertialNumber = 0.01;
inline constexpr double kFriction = 0.4;
inline constexpr int kSceneGrains = 2000;
// Shear strain run before timing, so that the stages see a sheared (not a resting) packing.
inline constexpr double kWarmUpStrain = 0.2;

inline RunParameters scene(int grains, double friction, bool gamma_pdf = true) {
  RunParameters p;
  p.point.stiffness = kStiffness;
  p.point.inertial_number = kInertialNumber;
  p.point.friction = friction;
  p.system.grains = grains;
  p.convergence.transient_strain = 0.1;
  p.convergence.min_strain = 1.0;
  p.convergence.max_strain = 1e4;  // never reached: benchmarks stop long before
  p.convergence.rel_tol = 0.0;     // never converged: the run never stops by itself
  p.measure.gamma_pdf = gamma_pdf;
  return p;
}

inline std::filesystem::path cache_directory() {
  const char* dir = std::getenv("GRANULAR_BENCH_CACHE");
  return dir ? std::filesystem::path(dir) : std::filesystem::path("bench_packings");
}

inline std::vector<std::byte> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(chars.size());
  std::transform(chars.begin(), chars.end(), bytes.begin(), [](char c) { return std::byte(c); });
  return bytes;
}

inline void write_file(const std::filesystem::path& path, const std::vector<std::byte>& bytes) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// The engine's own preparation (compression under P until at rest).
inline std::vector<std::byte> prepare_packing(const RunParameters& p) {
  Simulation simulation(p);
  while (simulation.progress().phase == Phase::preparing && !simulation.done()) simulation.advance(20000);
  return simulation.prepared_packing();
}

// `copies` copies of the packing side by side along x: bodies keep the order free | bottom |
// top, each group tile after tile; the top wall is one body of `copies` times the mass.
inline run::PreparedPacking tile(const run::PreparedPacking& base, int copies) {
  const System& s = base.system;
  const Constants& c = s.constants;
  run::PreparedPacking out = base;
  System& t = out.system;
  t.constants.grains = c.grains * copies;
  t.constants.bottom_grains = c.bottom_grains * copies;
  t.constants.top_grains = c.top_grains * copies;
  t.constants.width = c.width * copies;
  t.bodies.resize(static_cast<std::size_t>(t.body_count()));
  auto copy_group = [&](int first, int count, int first_tiled) {
    for (int k = 0; k < copies; ++k) {
      for (int b = 0; b < count; ++b) {
        const int from = first + b, to = first_tiled + k * count + b;
        for (auto field : {&Bodies::x, &Bodies::y, &Bodies::vx, &Bodies::vy, &Bodies::omega, &Bodies::fx,
                           &Bodies::fy, &Bodies::torque, &Bodies::radius, &Bodies::mass, &Bodies::inverse_mass,
                           &Bodies::inverse_inertia})
          (t.bodies.*field)[to] = (s.bodies.*field)[from];
        t.bodies.x[to] += k * c.width;
      }
    }
  };
  copy_group(0, c.grains, 0);
  copy_group(c.grains, c.bottom_grains, t.constants.grains);
  copy_group(s.first_top(), c.top_grains, t.first_top());
  t.top_wall_x0.clear();
  for (int k = 0; k < copies; ++k)
    for (double x0 : s.top_wall_x0) t.top_wall_x0.push_back(x0 + k * c.width);
  t.top.mass *= copies;
  t.top.force_x *= copies;
  t.top.force_y *= copies;
  t.bottom.force_x *= copies;
  t.bottom.force_y *= copies;
  CellGrid grid;
  t.pairs = PairList{};
  rebuild_pairs(t, grid);
  out.made_for.system.grains = t.constants.grains;
  return out;
}

// Packings by (N, μp), from the cache, the engine's preparation, or tiling N = 2000.
inline const std::vector<std::byte>& packing(int grains, double friction) {
  static std::map<std::pair<int, double>, std::vector<std::byte>> packings;
  auto key = std::make_pair(grains, friction);
  if (auto found = packings.find(key); found != packings.end()) return found->second;
  // (snprintf: GCC 12's -Wrestrict misfires on chained std::string operator+)
  char name[64];
  std::snprintf(name, sizeof name, "N%d_S1000_mu%g.packing", grains, friction);
  const std::filesystem::path file = cache_directory() / name;
  std::vector<std::byte> blob;
  if (std::filesystem::exists(file)) {
    blob = read_file(file);
  } else if (grains > 4000 && grains % kSceneGrains == 0) {
    blob = run::packing_blob(tile(run::read_packing(packing(kSceneGrains, friction)), grains / kSceneGrains));
    write_file(file, blob);
  } else {
    std::fprintf(stderr, "preparing N = %d, mu_p = %g (cached in %s)\n", grains, friction, file.c_str());
    blob = prepare_packing(scene(grains, friction));
    write_file(file, blob);
  }
  return packings.emplace(key, std::move(blob)).first->second;
}

// A run sheared past kWarmUpStrain from the prepared packing.
inline Simulation sheared_simulation(int grains, double friction, bool gamma_pdf = true) {
  Simulation simulation(scene(grains, friction, gamma_pdf), packing(grains, friction));
  while (simulation.progress().strain < kWarmUpStrain && !simulation.done()) simulation.advance(1000);
  return simulation;
}

// A run in its steady flow: sheared from the prepared packing until it measures (the record's
// phase, where the step also keeps the energy ledger), then kSteadyStrain more, the state cached
// on disk as a checkpoint (the warm-up is minutes under valgrind). The benchmarks that start
// from sheared_simulation time the braked transient instead, whose step skips the ledger.
inline constexpr double kSteadyStrain = 1.0;
inline Simulation steady_simulation(int grains, double friction, bool gamma_pdf = true) {
  char name[96];
  std::snprintf(name, sizeof name, "N%d_S1000_mu%g_gamma%d_steady.checkpoint", grains, friction,
                gamma_pdf ? 1 : 0);
  const std::filesystem::path file = cache_directory() / name;
  if (std::filesystem::exists(file)) return Simulation::restore(read_file(file));
  Simulation simulation(scene(grains, friction, gamma_pdf), packing(grains, friction));
  while (simulation.progress().phase != Phase::measuring && !simulation.done())
    simulation.advance(1000);
  const double measuring_from = simulation.progress().strain;
  while (simulation.progress().strain < measuring_from + kSteadyStrain && !simulation.done())
    simulation.advance(1000);
  write_file(file, simulation.checkpoint());
  return simulation;
}

// The dynamical state of a sheared run, for the stage benchmarks: the checkpoint's "system" entry
// (engine/run/state_fields.hpp); the rest is skipped.
inline System sheared_system(int grains, double friction) {
  static std::map<std::pair<int, double>, System> systems;
  auto key = std::make_pair(grains, friction);
  if (auto found = systems.find(key); found != systems.end()) return found->second;
  const std::vector<std::byte> blob = sheared_simulation(grains, friction).checkpoint();
  checkpoint::Reader body(blob, checkpoint::Kind::full_state);
  checkpoint::KeyedReader keyed(body);
  System system;
  if (!keyed("system", system) || system.grains() != grains) std::abort();  // the checkpoint changed: fix this reader
  return systems.emplace(key, std::move(system)).first->second;
}

}  // namespace granular::bench
