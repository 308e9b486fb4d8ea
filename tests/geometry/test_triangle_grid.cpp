// TriangleGrid queries against brute-force AABB overlap on random triangle soups.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "core/error.hpp"
#include "geometry/triangle_grid.hpp"

namespace talus::geometry {
namespace {

Vec3 tri_lo(const Triangle& t) {
  return {std::min({t.a.x, t.b.x, t.c.x}), std::min({t.a.y, t.b.y, t.c.y}), std::min({t.a.z, t.b.z, t.c.z})};
}
Vec3 tri_hi(const Triangle& t) {
  return {std::max({t.a.x, t.b.x, t.c.x}), std::max({t.a.y, t.b.y, t.c.y}), std::max({t.a.z, t.b.z, t.c.z})};
}

std::vector<std::uint32_t> brute_force(const std::vector<Triangle>& tris, const Vec3& lo, const Vec3& hi) {
  std::vector<std::uint32_t> out;
  for (std::uint32_t i = 0; i < tris.size(); ++i) {
    const Vec3 tl = tri_lo(tris[i]), th = tri_hi(tris[i]);
    bool hit = true;
    for (int a = 0; a < 3; ++a) hit = hit && tl[a] <= hi[a] && lo[a] <= th[a];
    if (hit) out.push_back(i);
  }
  return out;
}

// Triangles with a vertex in [0, 10]^3 and sizes spread over two decades, some needles.
std::vector<Triangle> random_soup(std::mt19937_64& rng, int n, Real max_size) {
  std::uniform_real_distribution<Real> pos(0, 10);
  std::uniform_real_distribution<Real> unit(-1, 1);
  std::uniform_real_distribution<Real> log_size(-2, 0);
  std::vector<Triangle> tris;
  for (int i = 0; i < n; ++i) {
    const Vec3 a{pos(rng), pos(rng), pos(rng)};
    const Real s = max_size * std::pow(10.0, log_size(rng));
    const Vec3 b = a + s * Vec3{unit(rng), unit(rng), unit(rng)};
    const Vec3 c = a + s * Vec3{unit(rng), unit(rng), unit(rng)};
    tris.push_back({a, b, c});
  }
  return tris;
}

// Random boxes: small and large, partly or wholly outside the soup, degenerate (a point), and
// boxes with faces exactly on triangle AABB faces (touching counts as overlap).
void check_random_queries(const TriangleGrid& grid, const std::vector<Triangle>& tris, std::mt19937_64& rng,
                          int n_queries) {
  std::uniform_real_distribution<Real> pos(-3, 13);
  std::uniform_real_distribution<Real> log_size(-3, 1.2);
  std::uniform_int_distribution<int> kind(0, 9);
  std::uniform_int_distribution<std::size_t> pick(0, tris.size() - 1);
  std::vector<std::uint32_t> got{999999};  // query must clear it
  int empty = 0, several = 0;
  for (int q = 0; q < n_queries; ++q) {
    Vec3 lo{pos(rng), pos(rng), pos(rng)};
    Vec3 hi = lo;
    const int k = kind(rng);
    if (k == 0) {
      // point box
    } else if (k == 1) {
      // exactly the AABB corner of a triangle: a touching box
      const Triangle& t = tris[pick(rng)];
      lo = tri_hi(t);
      hi = lo + Vec3{1, 1, 1};
    } else {
      for (int a = 0; a < 3; ++a) hi[a] += std::pow(10.0, log_size(rng));
    }
    grid.query(lo, hi, got);
    const std::vector<std::uint32_t> want = brute_force(tris, lo, hi);
    ASSERT_EQ(got, want) << "query " << q << " lo (" << lo.x << ", " << lo.y << ", " << lo.z << ") hi ("
                         << hi.x << ", " << hi.y << ", " << hi.z << ")";
    empty += want.empty();
    several += want.size() >= 3;
  }
  // The draw covers both misses and multi-triangle hits.
  EXPECT_GT(empty, n_queries / 10);
  EXPECT_GE(several, 5);
}

TEST(TriangleGrid, MatchesBruteForceForSeveralCellSizes) {
  std::mt19937_64 rng(11);
  const std::vector<Triangle> tris = random_soup(rng, 400, 3);
  for (Real cell : {0.3, 1.0, 2.5, 50.0}) {
    SCOPED_TRACE(cell);
    TriangleGrid grid;
    grid.build(tris, cell);
    EXPECT_EQ(grid.size(), tris.size());
    EXPECT_EQ(grid.cell_size(), cell);
    check_random_queries(grid, tris, rng, 3000);
  }
}

TEST(TriangleGrid, WholeDomainQueryReturnsEverything) {
  std::mt19937_64 rng(12);
  const std::vector<Triangle> tris = random_soup(rng, 300, 2);
  TriangleGrid grid;
  grid.build(tris, 0.7);
  std::vector<std::uint32_t> got;
  grid.query({-100, -100, -100}, {100, 100, 100}, got);
  ASSERT_EQ(got.size(), tris.size());
  for (std::uint32_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], i);
  grid.query({20, 20, 20}, {30, 30, 30}, got);
  EXPECT_TRUE(got.empty());
}

TEST(TriangleGrid, TinyCellSizeIsEnlargedToBoundMemory) {
  std::mt19937_64 rng(13);
  const std::vector<Triangle> tris = random_soup(rng, 300, 0.2);
  TriangleGrid grid;
  grid.build(tris, 1e-6);
  const auto d = grid.dims();
  EXPECT_LE(static_cast<std::size_t>(d[0]) * d[1] * d[2], TriangleGrid::kMaxCells);
  EXPECT_GT(grid.cell_size(), 1e-6);
  // Not enlarged more than needed: at least an eighth of the allowed cells are used.
  EXPECT_GE(static_cast<std::size_t>(d[0]) * d[1] * d[2], TriangleGrid::kMaxCells / 8);
  check_random_queries(grid, tris, rng, 2000);
}

TEST(TriangleGrid, FlatMeshWithTinyCells) {
  // All triangles in z = 1: one cell thick, so only x and y can absorb the enlargement.
  std::mt19937_64 rng(14);
  std::vector<Triangle> tris = random_soup(rng, 300, 1);
  for (Triangle& t : tris) t.a.z = t.b.z = t.c.z = 1;
  TriangleGrid grid;
  grid.build(tris, 1e-9);
  const auto d = grid.dims();
  EXPECT_EQ(d[2], 1);
  EXPECT_LE(static_cast<std::size_t>(d[0]) * d[1], TriangleGrid::kMaxCells);
  check_random_queries(grid, tris, rng, 2000);
  std::vector<std::uint32_t> got;
  grid.query({-1, -1, 1.5}, {11, 11, 2}, got);  // above the plane
  EXPECT_TRUE(got.empty());
  grid.query({-1, -1, 0}, {11, 11, 1}, got);  // touching it from below
  EXPECT_EQ(got.size(), tris.size());
}

TEST(TriangleGrid, EmptyAndRebuilt) {
  TriangleGrid grid;
  std::vector<std::uint32_t> got{1, 2, 3};
  grid.query({0, 0, 0}, {1, 1, 1}, got);  // never built
  EXPECT_TRUE(got.empty());
  std::mt19937_64 rng(15);
  const std::vector<Triangle> first = random_soup(rng, 50, 1);
  grid.build(first, 1);
  grid.build({}, 1);
  got = {7};
  grid.query({-100, -100, -100}, {100, 100, 100}, got);
  EXPECT_TRUE(got.empty());
  EXPECT_EQ(grid.size(), 0u);
  const std::vector<Triangle> second = random_soup(rng, 80, 1);
  grid.build(second, 0.5);
  check_random_queries(grid, second, rng, 3000);
}

TEST(TriangleGrid, SingleTriangle) {
  TriangleGrid grid;
  const std::vector<Triangle> one{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}};
  grid.build(one, 0.1);
  std::vector<std::uint32_t> got;
  grid.query({0.9, 0.9, -0.1}, {2, 2, 0.1}, got);  // inside the AABB, outside the triangle
  EXPECT_EQ(got, std::vector<std::uint32_t>{0});
  grid.query({1.01, 0, 0}, {2, 1, 0}, got);
  EXPECT_TRUE(got.empty());
}

TEST(TriangleGrid, RejectsBadInput) {
  TriangleGrid grid;
  const std::vector<Triangle> one{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}};
  EXPECT_THROW(grid.build(one, 0), Error);
  EXPECT_THROW(grid.build(one, -1), Error);
  EXPECT_THROW(grid.build(one, std::numeric_limits<Real>::quiet_NaN()), Error);
  EXPECT_THROW(grid.build(one, std::numeric_limits<Real>::infinity()), Error);
  const Real nan = std::numeric_limits<Real>::quiet_NaN();
  const std::vector<Triangle> bad{{{0, 0, 0}, {1, nan, 0}, {0, 1, 0}}};
  EXPECT_THROW(grid.build(bad, 1), Error);
}

}  // namespace
}  // namespace talus::geometry
