// CellGrid: a position outside the grid, infinite or NaN, lands in an edge cell (a run blowing up,
// a damaged checkpoint: found by fuzz_checkpoint, where a NaN reached the float-to-int conversion);
// sorted by id within cells, the order is the same whatever order the points came in.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "neighbor/cell_grid.hpp"

namespace talus {
namespace {

TEST(CellGrid, PositionsOutsideTheGridLandInItsEdgeCells) {
  const std::vector<Vec3> points{{0, 0, 0}, {0.1, 0.05, 0.02}};
  CellGrid grid;
  grid.build(points, 0.01);
  const auto d = grid.dims();
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(grid.coords_of({nan, nan, nan}), (std::array<int, 3>{0, 0, 0}));
  EXPECT_EQ(grid.coords_of({inf, inf, inf}), (std::array<int, 3>{d[0] - 1, d[1] - 1, d[2] - 1}));
  EXPECT_EQ(grid.coords_of({-inf, -1e300, 1e300}), (std::array<int, 3>{0, 0, d[2] - 1}));
  // inside, the cell of the position
  EXPECT_EQ(grid.coords_of({0.055, 0.025, 0.015}), (std::array<int, 3>{5, 2, 1}));
}

TEST(CellGrid, SortedByIdWithinCellsTheOrderDoesNotDependOnTheInputOrder) {
  // Two cells along x (edge 0.01), three points in the first and two in the second; ids as given.
  const std::vector<Vec3> points{{0.015, 0, 0}, {0.001, 0, 0}, {0.002, 0, 0}, {0.012, 0, 0}, {0.003, 0, 0}};
  const std::vector<ParticleId> id{{9}, {5}, {2}, {4}, {7}};
  // The same points and ids reversed: index k here is index 4 - k above.
  const std::vector<Vec3> rev_points(points.rbegin(), points.rend());
  const std::vector<ParticleId> rev_id(id.rbegin(), id.rend());
  CellGrid a, b;
  a.build(points, 0.01);
  b.build(rev_points, 0.01);
  const auto ids_in_order = [](const CellGrid& g, const std::vector<ParticleId>& ids) {
    std::vector<std::uint32_t> out;
    for (const std::uint32_t k : g.order()) out.push_back(ids[k].value);
    return out;
  };
  // Stable by index alone, the two orders differ within the cells ...
  ASSERT_NE(ids_in_order(a, id), ids_in_order(b, rev_id));
  a.sort_cells_by_id(id);
  b.sort_cells_by_id(rev_id);
  // ... by id they are one order: cell by cell, increasing id within each.
  EXPECT_EQ(ids_in_order(a, id), (std::vector<std::uint32_t>{2, 5, 7, 4, 9}));
  EXPECT_EQ(ids_in_order(b, rev_id), ids_in_order(a, id));
}

}  // namespace
}  // namespace talus
