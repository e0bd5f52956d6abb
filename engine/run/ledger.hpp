#pragma once
// The record's energy ledger: the walls' work, the dissipation, the rate hold's work and the
// stored energy, and the top wall's load, summed over the recorded steps and marked after every
// sample, so that the steady part's energy balance and wall load are the differences between two
// marks, whatever start the truncation picks.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "engine/dynamics/energy_ledger.hpp"
#include "engine/system.hpp"

namespace granular::engine::run {

// The energy ledger's running sums after a sample (and at the start of the record): the window
// from sample t0 on takes the differences from mark t0 to the last one, so the energy balance
// and the wall load are those of the steady part whatever start the truncation picks.
struct LedgerMark {
  double wall_work = 0, non_stored_work = 0, speed_change_work = 0;
  double energy = 0;       // kinetic plus normal springs' energy at the mark
  double top_fy_sum = 0;   // Σ F_y of the top wall over the recorded steps
  double steps = 0;        // recorded steps
};
template <class A>
void serialize_value(A& a, LedgerMark& m) {
  a(m.wall_work); a(m.non_stored_work); a(m.speed_change_work); a(m.energy); a(m.top_fy_sum); a(m.steps);
}

// The record's running sums: wall load and the energy balance (marked after every sample in
// `marks`). The energies are kinetic plus the normal springs' (the tangential springs' energy
// cancels out of the balance: see steady_balance).
struct RecordLedger {
  double top_fy_sum = 0;
  std::uint64_t steps = 0;
  double wall_work = 0, non_stored_work_sum = 0;
  // Kinetic energy the changes of V while recording (the rate hold) gave the free grains: an
  // external work like the walls' (see rescale_wall_speed).
  double speed_change_work = 0;
  double energy_now = 0;
  std::vector<LedgerMark> marks;

  // The record starts with this energy and its first mark.
  void begin(double energy);
  // The dashpots' and friction's work D = power × dt in a recorded step, which its pair loop
  // accounted for and its second half kick evaluated at the full-step velocities (the step's
  // totals; see energy_ledger.hpp); one fused multiply-add, as engine 11 summed it. Summed apart
  // from add_wall_step: in one function GCC pairs the two sums into one vector operation without
  // the fused multiply-add of wall_work, whose last bit then differs from engine 11's.
  void add_non_stored_work(double power, double dt) { non_stored_work_sum += power * dt; }
  // The top wall's load and work in a recorded step.
  void add_wall_step(const System& system) {
    top_fy_sum += system.top.force_y;
    ++steps;
    // Work of the top wall on the grains, at its full-step velocity (see energy_ledger.hpp).
    wall_work -= (system.top.force_x * system.top.vx + system.top.force_y * system.top.vy) * system.constants.dt;
  }
  // The mark after a sample, the energy then.
  void mark(double energy);
  LedgerMark current() const;
};
template <class A>
void serialize_value(A& a, RecordLedger& l) {
  a(l.top_fy_sum); a(l.steps); a(l.wall_work); a(l.non_stored_work_sum); a(l.speed_change_work); a(l.energy_now);
  a(l.marks);
}

// The steady part's wall load and energy balance, from the mark before its first sample to the
// last one (nullopt when no step was recorded in it).
struct SteadyBalance {
  double wall_pressure_ratio = 0;        // <P_wall>/P
  double energy_balance_residual = 0;    // (W_walls + W_hold − D − ΔE)/W_walls
};
std::optional<SteadyBalance> steady_balance(const RecordLedger& ledger, std::size_t steady_first, double load);

}  // namespace granular::engine::run
