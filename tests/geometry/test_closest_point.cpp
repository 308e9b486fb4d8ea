// Closest points on triangles, convex polygons and rectangles, checked against hand-computed
// answers, an independent reference (projection or nearest edge) and dense sampling.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "geometry/closest_point.hpp"

namespace talus::geometry {
namespace {

constexpr Real kTol = 1e-12;

void expect_near(const Vec3& got, const Vec3& want, Real tol = kTol) {
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
  EXPECT_NEAR(got.z, want.z, tol);
}

void expect_result(const ClosestPoint& got, const Vec3& point, Feature feature, int index) {
  expect_near(got.point, point);
  EXPECT_EQ(got.feature, feature);
  EXPECT_EQ(got.index, index);
}

Vec3 normalized(const Vec3& v) { return v / norm(v); }

// Closest point on a segment, written independently of the library.
Vec3 segment_point(const Vec3& p, const Vec3& s0, const Vec3& s1) {
  const Vec3 e = s1 - s0;
  const Real len2 = norm2(e);
  if (len2 == 0) return s0;
  return s0 + std::clamp(dot(p - s0, e) / len2, Real{0}, Real{1}) * e;
}

Real point_segment_distance(const Vec3& p, const Vec3& s0, const Vec3& s1) {
  return norm(p - segment_point(p, s0, s1));
}

// Reference: the plane projection if it lies inside (same-side test on all edges), else the
// nearest of the three edges. Exact, unlike sampling, and shares no code with Ericson's tests.
Vec3 reference_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = cross(b - a, c - a);
  if (norm2(n) > 0) {
    const Vec3 q = p - (dot(p - a, n) / norm2(n)) * n;
    const Real s0 = dot(cross(b - a, q - a), n);
    const Real s1 = dot(cross(c - b, q - b), n);
    const Real s2 = dot(cross(a - c, q - c), n);
    if (s0 >= 0 && s1 >= 0 && s2 >= 0) return q;
  }
  Vec3 best = segment_point(p, a, b);
  for (const Vec3& cand : {segment_point(p, b, c), segment_point(p, c, a)}) {
    if (norm2(p - cand) < norm2(p - best)) best = cand;
  }
  return best;
}

// Smallest distance from p to a barycentric grid of points on the triangle (n steps per edge).
Real sampled_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, int n) {
  Real best = std::numeric_limits<Real>::infinity();
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; i + j <= n; ++j) {
      const Real u = static_cast<Real>(i) / n;
      const Real v = static_cast<Real>(j) / n;
      best = std::min(best, norm(p - (a + u * (b - a) + v * (c - a))));
    }
  }
  return best;
}

// The point lies on the triangle: in its plane and with barycentric weights in [0, 1].
void expect_on_triangle(const Vec3& x, const Vec3& a, const Vec3& b, const Vec3& c, Real tol) {
  const Vec3 n = cross(b - a, c - a);
  const Real area2 = norm2(n);
  ASSERT_GT(area2, 0);
  EXPECT_NEAR(dot(x - a, n) / std::sqrt(area2), 0, tol);
  const Real wa = dot(cross(c - b, x - b), n) / area2;
  const Real wb = dot(cross(a - c, x - c), n) / area2;
  const Real wc = dot(cross(b - a, x - a), n) / area2;
  EXPECT_GE(wa, -tol);
  EXPECT_GE(wb, -tol);
  EXPECT_GE(wc, -tol);
  EXPECT_NEAR(wa + wb + wc, 1, tol);
}

// The reported feature agrees with the point: vertex k is that vertex, edge k holds the point,
// face means p - point is along the normal.
void expect_feature_consistent(const ClosestPoint& r, const Vec3& p, const std::vector<Vec3>& verts,
                               const Vec3& normal, Real tol) {
  const int n = static_cast<int>(verts.size());
  ASSERT_GE(r.index, 0);
  ASSERT_LT(r.index, n);
  switch (r.feature) {
    case Feature::vertex:
      EXPECT_EQ(r.point, verts[r.index]);
      break;
    case Feature::edge:
      EXPECT_LT(point_segment_distance(r.point, verts[r.index], verts[(r.index + 1) % n]), tol);
      break;
    case Feature::face:
      EXPECT_EQ(r.index, 0);
      EXPECT_LT(norm(cross(p - r.point, normalized(normal))), tol * std::max(Real{1}, norm(p)));
      break;
  }
}

// --- triangle -------------------------------------------------------------------------------

const Vec3 kA{0, 0, 0}, kB{1, 0, 0}, kC{0, 1, 0};

