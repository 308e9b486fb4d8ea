#include "geometry/closest_point.hpp"

#include <algorithm>
#include <cstddef>
#include <initializer_list>

namespace talus::geometry {
namespace {

// Closest point on segment [s0, s1]; edge `edge`, end vertices `v0`, `v1`. A zero-length segment
// gives its start vertex.
ClosestPoint closest_on_segment(const Vec3& p, const Vec3& s0, const Vec3& s1, int edge, int v0, int v1) {
  const Vec3 e = s1 - s0;
  const Real len2 = norm2(e);
  const Real t = len2 > 0 ? dot(p - s0, e) / len2 : 0;
  if (t <= 0) return {s0, Feature::vertex, v0};
  if (t >= 1) return {s1, Feature::vertex, v1};
  return {s0 + t * e, Feature::edge, edge};
}

// Nearest of the three edges. Exact whenever p does not project strictly inside the triangle;
// the cold path for (near-)degenerate triangles where the barycentric division is unreliable.
ClosestPoint closest_on_triangle_edges(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  ClosestPoint best = closest_on_segment(p, a, b, 0, 0, 1);
  Real best_d2 = norm2(p - best.point);
  for (const ClosestPoint& cand :
       {closest_on_segment(p, b, c, 1, 1, 2), closest_on_segment(p, c, a, 2, 2, 0)}) {
    const Real d2 = norm2(p - cand.point);
    if (d2 < best_d2) {
      best = cand;
      best_d2 = d2;
    }
  }
  return best;
}

}  // namespace

// Voronoi-region tests of Ericson, Real-Time Collision Detection (2005), sec. 5.1.5: classify p
// against the vertex and edge regions with dot products only, project onto the face otherwise.
ClosestPoint closest_point_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a;
  const Vec3 ac = c - a;
  const Vec3 ap = p - a;
  const Real d1 = dot(ab, ap);
  const Real d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {a, Feature::vertex, 0};

  const Vec3 bp = p - b;
  const Real d3 = dot(ab, bp);
  const Real d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {b, Feature::vertex, 1};

  const Real vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const Real den = d1 - d3;  // = |ab|^2
    if (!(den > 0)) return closest_on_triangle_edges(p, a, b, c);
    return {a + (d1 / den) * ab, Feature::edge, 0};
  }

  const Vec3 cp = p - c;
  const Real d5 = dot(ab, cp);
  const Real d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {c, Feature::vertex, 2};

  const Real vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const Real den = d2 - d6;  // = |ac|^2
    if (!(den > 0)) return closest_on_triangle_edges(p, a, b, c);
    return {a + (d2 / den) * ac, Feature::edge, 2};
  }

  const Real va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const Real den = (d4 - d3) + (d5 - d6);  // = |bc|^2
    if (!(den > 0)) return closest_on_triangle_edges(p, a, b, c);
    return {b + ((d4 - d3) / den) * (c - b), Feature::edge, 1};
  }

  // Inside the face. Ericson returns a + (vb ab + vc ac) / (va + vb + vc), but on a sliver those
  // weights are differences of O(1) products over a tiny |ab x ac|^2 and lose most digits (an
  // in-plane error of 1e-6 for a 1e-6-thick triangle); projecting onto the plane keeps full
  // precision. Negative weights (rounding on a near-degenerate triangle) mean p is within
  // rounding of an edge.
  const Vec3 n = cross(ab, ac);
  const Real n2 = norm2(n);
  if (!(n2 > 0) || va < 0 || vb < 0 || vc < 0) return closest_on_triangle_edges(p, a, b, c);
  return {p - (dot(ap, n) / n2) * n, Feature::face, 0};
}

ClosestPoint closest_point_convex_polygon(const Vec3& p, std::span<const Vec3> vertices,
                                          const Vec3& unit_normal) {
  const std::size_t n = vertices.size();
  // Project onto the plane; the in-plane closest point is then the 3D closest point.
  const Vec3 q = p - dot(p - vertices[0], unit_normal) * unit_normal;

  // Inside a convex polygon iff q is on the same side of every edge (either winding).
  bool left = false;
  bool right = false;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& v0 = vertices[i];
    const Vec3& v1 = vertices[i + 1 == n ? 0 : i + 1];
    const Real side = dot(cross(v1 - v0, q - v0), unit_normal);
    left = left || side > 0;
    right = right || side < 0;
  }
  if (!(left && right)) return {q, Feature::face, 0};

  // Outside: the nearest boundary point over all edges.
  ClosestPoint best{vertices[0], Feature::vertex, 0};
  Real best_d2 = norm2(q - best.point);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = i + 1 == n ? 0 : i + 1;
    const ClosestPoint cand = closest_on_segment(q, vertices[i], vertices[j], static_cast<int>(i),
                                                 static_cast<int>(i), static_cast<int>(j));
    const Real d2 = norm2(q - cand.point);
    if (d2 < best_d2) {
      best = cand;
      best_d2 = d2;
    }
  }
  return best;
}

ClosestPoint closest_point_rectangle(const Vec3& p, const Vec3& corner, const Vec3& edge_a,
                                     const Vec3& edge_b) {
  // Perpendicular sides make the rectangle's coordinates independent: clamp each to [0, 1].
  const Vec3 d = p - corner;
  Real s = dot(d, edge_a) / norm2(edge_a);
  Real t = dot(d, edge_b) / norm2(edge_b);
  const int side_s = s < 0 ? -1 : (s > 1 ? 1 : 0);
  const int side_t = t < 0 ? -1 : (t > 1 ? 1 : 0);
  s = std::clamp(s, Real{0}, Real{1});
  t = std::clamp(t, Real{0}, Real{1});
  const Vec3 point = corner + s * edge_a + t * edge_b;

  if (side_s == 0 && side_t == 0) return {point, Feature::face, 0};
  if (side_t == 0) return {point, Feature::edge, side_s < 0 ? 3 : 1};
  if (side_s == 0) return {point, Feature::edge, side_t < 0 ? 0 : 2};
  // Corners in polygon order: (0,0)=0, (1,0)=1, (1,1)=2, (0,1)=3.
  const int vertex = side_t < 0 ? (side_s < 0 ? 0 : 1) : (side_s < 0 ? 3 : 2);
  return {point, Feature::vertex, vertex};
}

}  // namespace talus::geometry
