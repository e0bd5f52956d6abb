#pragma once
// A prepared packing (Simulation::prepared_packing) is shared by every run whose preparation
// would have made the same bits. These are the parameters preparation reads, and the check that
// a packing was made with them.
#include <string>

#include "engine/parameters.hpp"

namespace granular::engine {

// kEngineVersion then "key=value;" of every parameter the preparation reads, in canonical_text's
// form: the cell (grains, height, polydispersity, seed), the contact law (S, μp, e, k_t/k_n), dt
// (dt_fraction with S and e) and the falling wall (wall_mass_ratio). Not I, bulk_margin, the
// convergence or the measurement: they act from the start of shear on. Equal texts, same packing.
std::string preparation_text(const RunParameters& parameters);

// Throws CheckpointError naming the first parameter that `made_for` prepares differently from
// `run`, with both values.
void check_same_preparation(const RunParameters& made_for, const RunParameters& run);

}  // namespace granular::engine
