#pragma once
// What a run costs before it runs, for the scheduler's order, the ETA and the examples'
// core-hour comments. The work is N × strain × steps per unit strain, with
//   steps per unit strain = 1 / (I dt),  dt = dt_fraction · t_c(lightest pair)   (docs/design.md §2),
// so it grows as sqrt(S)/I (notes/dem-methods.md, "Cost").
#include "engine/parameters.hpp"

namespace granular::sweeps {

// Contact time of the lightest grain pair, t_c = π / sqrt(k_n/m_r − (γ_n/2m_r)²), in sqrt(m/P).
double lightest_pair_contact_time(const engine::RunParameters& run);
double steps_per_strain(const engine::RunParameters& run);

struct CostEstimate {
  double low = 0;   // particle-steps if the run converges as early as allowed
  double high = 0;  // particle-steps if it runs to max_strain
};
// Preparation is not counted: it is shared through the packing cache and small at moderate N.
CostEstimate estimated_cost(const engine::RunParameters& run);

}  // namespace granular::sweeps
