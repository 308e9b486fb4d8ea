// CellGrid: a position outside the grid, infinite or NaN, lands in an edge cell (a run blowing up,
// a damaged checkpoint: found by fuzz_checkpoint, where a NaN reached the float-to-int conversion).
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

}  // namespace
}  // namespace talus
