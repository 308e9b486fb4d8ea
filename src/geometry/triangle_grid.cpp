#include "geometry/triangle_grid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace talus::geometry {
namespace {

bool overlaps(const Vec3& lo0, const Vec3& hi0, const Vec3& lo1, const Vec3& hi1) {
  return lo0.x <= hi1.x && lo1.x <= hi0.x && lo0.y <= hi1.y && lo1.y <= hi0.y && lo0.z <= hi1.z &&
         lo1.z <= hi0.z;
}

}  // namespace

void TriangleGrid::build(std::span<const Triangle> tris, Real cell_size) {
  if (!(cell_size > 0) || !std::isfinite(cell_size)) {
    throw Error(fmt::format("triangle grid: cell size {} m (expected a finite value > 0)", cell_size));
  }
  if (tris.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw Error(fmt::format("triangle grid: {} triangles (at most 2^32 - 1)", tris.size()));
  }
  const std::size_t n = tris.size();
  lo_.resize(n);
  hi_.resize(n);
  first_cell_.resize(n);
  cell_start_.clear();
  items_.clear();
  dims_ = {0, 0, 0};
  cell_ = cell_size;
  inv_cell_ = 1 / cell_size;
  if (n == 0) return;
  bound_triangles(tris);
  choose_cells(cell_size);
  fill_cells();
}

void TriangleGrid::bound_triangles(std::span<const Triangle> tris) {
  const std::size_t n = tris.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Triangle& t = tris[i];
    if (!is_finite(t.a) || !is_finite(t.b) || !is_finite(t.c)) {
      throw Error(fmt::format("triangle grid: triangle {} has a non-finite vertex", i));
    }
    lo_[i] = min3(min3(t.a, t.b), t.c);
    hi_[i] = max3(max3(t.a, t.b), t.c);
  }
  origin_ = lo_[0];
  top_ = hi_[0];
  for (std::size_t i = 1; i < n; ++i) {
    origin_ = min3(origin_, lo_[i]);
    top_ = max3(top_, hi_[i]);
  }
}

void TriangleGrid::choose_cells(Real cell_size) {
  // Cap the cell count to bound memory: start no finer than max_extent / kMaxCells (so the count
  // stays finite), then grow by the cube root of the excess; flat meshes (one cell thick) need a
  // few rounds since only two axes shrink.
  const Vec3 extent = top_ - origin_;
  const Real max_extent = std::max({extent.x, extent.y, extent.z});
  Real cell = std::max(cell_size, max_extent / static_cast<Real>(kMaxCells));
  std::array<Real, 3> d{};
  for (int round = 0; round < 200; ++round) {
    Real total = 1;
    for (int a = 0; a < 3; ++a) {
      d[a] = std::max(Real{1}, std::ceil(extent[a] / cell));
      total *= d[a];
    }
    if (total <= static_cast<Real>(kMaxCells)) break;
    cell *= std::cbrt(total / static_cast<Real>(kMaxCells)) * (1 + 1e-12);
  }
  cell_ = cell;
  inv_cell_ = 1 / cell;
  for (int a = 0; a < 3; ++a) dims_[a] = static_cast<int>(d[a]);
}

void TriangleGrid::fill_cells() {
  const std::size_t n = lo_.size();
  const std::size_t n_cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
  // Two passes (count, then fill) into compressed rows: one allocation, cells contiguous.
  std::vector<std::size_t> count(n_cells + 1, 0);
  std::size_t n_items = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::array<int, 3> c0{}, c1{};
    for (int a = 0; a < 3; ++a) {
      c0[a] = cell_of(lo_[i][a], a);
      c1[a] = cell_of(hi_[i][a], a);
    }
    first_cell_[i] = c0;
    for (int z = c0[2]; z <= c1[2]; ++z)
      for (int y = c0[1]; y <= c1[1]; ++y)
        for (int x = c0[0]; x <= c1[0]; ++x) {
          ++count[(static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x];
          ++n_items;
        }
  }
  if (n_items > std::numeric_limits<std::uint32_t>::max()) {
    throw Error(
        fmt::format("triangle grid: {} cell entries for {} triangles at cell size {} m (too many; use a "
                    "larger cell size)",
                    n_items, n, cell_));
  }
  cell_start_.assign(n_cells + 1, 0);
  for (std::size_t c = 0; c < n_cells; ++c) {
    cell_start_[c + 1] = cell_start_[c] + static_cast<std::uint32_t>(count[c]);
  }
  items_.resize(n_items);
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    std::array<int, 3> c1{};
    for (int a = 0; a < 3; ++a) c1[a] = cell_of(hi_[i][a], a);
    const std::array<int, 3>& c0 = first_cell_[i];
    for (int z = c0[2]; z <= c1[2]; ++z)
      for (int y = c0[1]; y <= c1[1]; ++y)
        for (int x = c0[0]; x <= c1[0]; ++x) {
          items_[fill[(static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x]++] =
              static_cast<std::uint32_t>(i);
        }
  }
}

int TriangleGrid::cell_of(Real x, int axis) const {
  const Real t = std::floor((x - origin_[axis]) * inv_cell_);
  if (!(t >= 0)) return 0;  // also NaN
  const int last = dims_[axis] - 1;
  return t >= static_cast<Real>(last) ? last : static_cast<int>(t);
}

void TriangleGrid::query(const Vec3& lo, const Vec3& hi, std::vector<std::uint32_t>& out) const {
  out.clear();
  if (lo_.empty() || !overlaps(lo, hi, origin_, top_)) return;
  std::array<int, 3> q0{}, q1{};
  for (int a = 0; a < 3; ++a) {
    q0[a] = cell_of(lo[a], a);
    q1[a] = cell_of(hi[a], a);
  }
  for (int z = q0[2]; z <= q1[2]; ++z)
    for (int y = q0[1]; y <= q1[1]; ++y)
      for (int x = q0[0]; x <= q1[0]; ++x) {
        const std::size_t c = (static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x;
        for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
          const std::uint32_t t = items_[k];
          // A triangle spanning several queried cells is reported only from the lowest of them,
          // so no duplicate removal is needed.
          const std::array<int, 3>& f = first_cell_[t];
          if (x != std::max(f[0], q0[0]) || y != std::max(f[1], q0[1]) || z != std::max(f[2], q0[2])) {
            continue;
          }
          if (overlaps(lo, hi, lo_[t], hi_[t])) out.push_back(t);
        }
      }
  std::sort(out.begin(), out.end());
}

}  // namespace talus::geometry
