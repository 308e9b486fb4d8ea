#pragma once
/// Uniform bins over triangle bounding boxes: the broad phase of mesh walls.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/types.hpp"
#include "core/vec3.hpp"
#include "geometry/stl.hpp"

namespace talus::geometry {

/// Each triangle is binned into every cell its axis-aligned bounding box (AABB) touches; a query
/// returns the triangles whose AABB overlaps a box. Candidates only: the exact distance test is
/// the caller's. Immutable after build(), so concurrent queries are safe.
class TriangleGrid {
 public:
  /// Most cells a grid may have; build() enlarges the cell size to stay under it.
  static constexpr std::size_t kMaxCells = std::size_t{1} << 22;

  /// Bins `tris` with cubic cells of edge `cell_size` (m, > 0) over their joint bounding box.
  /// If that would need more than kMaxCells cells, the cell size grows until it does not.
  /// Replaces any previous contents. Throws talus::Error if cell_size is not positive and finite
  /// or a vertex is not finite.
  void build(std::span<const Triangle> tris, Real cell_size);

  /// Clears `out`, then stores the indices (ascending, unique) of the triangles whose AABB
  /// overlaps the closed box [lo, hi] (touching counts). Expects lo <= hi on each axis. Allocates
  /// only while `out` grows, so reuse it across calls.
  void query(const Vec3& lo, const Vec3& hi, std::vector<std::uint32_t>& out) const;

  /// Cell edge in use (m): the requested one, or larger if the cap on cells applied.
  Real cell_size() const { return cell_; }
  /// Cells per axis.
  std::array<int, 3> dims() const { return dims_; }
  std::size_t size() const { return lo_.size(); }

 private:
  // The steps of build(): each triangle's box and the mesh's; the cells (size and counts, under
  // kMaxCells); each cell's triangles.
  void bound_triangles(std::span<const Triangle> tris);
  void choose_cells(Real cell_size);
  void fill_cells();
  int cell_of(Real x, int axis) const;

  Vec3 origin_;        // low corner of the grid (of all AABBs), m
  Vec3 top_;           // high corner of all AABBs, m
  Real cell_ = 1;      // m
  Real inv_cell_ = 1;  // 1/m
  std::array<int, 3> dims_{0, 0, 0};
  std::vector<Vec3> lo_, hi_;                   // per-triangle AABB
  std::vector<std::array<int, 3>> first_cell_;  // per-triangle lowest cell on each axis
  std::vector<std::uint32_t> cell_start_;       // CSR: cell c holds items[start[c], start[c+1])
  std::vector<std::uint32_t> items_;
};

}  // namespace talus::geometry