TEST(ClosestPointTriangle, AboveAndBelowFaceProjects) {
  expect_result(closest_point_triangle({0.25, 0.25, 2}, kA, kB, kC), {0.25, 0.25, 0}, Feature::face, 0);
  expect_result(closest_point_triangle({0.1, 0.6, -3}, kA, kB, kC), {0.1, 0.6, 0}, Feature::face, 0);
}

TEST(ClosestPointTriangle, VertexRegions) {
  expect_result(closest_point_triangle({-1, -1, 1}, kA, kB, kC), kA, Feature::vertex, 0);
  expect_result(closest_point_triangle({2, -0.5, 0.3}, kA, kB, kC), kB, Feature::vertex, 1);
  expect_result(closest_point_triangle({-0.5, 2, -1}, kA, kB, kC), kC, Feature::vertex, 2);
  // Exactly at a vertex.
  expect_result(closest_point_triangle(kB, kA, kB, kC), kB, Feature::vertex, 1);
}

TEST(ClosestPointTriangle, EdgeRegionsNumberedByFirstVertex) {
  expect_result(closest_point_triangle({0.5, -1, 1}, kA, kB, kC), {0.5, 0, 0}, Feature::edge, 0);
  expect_result(closest_point_triangle({1, 1, 0.5}, kA, kB, kC), {0.5, 0.5, 0}, Feature::edge, 1);
  expect_result(closest_point_triangle({-1, 0.5, -2}, kA, kB, kC), {0, 0.5, 0}, Feature::edge, 2);
  // Off-centre along an edge.
  expect_result(closest_point_triangle({0.9, -0.2, 0}, kA, kB, kC), {0.9, 0, 0}, Feature::edge, 0);
}

TEST(ClosestPointTriangle, PointsInThePlane) {
  expect_result(closest_point_triangle({0.2, 0.3, 0}, kA, kB, kC), {0.2, 0.3, 0}, Feature::face, 0);
  expect_result(closest_point_triangle({0.5, -0.5, 0}, kA, kB, kC), {0.5, 0, 0}, Feature::edge, 0);
  expect_result(closest_point_triangle({3, 3, 0}, kA, kB, kC), {0.5, 0.5, 0}, Feature::edge, 1);
  expect_result(closest_point_triangle({2, 0, 0}, kA, kB, kC), kB, Feature::vertex, 1);
  expect_result(closest_point_triangle({-0.3, -0.1, 0}, kA, kB, kC), kA, Feature::vertex, 0);
}

TEST(ClosestPointTriangle, VertexOrderRelabelsFeatures) {
  // Same triangle listed (b, c, a): vertex 0 is now b, edge 0 is bc.
  expect_result(closest_point_triangle({2, -0.5, 0.3}, kB, kC, kA), kB, Feature::vertex, 0);
  expect_result(closest_point_triangle({1, 1, 0.5}, kB, kC, kA), {0.5, 0.5, 0}, Feature::edge, 0);
  expect_result(closest_point_triangle({0.5, -1, 1}, kB, kC, kA), {0.5, 0, 0}, Feature::edge, 2);
}

TEST(ClosestPointTriangle, TiltedTriangleMatchesHandComputation) {
  // Triangle in the plane x + y + z = 1; the origin projects to its centroid.
  const Vec3 a{1, 0, 0}, b{0, 1, 0}, c{0, 0, 1};
  expect_result(closest_point_triangle({0, 0, 0}, a, b, c), {1.0 / 3, 1.0 / 3, 1.0 / 3}, Feature::face, 0);
  expect_result(closest_point_triangle({2, 2, -5}, a, b, c), {0.5, 0.5, 0}, Feature::edge, 0);
  expect_result(closest_point_triangle({-1, -1, 5}, a, b, c), c, Feature::vertex, 2);
}

TEST(ClosestPointTriangle, ThinSliver) {
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0.5, 1e-6, 0};
  expect_result(closest_point_triangle({0.5, 0.5, 0}, a, b, c), c, Feature::vertex, 2);
  expect_result(closest_point_triangle({0.3, 1e-7, 1}, a, b, c), {0.3, 1e-7, 0}, Feature::face, 0);
  expect_result(closest_point_triangle({0.3, -5, 0}, a, b, c), {0.3, 0, 0}, Feature::edge, 0);
  expect_result(closest_point_triangle({-2, 0, 0.1}, a, b, c), a, Feature::vertex, 0);
  // A needle: long and very thin.
  const Vec3 n0{0, 0, 0}, n1{1e3, 0, 0}, n2{1e3, 1e-9, 0};
  const Vec3 p{500, 7, 3};
  const ClosestPoint r = closest_point_triangle(p, n0, n1, n2);
  expect_near(r.point, reference_triangle(p, n0, n1, n2), 1e-9);
}

