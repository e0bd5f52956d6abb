#pragma once
// The sweep file's "refine" section (issue 25; docs/design.md, "Sweep file"): the budget, the
// targets and the bounds of an adaptive campaign, read and checked like the rest of the file,
// each broken rule a SweepError at its JSON pointer. A part of the parser (sweep_file.cpp).
#include <nlohmann/json.hpp>

#include "sched/refine_spec.hpp"

namespace granular::sweeps::detail {

//   "refine": {"budget_core_hours": 2,
//              "targets": [{"line": "isostatic", "precision": 0.1}, {"fit": "mu_c", "error":
//              0.003}], "bounds": {"I": [1e-4, 0.3], "S": [20, 2000]}}
// budget > 0; at least one target, each a known line with precision > 0 or a known fit with
// error > 0, no target twice; bounds.I required, lo < hi, both within the parameter table's
// range of I (bounds.S likewise, optional: S values may be added within it); "max_S_ratio" > 1
// (needs bounds.S), "warm_start" (a boolean, default false) and "max_strain" (>= 0: how far a
// noisy run may be taken on; absent: -1 here, 4 × the sweep's max_strain once parse_sweep knows
// it), all optional.
sched::RefineSpec read_refine(const nlohmann::json& given);

}  // namespace granular::sweeps::detail
