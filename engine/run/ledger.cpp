#include "engine/run/ledger.hpp"

#include <algorithm>

namespace granular::engine::run {

void RecordLedger::begin(double energy) {
  energy_now = energy;
  wall_work = non_stored_work_sum = speed_change_work = 0;
  top_fy_sum = 0;
  steps = 0;
  marks = {current()};
}

void RecordLedger::mark(double energy) {
  energy_now = energy;
  marks.push_back(current());
}

LedgerMark RecordLedger::current() const {
  return {wall_work, non_stored_work_sum, speed_change_work, energy_now, top_fy_sum, static_cast<double>(steps)};
}

std::optional<SteadyBalance> steady_balance(const RecordLedger& ledger, std::size_t steady_first, double load) {
  if (ledger.marks.empty()) return std::nullopt;
  // The steady part's sums: from the mark before its first sample to the last one.
  const LedgerMark& from = ledger.marks[std::min<std::size_t>(steady_first, ledger.marks.size() - 1)];
  const LedgerMark& to = ledger.marks.back();
  if (!(to.steps > from.steps)) return std::nullopt;
  SteadyBalance balance;
  balance.wall_pressure_ratio = (to.top_fy_sum - from.top_fy_sum) / (to.steps - from.steps) / load;
  // (W_walls − D_dashpot − D_friction − ΔE_stored)/W_walls over the window, where
  // D_dashpot + D_friction = D_non-stored − ΔE_t (friction's work, less what went into the
  // tangential springs) and ΔE_stored = ΔE_k + ΔE_n + ΔE_t: ΔE_t cancels.
  const double walls = to.wall_work - from.wall_work;
  const double stored_change = to.energy - from.energy;
  balance.energy_balance_residual = (walls + (to.speed_change_work - from.speed_change_work) -
                                     (to.non_stored_work - from.non_stored_work) - stored_change) /
                                    walls;
  return balance;
}

}  // namespace granular::engine::run
