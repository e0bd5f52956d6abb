#pragma once
// A uniform cell grid over the periodic-x cell (counting sort of bodies into cells), feeding the
// Verlet list and the coarse-graining neighbour search. Cells are at least `cutoff` wide, so all
// partners within the cutoff of a body lie in its 3×3 block of cells.
#include <cstdint>
#include <span>
#include <vector>

namespace granular::engine {

class CellGrid {
 public:
  // Sorts bodies [0, count) with positions x (in [0, width)) and y (in [y_low, y_high]).
  void build(std::span<const double> x, std::span<const double> y, int count, double width,
             double y_low, double y_high, double cutoff);

  // The distinct cells of the 3×3 block around body `body`'s cell (fewer when the grid is
  // narrower than 3 cells), written to `out`.
  void neighbour_cells(int body, std::vector<int>& out) const;
  int cell_count() const { return columns_ * rows_; }
  std::span<const std::int32_t> bodies_in(int cell) const {
    return {items_.data() + start_[cell], items_.data() + start_[cell + 1]};
  }

 private:
  int cell_of(double x, double y) const;
  int columns_ = 1, rows_ = 1;
  double cell_width_ = 1, cell_height_ = 1, y_low_ = 0;
  std::vector<std::int32_t> cell_of_body_, start_, items_;
};

}  // namespace granular::engine
