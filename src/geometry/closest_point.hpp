#pragma once
/// Closest points on the flat primitives walls are made of (triangles, convex polygons,
/// rectangles). Called per particle per step: no allocation, no exceptions.
#include <cstdint>
#include <span>

#include "core/types.hpp"
#include "core/vec3.hpp"

namespace talus::geometry {

/// Which part of a primitive the closest point lies on.
enum class Feature : std::uint8_t { face, edge, vertex };

/// A closest point and the feature it lies on.
struct ClosestPoint {
  Vec3 point;       // m
  Feature feature;  // face interior, an edge or a vertex
  int index;        // edge or vertex number within the primitive; 0 for face
};

/// Closest point on triangle (a, b, c) to p. Vertices are numbered a=0, b=1, c=2; edges are
/// numbered by their first vertex: ab=0, bc=1, ca=2. Points on a region boundary may be reported
/// as either adjacent feature. A zero-area triangle still gives the closest point on its edges.
ClosestPoint closest_point_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

/// Closest point on a convex planar polygon. `vertices` (at least 3, either winding) are in
/// order around the boundary; `unit_normal` is the plane's unit normal. Vertex i is vertices[i];
/// edge i runs from vertex i to vertex (i+1) mod n.
ClosestPoint closest_point_convex_polygon(const Vec3& p, std::span<const Vec3> vertices,
                                          const Vec3& unit_normal);

/// Closest point on the rectangle with a corner at `corner` and perpendicular sides `edge_a`,
/// `edge_b` (non-zero). Numbering is that of the polygon {corner, corner+edge_a,
/// corner+edge_a+edge_b, corner+edge_b}: edge 0 runs along edge_a from the corner, edge 3 back
/// along edge_b to it.
ClosestPoint closest_point_rectangle(const Vec3& p, const Vec3& corner, const Vec3& edge_a,
                                     const Vec3& edge_b);

}  // namespace talus::geometry
