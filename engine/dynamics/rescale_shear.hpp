#pragma once
// A sheared state carried to another shear rate: the warm start along I (README, "Warm start").
#include "engine/system.hpp"

namespace granular::engine {

// Multiplies the flow by `factor` = I_new / I_old: the top wall's speed V (its vertical velocity
// too), every free grain's affine velocity u(y) = V (y − y_bottom)/H and its fluctuation about
// it, and every spin. Positions, contacts and springs are kept. In the rigid limit a flow at
// I_new is the flow at I_old with time rescaled by 1/factor, so every velocity scales alike; the
// soft part of the contacts relaxes during the transient that follows.
void rescale_shear(System& system, double factor);

}  // namespace granular::engine
