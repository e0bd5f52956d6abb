#pragma once
// The per-run statistics docs/design.md §3 names (every one a number), shared by the tests of the
// JSON mapping (tests/server/results_json_test.cpp) and of `granular simulate --json` end to end.
#include <array>

namespace granular::testing {

inline constexpr std::array<const char*, 27> kDesignNumericKeys = {
    "S",  "I_target", "I",   "mu_p", "strain", "steps",  "mu",     "mu_err", "mu_top",       "mu_bot",
    "mu_bulk", "phi", "phi_err", "Z", "Z_nr", "zeta", "dZ", "dEk", "Ep", "dEp", "H", "dH", "dEg", "dGamma",
    "slip", "wall_seconds", "particle_steps_per_second"};

}  // namespace granular::testing
