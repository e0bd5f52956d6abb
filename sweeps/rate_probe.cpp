#include "sweeps/rate_probe.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <string>

#include "engine/simulation.hpp"
#include "engine/version.hpp"
#include "sweeps/thread_cpu_time.hpp"

namespace granular::sweeps {
namespace {

double wall_seconds_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string cpu_model() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const auto start = line.find_first_not_of(" \t", colon + 1);
    return start == std::string::npos ? "" : line.substr(start);
  }
  return "";
}

store::RateMeasurement measure(const engine::RunParameters& scene, double particle_steps, double cpu_seconds) {
  engine::Simulation simulation(scene);
  // Preparation is not timed: the rate is the shear phase's, as the model charges it.
  while (!simulation.done() && simulation.progress().phase == engine::Phase::preparing) simulation.advance(5000);
  const auto steps = static_cast<std::uint64_t>(std::ceil(particle_steps / scene.system.grains));
  const std::uint64_t chunk = std::max<std::uint64_t>(1, steps / 50);
  const std::uint64_t before = simulation.progress().steps;
  const double cpu_start = thread_cpu_seconds(), wall_start = wall_seconds_now();
  engine::Progress after = simulation.progress();
  while (!simulation.done() && after.steps - before < steps && thread_cpu_seconds() - cpu_start < cpu_seconds)
    after = simulation.advance(std::min(chunk, steps - (after.steps - before)));
  const double cpu = thread_cpu_seconds() - cpu_start, wall = wall_seconds_now() - wall_start;
  store::RateMeasurement m;
  m.mu_p = scene.point.friction;
  m.S = scene.point.stiffness;
  m.I = scene.point.inertial_number;
  m.grains = scene.system.grains;
  m.particle_steps = static_cast<double>(scene.system.grains) * static_cast<double>(after.steps - before);
  m.cpu_seconds = cpu;
  m.wall_seconds = wall;
  return m;
}

}  // namespace

std::vector<engine::RunParameters> rate_probe_scenes() {
  std::vector<engine::RunParameters> scenes;
  for (double friction : {0.0, 0.4})
    for (double stiffness : {1000.0, 50.0}) {
      engine::RunParameters scene;
      scene.point = {stiffness, 0.01, friction};
      scene.system.grains = 500;
      scene.system.height = 25;
      // Never stops within the probe: no tolerance, a strain far beyond its steps.
      scene.convergence.rel_tol = 0;
      scene.convergence.max_strain = 1000;
      scenes.push_back(scene);
    }
  return scenes;
}

store::MachineIdentity this_machine() {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  return store::MachineIdentity{host, cpu_model(), engine::kEngineVersion};
}

std::vector<store::RateMeasurement> run_rate_probe(double particle_steps, double cpu_seconds) {
  std::vector<store::RateMeasurement> measurements;
  for (const auto& scene : rate_probe_scenes()) measurements.push_back(measure(scene, particle_steps, cpu_seconds));
  return measurements;
}

}  // namespace granular::sweeps
