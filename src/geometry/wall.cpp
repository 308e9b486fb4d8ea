#include "geometry/wall.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "core/error.hpp"

namespace talus {

Wall Wall::plane(std::string name, MaterialIndex m, const Vec3& point, const Vec3& normal) {
  Wall w;
  w.name_ = std::move(name);
  w.material_ = m;
  w.shape_ = WallShape::plane;
  w.point_ = point;
  w.normal_ = normal / norm(normal);
  return w;
}

Wall Wall::rectangle(std::string name, MaterialIndex m, const Vec3& corner, const Vec3& edge_a,
                     const Vec3& edge_b) {
  Wall w;
  w.name_ = std::move(name);
  w.material_ = m;
  w.shape_ = WallShape::rectangle;
  w.corner_ = corner;
  w.edge_a_ = edge_a;
  w.edge_b_ = edge_b;
  const Vec3 c = cross(edge_a, edge_b);
  w.normal_ = c / norm(c);
  w.point_ = corner;
  return w;
}

Wall Wall::polygon(std::string name, MaterialIndex m, std::vector<Vec3> vertices) {
  Wall w;
  w.name_ = std::move(name);
  w.material_ = m;
  w.shape_ = WallShape::polygon;
  // Newell's normal: robust for any planar polygon
  Vec3 nrm{};
  for (std::size_t i = 0; i < vertices.size(); ++i)
    nrm += cross(vertices[i], vertices[(i + 1) % vertices.size()]);
  w.normal_ = nrm / norm(nrm);
  w.point_ = vertices.front();
  w.vertices_ = std::move(vertices);
  return w;
}

Wall Wall::mesh(std::string name, MaterialIndex m, std::vector<geometry::Triangle> triangles) {
  Wall w;
  w.name_ = std::move(name);
  w.material_ = m;
  w.shape_ = WallShape::mesh;
  w.tris_ = std::move(triangles);
  // Bin edge from the mean triangle size: a handful of triangles per bin.
  Real mean_edge = 0;
  for (const auto& t : w.tris_) mean_edge += norm(t.b - t.a) + norm(t.c - t.b) + norm(t.a - t.c);
  mean_edge /= static_cast<Real>(std::max<std::size_t>(1, 3 * w.tris_.size()));
  w.grid_.build(w.tris_, std::max(mean_edge, Real(1e-6)));
  return w;
}

geometry::ClosestPoint Wall::closest(const Vec3& x, std::uint32_t prim) const {
  switch (shape_) {
    case WallShape::rectangle:
      return geometry::closest_point_rectangle(x, corner_, edge_a_, edge_b_);
    case WallShape::polygon:
      return geometry::closest_point_convex_polygon(x, vertices_, normal_);
    case WallShape::mesh: {
      const auto& t = tris_[prim];
      return geometry::closest_point_triangle(x, t.a, t.b, t.c);
    }
    default:
      return {x - normal_ * dot(x - point_, normal_), geometry::Feature::face, 0};
  }
}

void Wall::candidates(const Vec3& x, Real reach, std::vector<std::uint32_t>& out) const {
  out.clear();
  if (shape_ == WallShape::mesh) {
    const Vec3 r{reach, reach, reach};
    grid_.query(x - r, x + r, out);
    std::erase_if(out, [&](std::uint32_t k) { return norm2(closest(x, k).point - x) >= reach * reach; });
    return;
  }
  if (shape_ == WallShape::plane) {
    if (dot(x - point_, normal_) < reach) out.push_back(0);
    return;
  }
  if (norm2(closest(x, 0).point - x) < reach * reach) out.push_back(0);
}

bool Wall::touch(const Vec3& x, Real r, std::uint32_t prim, WallTouch& t) const {
  if (shape_ == WallShape::plane) {
    // One-sided: the particle lives on the side the normal points to.
    const Real s = dot(x - point_, normal_);
    if (s >= r) return false;
    t.n = normal_;
    t.delta = r - s;
    t.point = x - normal_ * s;
    t.feature = geometry::Feature::face;
    return true;
  }
  const geometry::ClosestPoint cp = closest(x, prim);
  const Vec3 d = x - cp.point;
  const Real d2 = norm2(d);
  if (d2 >= r * r) return false;
  const Real dist = std::sqrt(d2);
  // A centre exactly on a plate: push along the plate normal (or the triangle's).
  if (dist > 0) {
    t.n = d / dist;
  } else if (shape_ == WallShape::mesh) {
    const auto& tri = tris_[prim];
    const Vec3 c = cross(tri.b - tri.a, tri.c - tri.a);
    t.n = c / norm(c);
  } else {
    t.n = normal_;
  }
  t.delta = r - dist;
  t.point = cp.point;
  t.feature = cp.feature;
  return true;
}

Real Wall::distance2(const Vec3& x, std::uint32_t prim) const {
  if (shape_ == WallShape::plane) {
    const Real s = dot(x - point_, normal_);
    return s * s;
  }
  return norm2(closest(x, prim).point - x);
}

bool Wall::coplanar_neighbours(std::uint32_t a, std::uint32_t b) const {
  if (shape_ != WallShape::mesh || a == b) return false;
  const geometry::Triangle &ta = tris_[a], &tb = tris_[b];
  bool shared = false;
  for (const Vec3& p : {ta.a, ta.b, ta.c})
    for (const Vec3& q : {tb.a, tb.b, tb.c}) shared = shared || p == q;
  if (!shared) return false;
  const Vec3 na = cross(ta.b - ta.a, ta.c - ta.a), nb = cross(tb.b - tb.a, tb.c - tb.a);
  // |cos| of the angle between the normals, either winding
  const Real c = std::abs(dot(na, nb)) / (norm(na) * norm(nb));
  return c >= std::cos(kCoplanarDegrees * std::numbers::pi / 180);
}

Real Wall::distance(const Vec3& x) const {
  if (shape_ == WallShape::plane) return dot(x - point_, normal_);
  Real best = std::numeric_limits<Real>::infinity();
  for (std::uint32_t k = 0; k < n_primitives(); ++k) best = std::min(best, norm(closest(x, k).point - x));
  return best;
}

std::vector<std::vector<Vec3>> Wall::outline(Real extent) const {
  switch (shape_) {
    case WallShape::rectangle:
      return {{corner_, corner_ + edge_a_, corner_ + edge_a_ + edge_b_, corner_ + edge_b_}};
    case WallShape::polygon:
      return {vertices_};
    case WallShape::mesh: {
      std::vector<std::vector<Vec3>> polys;
      for (const auto& t : tris_) polys.push_back({t.a, t.b, t.c});
      return polys;
    }
    default: {
      // a square of side `extent` centred on the plane's point
      Vec3 u = std::abs(normal_.x) < 0.9 ? cross(normal_, Vec3{1, 0, 0}) : cross(normal_, Vec3{0, 1, 0});
      u = u / norm(u);
      const Vec3 v = cross(normal_, u);
      const Real h = 0.5 * extent;
      return {
          {point_ - u * h - v * h, point_ + u * h - v * h, point_ + u * h + v * h, point_ - u * h + v * h}};
    }
  }
}

}  // namespace talus
