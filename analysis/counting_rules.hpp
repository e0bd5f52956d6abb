#pragma once
// The Maxwell counts the δZ fits are made for (each key is defined in
// engine/schema/statistic_fields.cpp), and the one the fits of Fig. 4, the isostatic line of
// Fig. 5 and the dashboard use. Why that one: docs/results/counting.md, "The rule".
#include <array>
#include <cstddef>

#include "analysis/run_point.hpp"

namespace granular::analysis {

struct CountingRule {
  const char* key;  // the run statistic's key
  engine::Estimate RunPoint::*value;
  const char* meaning;  // which grains and contacts it counts, for the figures
};

inline const std::array<CountingRule, 3> kCountingRules{{
    {"dZ", &RunPoint::dZ,
     "every free grain, rattlers and wall layers included; a grain-wall contact counts once"},
    {"dZ_bulk", &RunPoint::dZ_bulk,
     "the bulk grains (wall layers excluded), rattlers included; Z and zeta over the same grains"},
    {"dZ_backbone", &RunPoint::dZ_backbone,
     "the bulk grains left by iterative rattler removal; Z and zeta over the same grains"},
}};

// The index in kCountingRules of the count the fits use: dZ_bulk. On the engine-9 validation
// campaign (S 20 … 1000, both μp) it is the one count whose −δZ0 ∝ S^p has p within 2σ of the
// paper's −1/2 for both μp (−0.482 ± 0.010, −0.484 ± 0.026; all-grain dZ −0.556 ± 0.013 and
// −0.507 ± 0.031; backbone −0.476 ± 0.009 and −0.337 ± 0.040), with δZ0 < 0 at every S.
inline constexpr std::size_t kFitCount = 1;

inline const CountingRule& fit_count() { return kCountingRules[kFitCount]; }

}  // namespace granular::analysis
