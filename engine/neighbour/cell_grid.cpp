#include "engine/neighbour/cell_grid.hpp"

#include <algorithm>
#include <cmath>

namespace granular::engine {

void CellGrid::build(std::span<const double> x, std::span<const double> y, int count, double width,
                     double y_low, double y_high, double cutoff) {
  columns_ = std::max(1, static_cast<int>(std::floor(width / cutoff)));
  cell_width_ = width / columns_;
  const double extent = std::max(y_high - y_low, cutoff);
  rows_ = std::max(1, static_cast<int>(std::floor(extent / cutoff)));
  cell_height_ = extent / rows_;
  y_low_ = y_low;

  cell_of_body_.resize(count);
  start_.assign(static_cast<std::size_t>(columns_) * rows_ + 1, 0);
  for (int b = 0; b < count; ++b) {
    cell_of_body_[b] = cell_of(x[b], y[b]);
    ++start_[cell_of_body_[b] + 1];
  }
  for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  items_.resize(count);
  std::vector<std::int32_t> fill(start_.begin(), start_.end() - 1);
  for (int b = 0; b < count; ++b) items_[fill[cell_of_body_[b]]++] = b;
}

int CellGrid::cell_of(double x, double y) const {
  const int column = std::clamp(static_cast<int>(x / cell_width_), 0, columns_ - 1);
  const int row = std::clamp(static_cast<int>((y - y_low_) / cell_height_), 0, rows_ - 1);
  return row * columns_ + column;
}

void CellGrid::neighbour_cells(int body, std::vector<int>& out) const {
  out.clear();
  const int cell = cell_of_body_[body];
  const int row = cell / columns_, column = cell % columns_;
  for (int dr = -1; dr <= 1; ++dr) {
    const int r = row + dr;
    if (r < 0 || r >= rows_) continue;
    for (int dc = -1; dc <= 1; ++dc) {
      const int c = ((column + dc) % columns_ + columns_) % columns_;
      const int neighbour = r * columns_ + c;
      if (std::find(out.begin(), out.end(), neighbour) == out.end()) out.push_back(neighbour);
    }
  }
}

}  // namespace granular::engine
