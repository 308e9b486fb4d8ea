#pragma once
/// A wall: an infinite plane, a bounded planar polygon (rectangle or convex polygon: a thin plate
/// touched on both faces, its edges and its corners) or a triangle mesh. Each wall has a name, a
/// material, and a time window in which it exists (the hopper gate is removed mid-run).
#include <limits>
#include <string>
#include <vector>

#include "core/types.hpp"
#include "core/vec3.hpp"
#include "geometry/closest_point.hpp"
#include "geometry/stl.hpp"
#include "geometry/triangle_grid.hpp"

namespace talus {

enum class WallShape : std::uint8_t { plane, rectangle, polygon, mesh };

/// Where a sphere touches one primitive of a wall.
struct WallTouch {
  Vec3 n;                                               // unit normal from the wall to the particle centre
  Real delta;                                           // overlap, m
  Vec3 point;                                           // closest point on the wall, m
  geometry::Feature feature = geometry::Feature::face;  // face, edge or vertex of the primitive
};

class Wall {
 public:
  static Wall plane(std::string name, MaterialIndex m, const Vec3& point, const Vec3& normal);
  static Wall rectangle(std::string name, MaterialIndex m, const Vec3& corner, const Vec3& edge_a,
                        const Vec3& edge_b);
  static Wall polygon(std::string name, MaterialIndex m, std::vector<Vec3> vertices);
  static Wall mesh(std::string name, MaterialIndex m, std::vector<geometry::Triangle> triangles);

  const std::string& name() const { return name_; }
  MaterialIndex material() const { return material_; }
  WallShape shape() const { return shape_; }
  std::size_t n_primitives() const { return shape_ == WallShape::mesh ? tris_.size() : 1; }

  void set_lifetime(Real add_time, Real remove_time) {
    add_time_ = add_time;
    remove_time_ = remove_time;
  }
  Real add_time() const { return add_time_; }
  Real remove_time() const { return remove_time_; }
  bool active_at(Real t) const { return t >= add_time_ && t < remove_time_; }

  /// Primitives within `reach` of x (candidates for contact until the next neighbour build).
  void candidates(const Vec3& x, Real reach, std::vector<std::uint32_t>& out) const;
  /// Contact of a sphere (centre x, radius r) with primitive `prim`; false when apart.
  bool touch(const Vec3& x, Real r, std::uint32_t prim, WallTouch& t) const;
  /// Distance from x to the wall (signed for a plane: negative behind it).
  Real distance(const Vec3& x) const;
  /// Squared distance from x to primitive `prim`, m^2.
  Real distance2(const Vec3& x, std::uint32_t prim) const;
  /// Whether mesh triangles `a` and `b` are neighbours that lie in (nearly) one plane: they share
  /// a vertex and their normals differ by less than kCoplanarDegrees (either winding). False for
  /// walls other than meshes.
  bool coplanar_neighbours(std::uint32_t a, std::uint32_t b) const;
  static constexpr Real kCoplanarDegrees = 1.0;
  /// The wall as planar polygons for pictures and VTK (a plane is drawn as a square of side `extent`).
  std::vector<std::vector<Vec3>> outline(Real extent) const;

 private:
  std::string name_;
  MaterialIndex material_ = 0;
  WallShape shape_ = WallShape::plane;
  Vec3 point_, normal_;                   // plane; also the unit normal of rectangle / polygon
  Vec3 corner_, edge_a_, edge_b_;         // rectangle
  std::vector<Vec3> vertices_;            // polygon
  std::vector<geometry::Triangle> tris_;  // mesh
  geometry::TriangleGrid grid_;
  Real add_time_ = -std::numeric_limits<Real>::infinity();
  Real remove_time_ = std::numeric_limits<Real>::infinity();
  geometry::ClosestPoint closest(const Vec3& x, std::uint32_t prim) const;
};

}  // namespace talus
