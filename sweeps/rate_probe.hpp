#pragma once
// The rate probe of the cost model: a short, deterministic shear of a small cell per contact
// kernel and per end of the stiffness range, through the engine's public API (engine::Simulation),
// timed by the thread's CPU clock (a loaded machine still measures one core's work) and by the
// wall clock (their ratio says how loaded the core was). `granular plan --db` runs it once per
// machine and engine version and keeps it in the store (store::Store::record_rate_probe); the
// arithmetic that turns it into rates is sweeps/cost_calibration.hpp.
#include <vector>

#include "engine/parameters.hpp"
#include "store/store.hpp"

namespace granular::sweeps {

// The scenes: N 500, H 25 (the validation campaign's cell), I 0.01, μp 0 and 0.4, S 1000 and 50,
// each for this many shear particle-steps after its preparation (about 1 s of a core each), or
// for this much of the thread's CPU time if that comes first: on a slow build (a sanitizer's,
// 20-30x slower) the probe stays a probe, and a rate needs only enough steps to be steady.
inline constexpr double kProbeParticleSteps = 5.0e7;
inline constexpr double kProbeCpuSeconds = 1.5;
std::vector<engine::RunParameters> rate_probe_scenes();

// This host, its CPU ("model name" of /proc/cpuinfo, "" if unreadable) and this engine.
store::MachineIdentity this_machine();

// Runs every scene on the calling thread: `particle_steps` of shear each, or `cpu_seconds` of
// them, whichever ends first (checked between chunks of a fiftieth of the steps), timed.
std::vector<store::RateMeasurement> run_rate_probe(double particle_steps = kProbeParticleSteps,
                                                   double cpu_seconds = kProbeCpuSeconds);

}  // namespace granular::sweeps
