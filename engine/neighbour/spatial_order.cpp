#include "engine/neighbour/spatial_order.hpp"

#include <algorithm>
#include <numeric>

namespace granular::engine {
namespace {

// v[new] = v[order[new]] for the first order.size() entries.
void permute(std::vector<double>& v, const std::vector<std::int32_t>& order, std::vector<double>& scratch) {
  scratch.assign(v.begin(), v.end());
  for (std::size_t k = 0; k < order.size(); ++k) v[k] = scratch[static_cast<std::size_t>(order[k])];
}

}  // namespace

void sort_grains_by_cell(System& s, CellGrid& grid) {
  Bodies& b = s.bodies;
  const int grains = s.grains();
  const double cutoff = 2.0 * s.constants.max_radius + s.constants.skin;
  grid.build(b.x, b.y, s.body_count(), s.constants.width, s.bottom.y - cutoff, s.top.y + cutoff, cutoff);

  // order[new] = old, cells in grid order, bodies within a cell by old index (deterministic).
  std::vector<std::int32_t> order;
  order.reserve(static_cast<std::size_t>(grains));
  for (int cell = 0; cell < grid.cell_count(); ++cell)
    for (std::int32_t body : grid.bodies_in(cell))
      if (body < grains) order.push_back(body);
  std::vector<std::int32_t> new_index(static_cast<std::size_t>(s.body_count()));
  std::iota(new_index.begin(), new_index.end(), 0);
  for (std::size_t k = 0; k < order.size(); ++k) new_index[static_cast<std::size_t>(order[k])] = static_cast<std::int32_t>(k);

  std::vector<double> scratch;
  for (auto* v : {&b.x, &b.y, &b.vx, &b.vy, &b.omega, &b.fx, &b.fy, &b.torque, &b.radius, &b.mass, &b.inverse_mass,
                  &b.inverse_inertia})
    permute(*v, order, scratch);
  // A grain's displacement since the last sample follows it to its new number.
  if (!b.x_travel.empty()) permute(b.x_travel, order, scratch);

  // The springs of touching pairs, under the new numbers and again sorted by (i, j), for
  // rebuild_pairs to carry over. Swapping a pair's ends leaves ξ as it is: n and t flip, and
  // v_t = (v_j − v_i)·t − (a_i ω_i + a_j ω_j) is symmetric in i and j.
  struct Carried {
    std::int32_t i, j;
    double spring;
  };
  std::vector<Carried> carried;
  PairList& pairs = s.pairs;
  for (std::size_t k = 0; k < pairs.i.size(); ++k) {
    if (pairs.spring[k] == 0.0) continue;
    std::int32_t i = new_index[static_cast<std::size_t>(pairs.i[k])], j = new_index[static_cast<std::size_t>(pairs.j[k])];
    if (i > j) std::swap(i, j);
    carried.push_back({i, j, pairs.spring[k]});
  }
  std::sort(carried.begin(), carried.end(),
            [](const Carried& a, const Carried& c) { return a.i != c.i ? a.i < c.i : a.j < c.j; });
  pairs.i.resize(carried.size());
  pairs.j.resize(carried.size());
  pairs.spring.resize(carried.size());
  pairs.damping.resize(carried.size());
  for (std::size_t k = 0; k < carried.size(); ++k) {
    pairs.i[k] = carried[k].i;
    pairs.j[k] = carried[k].j;
    pairs.spring[k] = carried[k].spring;
  }
}

}  // namespace granular::engine
