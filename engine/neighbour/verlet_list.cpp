#include "engine/neighbour/verlet_list.hpp"

#include <algorithm>
#include <numeric>

#include "engine/contact/restitution.hpp"

namespace granular::engine {

bool moved_beyond_skin(const System& s) {
  const double limit2 = 0.25 * s.constants.skin * s.constants.skin;
  const auto& b = s.bodies;
  const double width = s.constants.width;
  for (int i = 0; i < s.grains(); ++i) {
    const double dx = nearest_image(b.x[i] - s.pairs.x_at_build[i], width);
    const double dy = b.y[i] - s.pairs.y_at_build[i];
    if (dx * dx + dy * dy > limit2) return true;
  }
  const double wall_dx = s.top.x_shift - s.pairs.top_shift_at_build;
  const double wall_dy = s.top.y - s.pairs.top_y_at_build;
  return wall_dx * wall_dx + wall_dy * wall_dy > limit2;
}

void rebuild_pairs(System& s, CellGrid& grid) {
  const auto& b = s.bodies;
  const int bodies = s.body_count();
  const double width = s.constants.width, skin = s.constants.skin;
  const double cutoff = 2.0 * s.constants.max_radius + skin;
  grid.build(b.x, b.y, bodies, width, s.bottom.y - cutoff, s.top.y + cutoff, cutoff);

  PairList next;
  next.rebuilds = s.pairs.rebuilds + 1;
  next.i.reserve(s.pairs.i.size() + 16);
  next.j.reserve(s.pairs.i.size() + 16);
  std::vector<int> cells;
  std::vector<std::int32_t> partners;
  for (int i = 0; i < s.grains(); ++i) {
    partners.clear();
    grid.neighbour_cells(i, cells);
    for (int cell : cells) {
      for (std::int32_t j : grid.bodies_in(cell)) {
        if (j <= i) continue;
        const double dx = nearest_image(b.x[j] - b.x[i], width);
        const double dy = b.y[j] - b.y[i];
        const double reach = b.radius[i] + b.radius[j] + skin;
        if (dx * dx + dy * dy < reach * reach) partners.push_back(j);
      }
    }
    std::sort(partners.begin(), partners.end());
    for (std::int32_t j : partners) {
      next.i.push_back(i);
      next.j.push_back(j);
    }
  }

  // γ_n per pair from its reduced mass, so that every pair has the same restitution.
  const std::size_t count = next.i.size();
  next.damping.resize(count);
  next.spring.assign(count, 0.0);
  for (std::size_t k = 0; k < count; ++k) {
    const double m_r = contact::reduced_mass(b.inverse_mass[next.i[k]], b.inverse_mass[next.j[k]]);
    next.damping[k] = contact::normal_damping(m_r, s.constants.kn, s.constants.zeta);
  }

  // Both lists are sorted by (i, j): one merge carries the springs over.
  const auto& old = s.pairs;
  std::size_t o = 0;
  for (std::size_t k = 0; k < count && o < old.i.size(); ++k) {
    while (o < old.i.size() && (old.i[o] < next.i[k] || (old.i[o] == next.i[k] && old.j[o] < next.j[k])))
      ++o;
    if (o < old.i.size() && old.i[o] == next.i[k] && old.j[o] == next.j[k]) next.spring[k] = old.spring[o];
  }

  next.x_at_build.assign(b.x.begin(), b.x.begin() + s.grains());
  next.y_at_build.assign(b.y.begin(), b.y.begin() + s.grains());
  next.top_shift_at_build = s.top.x_shift;
  next.top_y_at_build = s.top.y;
  s.pairs = std::move(next);
}

}  // namespace granular::engine