TEST(ClosestPointTriangle, DegenerateTrianglesGiveFinitePointsOnTheSegment) {
  // Collinear and coincident vertices: never produced by read_stl, but must not yield NaN.
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{2, 0, 0};
  for (const Vec3& p : {Vec3{1.5, 1, 0}, Vec3{-1, 2, 3}, Vec3{5, 0, 1}, Vec3{0.5, 0, -1}}) {
    for (const auto& [u, v, w] : {std::array{a, b, c}, std::array{a, a, c}, std::array{c, a, a},
                                  std::array{b, b, b}, std::array{c, b, a}}) {
      const ClosestPoint r = closest_point_triangle(p, u, v, w);
      ASSERT_TRUE(is_finite(r.point));
      const Real want = std::min({point_segment_distance(p, u, v), point_segment_distance(p, v, w),
                                  point_segment_distance(p, w, u)});
      EXPECT_NEAR(norm(p - r.point), want, kTol);
    }
  }
}

TEST(ClosestPointTriangle, RandomAgainstReferenceAndSampling) {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<Real> box(-1, 1);
  auto rv = [&] { return Vec3{box(rng), box(rng), box(rng)}; };
  int faces = 0, edges = 0, vertices = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Vec3 a = rv(), b = rv(), c = rv();
    const Vec3 p = 2 * rv();
    const ClosestPoint r = closest_point_triangle(p, a, b, c);
    const Real dist = norm(p - r.point);

    expect_near(r.point, reference_triangle(p, a, b, c), 1e-9);
    expect_on_triangle(r.point, a, b, c, 1e-9);
    expect_feature_consistent(r, p, {a, b, c}, cross(b - a, c - a), 1e-9);
    if (trial < 300) {
      // No sample of the triangle is closer than the answer; the answer is within the sampling
      // resolution of the best sample.
      constexpr int kSteps = 100;
      const Real sampled = sampled_triangle_distance(p, a, b, c, kSteps);
      EXPECT_GE(sampled, dist - 1e-12);
      const Real h = std::max({norm(b - a), norm(c - a), norm(c - b)}) / kSteps;
      EXPECT_LE(sampled, dist + h);
    }
    faces += r.feature == Feature::face;
    edges += r.feature == Feature::edge;
    vertices += r.feature == Feature::vertex;
    if (HasFailure()) {
      ADD_FAILURE() << "trial " << trial;
      return;
    }
  }
  // The draw exercises every region kind.
  EXPECT_GT(faces, 100);
  EXPECT_GT(edges, 100);
  EXPECT_GT(vertices, 100);
}

TEST(ClosestPointTriangle, RandomSliversAgainstReference) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<Real> box(-1, 1);
  std::uniform_real_distribution<Real> unit(0, 1);
  auto rv = [&] { return Vec3{box(rng), box(rng), box(rng)}; };
  for (int trial = 0; trial < 3000; ++trial) {
    const Vec3 a = rv(), b = rv();
    // c nearly on ab: relative thickness from 1e-3 down to 1e-9.
    const Real thickness = std::pow(10.0, -3 - 6 * unit(rng));
    const Vec3 c = a + unit(rng) * (b - a) + thickness * norm(b - a) * normalized(rv());
    const Vec3 p = 2 * rv();
    const ClosestPoint r = closest_point_triangle(p, a, b, c);
    ASSERT_TRUE(is_finite(r.point));
    EXPECT_NEAR(norm(p - r.point), norm(p - reference_triangle(p, a, b, c)), 1e-9) << "trial " << trial;
    expect_feature_consistent(r, p, {a, b, c}, cross(b - a, c - a), 1e-9);
  }
}

// --- convex polygon -------------------------------------------------------------------------

