// The cell's wall rows: rough, closed, and tight enough that no free grain passes between two
// wall grains below the linear law's validity bound.
#include "engine/dynamics/cell_builder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/rng.hpp"

namespace granular::engine {
namespace {

struct WallGrain {
  double x, radius;
};

// The surface gaps of a periodic row, x-sorted: x_{k+1} − x_k − r_k − r_{k+1}, the last one
// across the periodic boundary.
std::vector<double> surface_gaps(std::vector<WallGrain> row, double width) {
  std::sort(row.begin(), row.end(),
            [](const WallGrain& a, const WallGrain& b) { return a.x < b.x; });
  std::vector<double> gaps;
  for (std::size_t k = 0; k < row.size(); ++k) {
    const WallGrain& a = row[k];
    const WallGrain& b = row[(k + 1) % row.size()];
    const double distance = k + 1 < row.size() ? b.x - a.x : b.x + width - a.x;
    gaps.push_back(distance - a.radius - b.radius);
  }
  return gaps;
}

std::vector<WallGrain> wall_row(const System& s, int first, int count) {
  std::vector<WallGrain> row;
  for (int body = first; body < first + count; ++body)
    row.push_back({s.bodies.x[body], s.bodies.radius[body]});
  return row;
}

// Squeezing a free grain of diameter d through a gap g takes an overlap (d − g)/2 with each of
// the two wall grains; with g ≤ d_min/2 that is at least d_min/4, half the smallest grain's
// radius: the default overlap_limit stops the run (overlap_bound) before a grain can leave.
TEST(WallRows, NoGapIsWiderThanHalfTheSmallestGrainAndEachRowClosesTheCell) {
  for (int grains : {40, 500, 2000}) {
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      RunParameters p;
      p.system.grains = grains;
      p.system.height = grains == 40 ? 6 : (grains == 500 ? 25 : 50);
      p.system.seed = seed;
      Random random(seed);
      const System s = build_cell(p, random);
      const double width = s.constants.width;
      const double widest = 0.5 * (1.0 - p.system.polydispersity);
      const int bottom_first = s.grains(), top_first = s.first_top();
      for (const auto& row : {wall_row(s, bottom_first, s.constants.bottom_grains),
                              wall_row(s, top_first, s.constants.top_grains)}) {
        const std::vector<double> gaps = surface_gaps(row, width);
        double closed = 0;
        for (std::size_t k = 0; k < gaps.size(); ++k) {
          EXPECT_GE(gaps[k], -1e-12)
              << "N " << grains << " seed " << seed << ": wall grains overlap";
          EXPECT_LE(gaps[k], widest + 1e-12) << "N " << grains << " seed " << seed << " gap " << k;
          closed += gaps[k] + 2 * row[k].radius;
        }
        // Σ (d + g) = W: the row closes the periodic cell exactly.
        EXPECT_NEAR(closed, width, 1e-9 * width);
      }
    }
  }
}

// The rows are rough: their gaps, drawn in [d_min/4, d_min/2] and shrunk by at most one grain's
// share of the row, stay spread over most of that range rather than closing up.
TEST(WallRows, GapsStayBetweenAQuarterAndAHalfOfTheSmallestGrainOnAverage) {
  for (int grains : {500, 2000}) {
    RunParameters p;
    p.system.grains = grains;
    p.system.height = grains == 500 ? 25 : 50;
    Random random(p.system.seed);
    const System s = build_cell(p, random);
    const std::vector<double> gaps =
        surface_gaps(wall_row(s, s.grains(), s.constants.bottom_grains), s.constants.width);
    const double widest = 0.5 * (1.0 - p.system.polydispersity);
    double mean = 0;
    for (double g : gaps) mean += g;
    mean /= static_cast<double>(gaps.size());
    // Uniform on [widest/2, widest] has mean 0.75 widest; the shrink to close the row takes off
    // at most (d + g)/Σg of it, under 30 % in a 20-d row.
    EXPECT_GT(mean, 0.5 * widest) << "N " << grains;
    EXPECT_LT(mean, 0.76 * widest) << "N " << grains;
    EXPECT_GT(*std::min_element(gaps.begin(), gaps.end()), 0.3 * widest) << "N " << grains;
  }
}

}  // namespace
}  // namespace granular::engine
