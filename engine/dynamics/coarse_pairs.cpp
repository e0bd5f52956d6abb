#include "engine/dynamics/coarse_pairs.hpp"

namespace granular::engine {

void pairs_within(const System& s, double cutoff, CellGrid& grid, std::vector<measure::NeighbourPair>& out) {
  const Bodies& b = s.bodies;
  const double width = s.constants.width;
  grid.build(b.x, b.y, s.grains(), width, s.bottom.y, s.top.y, cutoff);
  out.clear();
  std::vector<int> cells;
  const double cutoff2 = cutoff * cutoff;
  for (int i = 0; i < s.grains(); ++i) {
    grid.neighbour_cells(i, cells);
    for (int cell : cells) {
      for (int j : grid.bodies_in(cell)) {
        if (j <= i) continue;
        const double dx = nearest_image(b.x[j] - b.x[i], width), dy = b.y[j] - b.y[i];
        if (dx * dx + dy * dy < cutoff2) out.push_back({i, j, dx, dy});
      }
    }
  }
}

}  // namespace granular::engine