const std::vector<Vec3> kSquare{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
const Vec3 kUp{0, 0, 1};

TEST(ClosestPointPolygon, SquareRegions) {
  auto cp = [](const Vec3& p) { return closest_point_convex_polygon(p, kSquare, kUp); };
  expect_result(cp({0.3, 0.7, 5}), {0.3, 0.7, 0}, Feature::face, 0);
  expect_result(cp({0.3, 0.7, -5}), {0.3, 0.7, 0}, Feature::face, 0);
  expect_result(cp({0.5, -1, 1}), {0.5, 0, 0}, Feature::edge, 0);
  expect_result(cp({2, 0.5, -1}), {1, 0.5, 0}, Feature::edge, 1);
  expect_result(cp({0.25, 3, 0}), {0.25, 1, 0}, Feature::edge, 2);
  expect_result(cp({-1, 0.5, 1}), {0, 0.5, 0}, Feature::edge, 3);
  expect_result(cp({-1, -1, 1}), {0, 0, 0}, Feature::vertex, 0);
  expect_result(cp({2, -1, 0}), {1, 0, 0}, Feature::vertex, 1);
  expect_result(cp({2, 2, 1}), {1, 1, 0}, Feature::vertex, 2);
  expect_result(cp({-1, 2, -1}), {0, 1, 0}, Feature::vertex, 3);
}

TEST(ClosestPointPolygon, WindingAndNormalSignDoNotMatter) {
  // Clockwise order about +z, and the opposite normal: same points, indices of the new order.
  const std::vector<Vec3> cw{{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}};
  for (const Vec3& n : {kUp, -kUp}) {
    expect_result(closest_point_convex_polygon({0.3, 0.7, 5}, cw, n), {0.3, 0.7, 0}, Feature::face, 0);
    expect_result(closest_point_convex_polygon({0.5, -1, 1}, cw, n), {0.5, 0, 0}, Feature::edge, 3);
    expect_result(closest_point_convex_polygon({2, 0.5, 1}, cw, n), {1, 0.5, 0}, Feature::edge, 2);
    expect_result(closest_point_convex_polygon({2, -1, 0}, cw, n), {1, 0, 0}, Feature::vertex, 3);
    expect_result(closest_point_convex_polygon({0.3, 0.7, 5}, kSquare, n), {0.3, 0.7, 0}, Feature::face, 0);
  }
}

// A regular pentagon of circumradius R about `center` in a tilted plane.
struct Pentagon {
  Vec3 center{1, -2, 0.5};
  Vec3 normal = normalized(Vec3{1, 2, 2});
  Vec3 u = normalized(cross(normal, Vec3{1, 0, 0}));
  Vec3 v = cross(normal, u);
  Real radius = 0.7;
  std::vector<Vec3> verts;
  Pentagon() {
    for (int k = 0; k < 5; ++k) {
      const Real th = 2 * std::numbers::pi * k / 5 + 0.3;
      verts.push_back(center + radius * (std::cos(th) * u + std::sin(th) * v));
    }
  }
};

TEST(ClosestPointPolygon, PentagonRegions) {
  const Pentagon pg;
  expect_result(closest_point_convex_polygon(pg.center + 2 * pg.normal, pg.verts, pg.normal), pg.center,
                Feature::face, 0);
  const Vec3 inside = pg.center + 0.2 * pg.u - 0.1 * pg.v;
  expect_result(closest_point_convex_polygon(inside - 0.4 * pg.normal, pg.verts, pg.normal), inside,
                Feature::face, 0);
  for (int k = 0; k < 5; ++k) {
    // Radially beyond vertex k: inside its vertex region (between the adjacent edge normals).
    const Vec3 pv = pg.center + 2 * (pg.verts[k] - pg.center) + 0.5 * pg.normal;
    expect_result(closest_point_convex_polygon(pv, pg.verts, pg.normal), pg.verts[k], Feature::vertex, k);
    // Radially beyond the midpoint of edge k: the foot is that midpoint.
    const Vec3 mid = 0.5 * (pg.verts[k] + pg.verts[(k + 1) % 5]);
    const Vec3 pe = pg.center + 3 * (mid - pg.center) - 0.7 * pg.normal;
    expect_result(closest_point_convex_polygon(pe, pg.verts, pg.normal), mid, Feature::edge, k);
  }
}

// Best closest_point_triangle over a fan triangulation: the same convex set, so the same point.
Vec3 fan_closest(const Vec3& p, const std::vector<Vec3>& verts) {
  Vec3 best = closest_point_triangle(p, verts[0], verts[1], verts[2]).point;
  for (std::size_t i = 2; i + 1 < verts.size(); ++i) {
    const Vec3 cand = closest_point_triangle(p, verts[0], verts[i], verts[i + 1]).point;
    if (norm2(p - cand) < norm2(p - best)) best = cand;
  }
  return best;
}

TEST(ClosestPointPolygon, RandomConvexPolygonsAgainstTriangleFan) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<Real> box(-1, 1);
  std::uniform_real_distribution<Real> unit(0, 1);
  std::uniform_int_distribution<int> n_verts(3, 12);
  auto rv = [&] { return Vec3{box(rng), box(rng), box(rng)}; };
  int counts[3] = {0, 0, 0};
  for (int trial = 0; trial < 3000; ++trial) {
    // Random angles on an ellipse are in convex position once sorted.
    const Vec3 normal = normalized(rv());
    const Vec3 u = normalized(cross(normal, rv()));
    const Vec3 v = cross(normal, u);
    const Vec3 center = rv();
    const Real ru = 0.2 + unit(rng), rw = 0.2 + unit(rng);
    std::vector<Real> angles(n_verts(rng));
    for (Real& th : angles) th = 2 * std::numbers::pi * unit(rng);
    std::sort(angles.begin(), angles.end());
    std::vector<Vec3> verts;
    for (Real th : angles) verts.push_back(center + ru * std::cos(th) * u + rw * std::sin(th) * v);
    if (trial % 2) std::reverse(verts.begin(), verts.end());

    const Vec3 p = center + 2 * rv();
    const ClosestPoint r = closest_point_convex_polygon(p, verts, normal);
    expect_near(r.point, fan_closest(p, verts), 1e-9);
    expect_feature_consistent(r, p, verts, normal, 1e-9);
    ++counts[static_cast<int>(r.feature)];
    if (HasFailure()) {
      ADD_FAILURE() << "trial " << trial;
      return;
    }
  }
  for (int c : counts) EXPECT_GT(c, 100);
}

