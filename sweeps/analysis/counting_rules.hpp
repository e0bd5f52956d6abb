#pragma once
// The Maxwell counts the δZ fits are made for (each key is defined in
// engine/schema/statistic_fields.cpp), and the one the fits of Fig. 4, the isostatic line of
// Fig. 5 and the dashboard use. Why that one: docs/results/counting.md, "The rule".
#include <array>
#include <cstddef>

#include "sweeps/analysis/run_point.hpp"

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

// The index in kCountingRules of the count the fits use.
inline constexpr std::size_t kFitCount = 0;

inline const CountingRule& fit_count() { return kCountingRules[kFitCount]; }

}  // namespace granular::analysis
