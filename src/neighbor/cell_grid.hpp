#pragma once
/// Linked cells (as a counting sort): particles binned into cubic cells at least one cutoff wide,
/// over the bounding box of the particles, so only the 27 surrounding cells hold candidates.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/types.hpp"
#include "core/vec3.hpp"

namespace talus {

/// The bounding box of `points` (lo > hi, at the largest finite values, when there are none).
void bounding_box(std::span<const Vec3> points, Vec3& lo, Vec3& hi);

class CellGrid {
 public:
  /// Bins points[0, n) into cells of edge >= cell_size covering their bounding box. Within a cell,
  /// particles stay in index order (the build is a stable counting sort): deterministic.
  void build(std::span<const Vec3> points, Real cell_size);
  /// The same over the box [lo, hi], which must hold the points (the bounding box of every
  /// process's points, so that the cells are the same on each).
  void build(std::span<const Vec3> points, Real cell_size, const Vec3& lo, const Vec3& hi);

  std::int64_t cell_of(const Vec3& p) const;
  std::array<int, 3> coords_of(const Vec3& p) const;
  std::int64_t linear(int cx, int cy, int cz) const {
    // x slowest: cell order (and so particle order after the sort) runs along x, the long axis
    // of chutes and flumes, so the threads' contiguous shares are slabs across the flow with a
    // similar load each, rather than layers of a bed (dense below, dilute above).
    return (static_cast<std::int64_t>(cx) * dims_[1] + cy) * dims_[2] + cz;
  }
  const std::array<int, 3>& dims() const { return dims_; }
  /// Particles in cell c: sorted_[start_[c] .. start_[c+1]).
  std::span<const std::uint32_t> cell(std::int64_t c) const {
    return {sorted_.data() + start_[c], sorted_.data() + start_[c + 1]};
  }
  /// All binned points in cell order, stable within a cell (valid until the next build).
  std::span<const std::uint32_t> order() const { return sorted_; }
  /// Reorders each cell's points by increasing id[point] (equal ids keep index order). After it,
  /// order() depends only on where the points are and on their ids, not on the order they were
  /// given in: System's cell sort uses it, so that the particles' order in memory, and with it
  /// every force sum's order, is the same whatever order they came in.
  void sort_cells_by_id(std::span<const ParticleId> id);
  /// Cell index of each binned point (valid until the next build).
  std::span<const std::int64_t> point_cells() const { return point_cell_; }

 private:
  Vec3 origin_;
  Real inv_size_ = 1;
  std::array<int, 3> dims_{1, 1, 1};
  std::vector<std::uint32_t> start_;
  std::vector<std::uint32_t> sorted_;
  std::vector<std::int64_t> point_cell_;
};

}  // namespace talus
