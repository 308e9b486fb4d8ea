#include "neighbor/cell_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace talus {

void bounding_box(std::span<const Vec3> points, Vec3& lo, Vec3& hi) {
  lo = {std::numeric_limits<Real>::max(), std::numeric_limits<Real>::max(), std::numeric_limits<Real>::max()};
  hi = {-lo.x, -lo.y, -lo.z};
  for (const Vec3& p : points)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
}

void CellGrid::build(std::span<const Vec3> points, Real cell_size) {
  Vec3 lo, hi;
  bounding_box(points, lo, hi);
  build(points, cell_size, lo, hi);
}

void CellGrid::build(std::span<const Vec3> points, Real cell_size, const Vec3& box_lo, const Vec3& box_hi) {
  Vec3 lo = box_lo, hi = box_hi;
  if (!(lo.x <= hi.x)) lo = hi = Vec3{};  // no points
  // Bound the number of cells (a far-flung particle must not allocate a huge grid): grow the cell
  // edge until the dense grid stays under the limit.
  constexpr double max_cells = 3.2e7;
  Real size = cell_size;
  for (;;) {
    double total = 1;
    for (int a = 0; a < 3; ++a) total *= std::floor((hi[a] - lo[a]) / size) + 1;
    if (total <= max_cells) break;
    size *= 1.26;
  }
  origin_ = lo;
  inv_size_ = 1.0 / size;
  for (int a = 0; a < 3; ++a) dims_[a] = static_cast<int>(std::floor((hi[a] - lo[a]) * inv_size_)) + 1;
  const std::int64_t ncell = static_cast<std::int64_t>(dims_[0]) * dims_[1] * dims_[2];
  start_.assign(static_cast<std::size_t>(ncell) + 1, 0);
  point_cell_.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::int64_t c = cell_of(points[i]);
    point_cell_[i] = c;
    ++start_[static_cast<std::size_t>(c) + 1];
  }
  for (std::int64_t c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
  sorted_.resize(points.size());
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < points.size(); ++i)
    sorted_[fill[point_cell_[i]]++] = static_cast<std::uint32_t>(i);
}

void CellGrid::sort_cells_by_id(std::span<const ParticleId> id) {
  // Cells hold a few points each (the edge is about two diameters): one pass over the runs of
  // equal cell in sorted_, each put in order by insertion (stable, and no allocation, which
  // std::stable_sort makes for every run).
  const std::size_t n = sorted_.size();
  std::size_t q0 = 0;
  while (q0 < n) {
    std::size_t q1 = q0 + 1;
    for (; q1 < n && point_cell_[sorted_[q1]] == point_cell_[sorted_[q0]]; ++q1) {
      const std::uint32_t k = sorted_[q1];
      std::size_t q = q1;
      for (; q > q0 && id[k] < id[sorted_[q - 1]]; --q) sorted_[q] = sorted_[q - 1];
      sorted_[q] = k;
    }
    q0 = q1;
  }
}

std::array<int, 3> CellGrid::coords_of(const Vec3& p) const {
  std::array<int, 3> c{};
  // Clamped as a double, before the conversion: a position far outside the grid, infinite or NaN
  // (a run blowing up, a damaged checkpoint; found by fuzz_checkpoint) has no int, and lands in an
  // edge cell instead (NaN in the first).
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor((p[a] - origin_[a]) * inv_size_);
    c[a] = f >= dims_[a] - 1 ? dims_[a] - 1 : f > 0 ? static_cast<int>(f) : 0;
  }
  return c;
}

std::int64_t CellGrid::cell_of(const Vec3& p) const {
  const auto c = coords_of(p);
  return linear(c[0], c[1], c[2]);
}

}  // namespace talus
