#pragma once
// What a measurement sees of the system at a sample step: read-only views of the hot arrays,
// written by the dynamics (engine/simulation.cpp and friends), read by engine/measure/*.
// Keeping this the only interface lets the measurements stay pure functions.
#include <cstdint>
#include <span>
#include <vector>

namespace granular::engine::measure {

// Free grains only (wall grains are not in here), structure of arrays, index i in [0, N).
struct GrainsView {
  std::span<const double> x, y;       // centre; x wrapped into [0, width)
  std::span<const double> vx, vy;     // velocity
  std::span<const double> omega;      // angular velocity (all zero when μp = 0)
  std::span<const double> radius, mass;
};

// Where the walls and the bulk are. The bottom wall row's centre line is at y = y_bottom, the
// top wall's at y = y_top (H = y_top - y_bottom); the bulk is [bulk_low, bulk_high].
struct CellGeometry {
  double width = 0;
  double y_bottom = 0, y_top = 0;
  double bulk_low = 0, bulk_high = 0;
  double wall_velocity = 0;  // V of the top wall along x
};

// One force-carrying contact. `j` is a free grain, or kBottomWall / kTopWall for a wall grain.
inline constexpr int kBottomWall = -1;
inline constexpr int kTopWall = -2;
struct Contact {
  int i = 0, j = 0;
  double nx = 0, ny = 0;          // unit normal pointing from i to j
  double branch_x = 0, branch_y = 0;  // centre of j minus centre of i (periodic image taken)
  double fn = 0;                  // normal force magnitude, >= 0 (repulsive), acting on j along n
  double ft = 0;                  // tangential force on j along t = (-ny, nx)
  double overlap = 0;
  bool sliding = false;           // |ft| >= μp fn (1 - 1e-9); never true when μp = 0
};

// Pairs of free grains closer than a cutoff (for coarse graining), with the periodic
// displacement r_j - r_i already resolved.
struct NeighbourPair {
  int i = 0, j = 0;
  double dx = 0, dy = 0;
};

}  // namespace granular::engine::measure