// --- rectangle ------------------------------------------------------------------------------

TEST(ClosestPointRectangle, AxisAlignedRegions) {
  const Vec3 corner{1, 2, 3}, ea{2, 0, 0}, eb{0, 0.5, 0};
  auto cp = [&](const Vec3& p) { return closest_point_rectangle(p, corner, ea, eb); };
  expect_result(cp({2, 2.25, 10}), {2, 2.25, 3}, Feature::face, 0);
  expect_result(cp({2, 2.25, -10}), {2, 2.25, 3}, Feature::face, 0);
  expect_result(cp({1.5, 0, 4}), {1.5, 2, 3}, Feature::edge, 0);
  expect_result(cp({5, 2.1, 3}), {3, 2.1, 3}, Feature::edge, 1);
  expect_result(cp({2.5, 9, 1}), {2.5, 2.5, 3}, Feature::edge, 2);
  expect_result(cp({-4, 2.4, 3}), {1, 2.4, 3}, Feature::edge, 3);
  expect_result(cp({0, 0, 0}), {1, 2, 3}, Feature::vertex, 0);
  expect_result(cp({4, 1, 3}), {3, 2, 3}, Feature::vertex, 1);
  expect_result(cp({4, 3, 7}), {3, 2.5, 3}, Feature::vertex, 2);
  expect_result(cp({0, 3, 3}), {1, 2.5, 3}, Feature::vertex, 3);
}

TEST(ClosestPointRectangle, RandomAgainstPolygonAndTriangles) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<Real> box(-1, 1);
  std::uniform_real_distribution<Real> len(0.05, 2);
  auto rv = [&] { return Vec3{box(rng), box(rng), box(rng)}; };
  int counts[3] = {0, 0, 0};
  for (int trial = 0; trial < 3000; ++trial) {
    const Vec3 corner = rv();
    const Vec3 ua = normalized(rv());
    const Vec3 ub = normalized(cross(ua, rv()));
    const Vec3 ea = len(rng) * ua, eb = len(rng) * ub;
    const std::vector<Vec3> verts{corner, corner + ea, corner + ea + eb, corner + eb};
    const Vec3 normal = normalized(cross(ea, eb));
    const Vec3 p = corner + 0.5 * (ea + eb) + 2 * rv();

    const ClosestPoint r = closest_point_rectangle(p, corner, ea, eb);
    const ClosestPoint poly = closest_point_convex_polygon(p, verts, normal);
    expect_near(r.point, poly.point, 1e-9);
    expect_near(r.point, fan_closest(p, verts), 1e-9);
    EXPECT_EQ(r.feature, poly.feature);
    EXPECT_EQ(r.index, poly.index);
    expect_feature_consistent(r, p, verts, normal, 1e-9);
    ++counts[static_cast<int>(r.feature)];
    if (HasFailure()) {
      ADD_FAILURE() << "trial " << trial;
      return;
    }
  }
  for (int c : counts) EXPECT_GT(c, 100);
}

}  // namespace
}  // namespace talus::geometry
