#pragma once
// Run identity: the same physical run (same parameters, seed and engine version) gets the same
// id everywhere, so that two campaigns sharing a point simulate it once.
#include <string>

#include "engine/parameters.hpp"

namespace granular::engine {

// One line of "key=value;" pairs in a fixed order, doubles in their shortest round-trip form,
// prefixed by kEngineVersion. It contains every parameter that can change a result EXCEPT
// convergence.max_strain: a run continued to a larger max_strain from its checkpoint is
// bit-identical to one started with that max_strain, so raising it (extend, or a second campaign
// asking for more strain) keeps the run's identity.
std::string canonical_text(const RunParameters& parameters);

// The same text over the fields the prepared packing depends on (the table's `preparation`
// column): two runs with the same preparation text can share one packing.
std::string preparation_text(const RunParameters& parameters);

// 16 lower-case hex digits: FNV-1a 64 of canonical_text(parameters).
std::string run_identity(const RunParameters& parameters);

// A warm-started run (Simulation::warm_start) depends on its starting state, so its identity is
// that of canonical_text(parameters) + "warm_start_from=<source id>;source_max_strain=<x>;": the
// source's id (which names the source's own source, down the line) and the max_strain the source
// ran to (an unconverged source's end state depends on it). The same id still gives the same bits.
std::string warm_start_identity(const RunParameters& parameters, const std::string& source_run_id,
                                double source_max_strain);

}  // namespace granular::engine
