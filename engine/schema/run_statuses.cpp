// The run status table (engine/schema/run_statuses.hpp).
#include "engine/schema/run_statuses.hpp"

#include <array>
#include <cstddef>

namespace granular::engine::schema {
namespace {

using enum RunState;
constexpr std::optional<RunStatus> kStoreOnly = std::nullopt;

// state, name, meaning, engine outcome, terminal, finished, measured, failure, counted as, kind.
constexpr std::array kRows = {
    RunStatusRow{pending, "pending",
                 "waiting for a worker: new, interrupted (it continues from its checkpoint) or reopened", kStoreOnly,
                 false, false, false, false, pending, "waiting"},
    RunStatusRow{running, "running", "a worker holds its lease and integrates it", RunStatus::running, false, false,
                 false, false, running, "working"},
    RunStatusRow{converged, "converged",
                 "measured until every stopping statistic was within rel_tol (with sign_stop: or its sign settled)",
                 RunStatus::converged, true, true, true, false, converged, "within_tolerance"},
    RunStatusRow{unconverged, "unconverged",
                 "reached max_strain before rel_tol: its block-averaging errors are honest, only larger",
                 RunStatus::unconverged, true, true, true, false, unconverged, "short_of_tolerance"},
    RunStatusRow{unstable, "unstable",
                 "the integration broke down (NaN or inf, a grain through a wall, the wall running away)",
                 RunStatus::unstable, true, true, false, true, failed, "failure"},
    // Physics, not a failure: the same run crosses the bound again, so retry_failed leaves it.
    RunStatusRow{overlap_bound, "overlap_bound",
                 "a contact went past the linear law's validity bound overlap_limit: the statistics measured "
                 "before are kept",
                 RunStatus::overlap_bound, true, true, true, false, overlap_bound, "at_bound"},
    RunStatusRow{failed, "failed",
                 "an error outside the physics ended it (bad parameters, a damaged checkpoint: its message says)",
                 kStoreOnly, true, true, false, true, failed, "failure"},
    RunStatusRow{cancelled, "cancelled", "no active campaign wants it: it does not run until one does", kStoreOnly,
                 true, false, false, false, cancelled, "withdrawn"},
};

constexpr bool rows_in_enum_order() {
  for (std::size_t k = 0; k < kRows.size(); ++k)
    if (static_cast<std::size_t>(kRows[k].state) != k) return false;
  return true;
}
static_assert(rows_in_enum_order(), "run_status(state) indexes the table by RunState");

}  // namespace

std::span<const RunStatusRow> run_statuses() { return kRows; }

const RunStatusRow& run_status(RunState state) { return kRows[static_cast<std::size_t>(state)]; }

const RunStatusRow* find_run_status(RunStatus status) {
  for (const RunStatusRow& row : kRows)
    if (row.engine == status) return &row;
  return nullptr;
}

const RunStatusRow* find_run_status(std::string_view name) {
  for (const RunStatusRow& row : kRows)
    if (name == row.name) return &row;
  return nullptr;
}

}  // namespace granular::engine::schema
