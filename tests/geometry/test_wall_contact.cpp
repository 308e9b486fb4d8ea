// Sphere-wall contact geometry and dynamics: a bounded rectangle (both faces, edges, corners), STL
// meshes (one contact where a sphere touches several triangles at one point, or a face and the
// edge of its neighbour), walls that share an edge (one contact there, two in a concave corner),
// and walls that appear or vanish at their times.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "geometry/stl.hpp"
#include "support/dem.hpp"

namespace {

using namespace talus;
using namespace talus::test_support;

constexpr Real kR = 0.004, kRho = 2650, kKn = 1e4, kG = 9.81;

Real rest_overlap() { return sphere_mass(kR, kRho) * kG / kKn; }

/// A grain/wall pair with Hooke contact; walls have material index 1.
Scene wall_scene(Real e, Real mu) {
  Scene s;
  s.materials = {material("grain", kRho), material("wall")};
  s.contacts = {hooke("grain", "grain", kKn, e, mu), hooke("grain", "wall", kKn, e, mu)};
  s.settings.dt = hooke_contact_time(kKn, sphere_mass(kR, kRho), e) / 50;
  s.settings.skin = 0.3 * kR;
  return s;
}

// ---- rectangle: face, edge, corner
// -------------------------------------------------------------------

TEST(WallContact, RectangleFaceEdgeAndCorner) {
  const Wall plate = Wall::rectangle("plate", 0, {0, 0, 0}, {0.1, 0, 0}, {0, 0.05, 0});
  const Real r = 0.01;
  WallTouch t;
  // Either face of the thin plate.
  ASSERT_TRUE(plate.touch({0.05, 0.02, 0.008}, r, 0, t));
  EXPECT_NEAR(norm(t.n - Vec3{0, 0, 1}), 0, 1e-13);
  EXPECT_NEAR(t.delta, 0.002, 1e-13);
  ASSERT_TRUE(plate.touch({0.05, 0.02, -0.008}, r, 0, t));
  EXPECT_NEAR(norm(t.n - Vec3{0, 0, -1}), 0, 1e-13);
  EXPECT_NEAR(t.delta, 0.002, 1e-13);
  // The edge x = 0: normal from the edge point (0, 0.02, 0) to the centre.
  ASSERT_TRUE(plate.touch({-0.006, 0.02, 0.006}, r, 0, t));
  EXPECT_NEAR(norm(t.n - Vec3{-1, 0, 1} / std::sqrt(2.0)), 0, 1e-13);
  EXPECT_NEAR(t.delta, r - 0.006 * std::sqrt(2.0), 1e-13);
  EXPECT_NEAR(norm(t.point - Vec3{0, 0.02, 0}), 0, 1e-13);
  // The far edge y = 0.05, from below.
  ASSERT_TRUE(plate.touch({0.03, 0.053, -0.004}, r, 0, t));
  EXPECT_NEAR(norm(t.n - Vec3{0, 0.6, -0.8}), 0, 1e-13);
  EXPECT_NEAR(t.delta, r - 0.005, 1e-13);
  // The corner (0.1, 0, 0).
  ASSERT_TRUE(plate.touch({0.104, -0.004, 0.004}, r, 0, t));
  EXPECT_NEAR(norm(t.n - Vec3{1, -1, 1} / std::sqrt(3.0)), 0, 1e-13);
  EXPECT_NEAR(t.delta, r - 0.004 * std::sqrt(3.0), 1e-13);
  EXPECT_NEAR(norm(t.point - Vec3{0.1, 0, 0}), 0, 1e-13);
  // Apart: beyond a face, an edge and a corner.
  EXPECT_FALSE(plate.touch({0.05, 0.02, 0.0101}, r, 0, t));
  EXPECT_FALSE(plate.touch({-0.008, 0.02, 0.0061}, r, 0, t));
  EXPECT_FALSE(plate.touch({0.106, -0.006, 0.006}, r, 0, t));
}

/// A frictionless sphere starts at distance R + gap from a contact point along `n`, moving at
/// `v_normal` towards it plus `v_along` (perpendicular to n). Returns the final velocity.
Vec3 impact(Scene s, const Vec3& contact_point, const Vec3& n, Real v_normal, const Vec3& v_along) {
  const Real gap = 10.37 * v_normal * s.settings.dt;
  s.gravity = {};
  s.particles = {sphere(1, contact_point + n * (kR + gap), kR, kRho, 0, n * (-v_normal) + v_along)};
  auto sys = s.build();
  bool touched = false;
  for (int k = 0; k < 20000; ++k) {
    sys->step();
    if (sys->wall_contacts() > 0) touched = true;
    if (touched && sys->wall_contacts() == 0) break;
  }
  EXPECT_TRUE(touched);
  EXPECT_EQ(sys->wall_contacts(), 0u) << "the contact opened";
  return sys->particles().v[0];
}

TEST(WallContact, SphereHittingAPlateEdgeReboundsAlongTheEdgeNormal) {
  // Head-on onto the edge x = 0 of a thin plate in z = 0, at 45 degrees between its faces, with a
  // velocity component along the edge: frictionless, so the normal component comes back times e
  // and the component along the edge is kept; the same as an infinite plane with that normal.
  const Real e = 0.7, v = 0.5;
  const Vec3 n = Vec3{-1, 0, 1} / std::sqrt(2.0);
  const Vec3 along{0, 0.2, 0};
  Scene plate = wall_scene(e, 0.0);
  plate.walls = {Wall::rectangle("plate", 1, {0, -0.05, 0}, {0.1, 0, 0}, {0, 0.1, 0})};
  Scene plane = wall_scene(e, 0.0);
  plane.walls = {Wall::plane("plane", 1, {0, 0, 0}, n)};
  const Vec3 out_edge = impact(plate, {0, 0, 0}, n, v, along);
  const Vec3 out_plane = impact(plane, {0, 0, 0}, n, v, along);
  const Real e_edge = dot(out_edge, n) / v, e_plane = dot(out_plane, n) / v;
  expect_rel("plate edge: rebound e vs infinite plane", e_edge, e_plane, 1e-9);
  // docs/physics.md, "Time-step error of damped impacts": at tc/dt = 50 and e = 0.9 the error is
  // -4.4e-4; e = 0.7 lies between.
  expect_rel("plate edge: rebound e vs nominal (tc/dt = 50)", e_edge, e, 1e-2);
  expect_abs("plate edge: velocity along the edge kept (m/s)", norm(out_edge - n * dot(out_edge, n) - along),
             0, 1e-12);
}

// ---- STL meshes
// ----------------------------------------------------------------------------------------

std::string facet(const Vec3& a, const Vec3& b, const Vec3& c) {
  return fmt::format(
      "  facet normal 0 0 0\n    outer loop\n      vertex {} {} {}\n      vertex {} {} {}\n      "
      "vertex {} {} {}\n"
      "    endloop\n  endfacet\n",
      a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z);
}

/// Writes the facets as an ASCII STL and reads it back through the STL reader.
Wall mesh_wall(const TempDir& dir, const std::string& name, const std::vector<std::array<Vec3, 3>>& tris) {
  std::string text = "solid " + name + "\n";
  for (const auto& t : tris) text += facet(t[0], t[1], t[2]);
  text += "endsolid " + name + "\n";
  const auto path = dir / (name + ".stl");
  write_text(path, text);
  auto read = geometry::read_stl(path.string());
  EXPECT_EQ(read.size(), tris.size());
  return Wall::mesh(name, 1, std::move(read));
}

constexpr Real kH = 0.05;  // half side of the square meshes, m

/// A flat square [-H, H]^2 in z = 0 as two triangles split along the diagonal y = x.
Wall square2(const TempDir& dir) {
  return mesh_wall(dir, "square2",
                   {{Vec3{-kH, -kH, 0}, Vec3{kH, -kH, 0}, Vec3{kH, kH, 0}},
                    {Vec3{-kH, -kH, 0}, Vec3{kH, kH, 0}, Vec3{-kH, kH, 0}}});
}

/// The same square as four triangles around a vertex at the origin.
Wall fan4(const TempDir& dir) {
  const Vec3 o{0, 0, 0}, a{-kH, -kH, 0}, b{kH, -kH, 0}, c{kH, kH, 0}, d{-kH, kH, 0};
  return mesh_wall(dir, "fan4", {{o, a, b}, {o, b, c}, {o, c, d}, {o, d, a}});
}

/// The cube [0, a]^3, two triangles per face, outward winding.
Wall cube(const TempDir& dir, Real a) {
  std::vector<std::array<Vec3, 3>> t;
  auto quad = [&](Vec3 p, Vec3 q, Vec3 r, Vec3 s) {
    t.push_back({p, q, r});
    t.push_back({p, r, s});
  };
  const Vec3 v000{0, 0, 0}, v100{a, 0, 0}, v010{0, a, 0}, v110{a, a, 0};
  const Vec3 v001{0, 0, a}, v101{a, 0, a}, v011{0, a, a}, v111{a, a, a};
  quad(v000, v010, v110, v100);  // z = 0
  quad(v001, v101, v111, v011);  // z = a
  quad(v000, v100, v101, v001);  // y = 0
  quad(v010, v011, v111, v110);  // y = a
  quad(v000, v001, v011, v010);  // x = 0
  quad(v100, v110, v111, v101);  // x = a
  return mesh_wall(dir, "cube", t);
}

struct Resting {
  Vec3 force;  // total force on the sphere after setup (gravity included), N
  std::size_t contacts;
};

/// A sphere at rest at `x` (gravity along -z) touching `walls`: contacts and force after setup().
Resting resting_on(const std::vector<Wall>& walls, const Vec3& x) {
  Scene s = wall_scene(0.5, 0.5);
  s.box = Box{{-0.2, -0.2, -0.2}, {0.2, 0.2, 0.2}, {false, false, false}};
  s.walls = walls;
  s.particles = {sphere(1, x, kR, kRho)};
  auto sys = s.build();
  return {sys->particles().f[0], sys->wall_contacts()};
}
Resting resting_on(const Wall& wall, const Vec3& x) { return resting_on(std::vector<Wall>{wall}, x); }

TEST(WallContact, MeshSphereOnSharedEdgesAndVerticesTouchesOnce) {
  TempDir dir("wall_mesh");
  const Wall plane = Wall::plane("plane", 1, {0, 0, 0}, {0, 0, 1});
  const Wall sq = square2(dir), fan = fan4(dir);
  // At rest the overlap is 1.7e-4 R, so a sphere touches a neighbouring triangle's edge or vertex
  // only within sqrt(2 R delta) = 0.019 R of it: the "beside" cases sit that close.
  const Real z = kR - rest_overlap();
  const Resting ref = resting_on(plane, {0.01, 0.02, z});
  ASSERT_EQ(ref.contacts, 1u);
  ASSERT_LT(norm(ref.force), 1e-12) << "at rest at the equilibrium overlap";
  const struct {
    const char* what;
    const Wall* wall;
    Vec3 x;
  } cases[] = {
      {"square, face", &sq, {0.02, -0.01, z}},
      {"square, on the shared diagonal", &sq, {0.013, 0.013, z}},
      {"square, beside the diagonal (face of one, edge of the other)", &sq, {0.013 + 0.02 * kR, 0.013, z}},
      {"square, beside the diagonal on the other side", &sq, {0.013, 0.013 + 0.025 * kR, z}},
      {"square, on the corner vertex shared by both triangles", &sq, {kH, kH, z}},
      {"fan, on the vertex shared by four triangles", &fan, {0, 0, z}},
      {"fan, beside the vertex (faces and edges)", &fan, {0.01 * kR, 0.005 * kR, z}},
      {"fan, on an edge next to the vertex", &fan, {0.012 * kR, 0.012 * kR, z}},
  };
  for (const auto& c : cases) {
    const Resting r = resting_on(*c.wall, c.x);
    EXPECT_EQ(r.contacts, 1u) << c.what;
    EXPECT_LT(norm(r.force - ref.force), 1e-12 * sphere_mass(kR, kRho) * kG)
        << c.what << ": force (" << r.force.x << ", " << r.force.y << ", " << r.force.z << ") N";
  }
}

TEST(WallContact, MeshCubeEdgeAndVertex) {
  TempDir dir("wall_cube");
  const Real a = 0.04;
  const Wall box = cube(dir, a);
  const Real d = 0.7 * kR;  // centre distance from the edge or vertex
  const Real m = sphere_mass(kR, kRho);
  // Over the top edge y = 0, z = a (convex): one contact along the edge normal.
  {
    const Vec3 n = Vec3{0, -1, 1} / std::sqrt(2.0);
    const Resting r = resting_on(box, Vec3{0.6 * a, 0, a} + n * d);
    EXPECT_EQ(r.contacts, 1u) << "cube edge";
    const Vec3 f = r.force - Vec3{0, 0, -kG * m};
    EXPECT_NEAR(norm(f - n * (kKn * (kR - d))), 0, 1e-12) << "edge force k_n delta along the edge normal";
  }
  // Over the vertex (a, a, a): six triangles meet there, one contact.
  {
    const Vec3 n = Vec3{1, 1, 1} / std::sqrt(3.0);
    const Resting r = resting_on(box, Vec3{a, a, a} + n * d);
    EXPECT_EQ(r.contacts, 1u) << "cube vertex";
    const Vec3 f = r.force - Vec3{0, 0, -kG * m};
    EXPECT_NEAR(norm(f - n * (kKn * (kR - d))), 0, 1e-12) << "vertex force";
  }
  // On the top face, on its diagonal: one contact.
  {
    const Resting r = resting_on(box, Vec3{0.5 * a, 0.5 * a, a + kR - rest_overlap()});
    EXPECT_EQ(r.contacts, 1u) << "cube face diagonal";
    EXPECT_LT(norm(r.force), 1e-12);
  }
}

// ---- walls that meet: one contact where they share an edge or corner
// ---------------------------------------------------------

// The flume's barrier (x = 0, up to z = T) and its deflector (z = T, pointing upstream), two plates
// sharing the edge x = 0, z = T: on the convex side a sphere touches that edge once, with the
// force of one edge contact, k_n delta along the edge normal (as on the barrier alone); in the
// concave corner it touches both faces, two contacts, each k_n delta along its own normal.
TEST(WallContact, PlatesSharingAnEdgeTouchItOnceAndBothFacesOfTheCorner) {
  const Real T = 0.1, m = sphere_mass(kR, kRho);
  const Wall barrier = Wall::rectangle("barrier", 1, {0, -0.05, 0}, {0, 0, T}, {0, 0.1, 0});
  const Wall deflector = Wall::rectangle("deflector", 1, {0, -0.05, T}, {-0.05, 0, 0}, {0, 0.1, 0});
  const Real d = 0.7 * kR;
  const Vec3 n = Vec3{1, 0, 1} / std::sqrt(2.0);
  const Vec3 convex = Vec3{0, 0, T} + n * d;
  const Vec3 edge_force = n * (kKn * (kR - d));
  for (const auto& walls : {std::vector<Wall>{barrier}, std::vector<Wall>{barrier, deflector},
                            std::vector<Wall>{deflector, barrier}}) {
    const Resting r = resting_on(walls, convex);
    EXPECT_EQ(r.contacts, 1u) << walls.size() << " walls, convex edge";
    EXPECT_NEAR(norm(r.force - Vec3{0, 0, -kG * m} - edge_force), 0, 1e-12)
        << walls.size() << " walls: the edge force once, k_n delta along the edge normal";
  }
  // Beside the edge on the deflector's top: its face, and the barrier's edge point, which lies on
  // the deflector too (shared): one contact, the face's.
  {
    const Real dz = 0.8 * kR;
    const Resting r = resting_on({barrier, deflector}, Vec3{-0.01 * kR, 0, T + dz});
    EXPECT_EQ(r.contacts, 1u) << "deflector face beside the shared edge";
    EXPECT_NEAR(norm(r.force - Vec3{0, 0, -kG * m} - Vec3{0, 0, kKn * (kR - dz)}), 0, 1e-12);
  }
  // In the concave corner below the deflector and upstream of the barrier: both faces.
  {
    const Real dx = 0.8 * kR, dz = 0.9 * kR;
    const Resting r = resting_on({barrier, deflector}, Vec3{-dx, 0, T - dz});
    EXPECT_EQ(r.contacts, 2u) << "concave corner";
    const Vec3 faces{-kKn * (kR - dx), 0, -kKn * (kR - dz)};
    EXPECT_NEAR(norm(r.force - Vec3{0, 0, -kG * m} - faces), 0, 1e-12) << "both face forces";
  }
}

// Two meshes that share an edge: two squares side by side in z = 0, [-H, H] x [-H, H] and
// [H, 3H] x [-H, H]. A sphere resting on the shared edge x = H, or beside it, touches once, with
// the force of a sphere resting on a plane.
TEST(WallContact, MeshesSharingAnEdgeTouchItOnce) {
  TempDir dir("wall_two_meshes");
  const Wall left = square2(dir);
  const Wall right = mesh_wall(dir, "right",
                               {{Vec3{kH, -kH, 0}, Vec3{3 * kH, -kH, 0}, Vec3{3 * kH, kH, 0}},
                                {Vec3{kH, -kH, 0}, Vec3{3 * kH, kH, 0}, Vec3{kH, kH, 0}}});
  const Real z = kR - rest_overlap();
  const Resting ref = resting_on(Wall::plane("plane", 1, {0, 0, 0}, {0, 0, 1}), {0.01, 0.02, z});
  for (const Real dx : {0.0, 0.01 * kR, -0.01 * kR}) {
    const Resting r = resting_on({left, right}, {kH + dx, 0.01, z});
    EXPECT_EQ(r.contacts, 1u) << "shared edge, dx = " << dx;
    EXPECT_LT(norm(r.force - ref.force), 1e-12 * sphere_mass(kR, kRho) * kG) << "dx = " << dx;
  }
  // On the corner both meshes share: (H, H).
  const Resting c = resting_on({left, right}, {kH, kH, z});
  EXPECT_EQ(c.contacts, 1u) << "shared corner";
  EXPECT_LT(norm(c.force - ref.force), 1e-12 * sphere_mass(kR, kRho) * kG);
}

/// A sphere rolling from rest down `wall` (in z = 0) tilted by 20 degrees (gravity turned:
/// g (sin, 0, -cos)), friction 0.5, from x = -3 mm, y = -1 mm, after `steps` steps.
struct Rolled {
  Vec3 x, v, w;
};
Rolled roll_across(const Wall& wall, int steps) {
  Scene s = wall_scene(0.5, 0.5);
  s.box = Box{{-0.2, -0.2, -0.2}, {0.2, 0.2, 0.2}, {false, false, false}};
  const Real th = 20 * std::numbers::pi / 180;
  s.gravity = Vec3{std::sin(th), 0, -std::cos(th)} * kG;
  s.walls = {wall};
  const Real z = kR - sphere_mass(kR, kRho) * kG * std::cos(th) / kKn;
  s.particles = {sphere(1, {-0.003, -0.001, z}, kR, kRho)};
  auto sys = s.build();
  sys->advance(steps);
  const ParticleStore& ps = sys->particles();
  return {ps.x[0], ps.v[0], ps.omega[0]};
}

// Rolling down across the diagonal of a two-triangle square (y = x, crossed at x = -1 mm) goes as
// on one flat plate. Rolling without slip (mu = 0.5 > 2/7 tan 20 deg) needs a static friction
// force (2/7) m g sin(theta), held by the stretched tangential spring: the spring moves to the
// neighbouring triangle with the contact. Started again from zero it would let the sphere slip
// until it had stretched again (here some 2e-8 m along the slope, a million times the rounding
// that separates the mesh from the plate).
TEST(WallContact, RollingAcrossTwoTrianglesGoesAsOnOnePlate) {
  TempDir dir("wall_roll");
  const Wall sq = square2(dir);
  const Wall plate = Wall::rectangle("plate", 1, {-kH, -kH, 0}, {2 * kH, 0, 0}, {0, 2 * kH, 0});
  const Real dt = hooke_contact_time(kKn, sphere_mass(kR, kRho), 0.5) / 50;
  const int steps = static_cast<int>(0.06 / dt);  // 60 ms: about 5 mm down, across the diagonal
  const Rolled a = roll_across(sq, steps), b = roll_across(plate, steps);
  ASSERT_GT(a.x.x, a.x.y + 0.001) << "the sphere should have crossed the diagonal y = x";
  EXPECT_LT(norm(a.v - b.v), 1e-12) << "velocity: mesh " << a.v.x << " vs plate " << b.v.x << " m/s";
  EXPECT_LT(norm(a.w - b.w), 1e-9) << "spin: mesh " << a.w.y << " vs plate " << b.w.y << " rad/s";
  EXPECT_LT(norm(a.x - b.x), 1e-14) << "position";
}

TEST(WallContact, DropOnMeshReboundsLikeOnAPlane) {
  // Same approach, same entry phase: the mesh square (hit on a face and on the diagonal) must give
  // the infinite plane's rebound.
  TempDir dir("wall_drop");
  const Real e = 0.5, v = 0.8;
  const Vec3 up{0, 0, 1};
  Scene plane = wall_scene(e, 0.3);
  plane.walls = {Wall::plane("plane", 1, {0, 0, 0}, up)};
  const Real e_plane = dot(impact(plane, {0.01, -0.02, 0}, up, v, {}), up) / v;
  for (const Vec3& at : {Vec3{0.01, -0.02, 0}, Vec3{0.02, 0.02, 0}, Vec3{0.02 + 0.2 * kR, 0.02, 0}}) {
    Scene mesh = wall_scene(e, 0.3);
    mesh.walls = {square2(dir)};
    const Real e_mesh = dot(impact(mesh, at, up, v, {}), up) / v;
    expect_rel(fmt::format("mesh drop at ({}, {}): e vs plane", at.x, at.y), e_mesh, e_plane, 1e-12);
  }
  // docs/physics.md, "Time-step error of damped impacts": e = 0.5 at tc/dt = 50 is +1.4e-2 high
  // (first order in dt).
  expect_rel("plane drop: e vs nominal at tc/dt = 50", e_plane, e, 3 * 1.4e-2);
}

// ---- walls with a lifetime
// -------------------------------------------------------------------------------

TEST(WallContact, RemovedGateLetsTheSphereFall) {
  // A sphere rests on a rectangle gate; the gate is removed at 0.05 s. Before: at rest. After: free
  // fall from rest, z = z0 - g (t - t_r)^2 / 2 (velocity Verlet is exact for constant force).
  Scene s = wall_scene(0.5, 0.5);
  Wall gate = Wall::rectangle("gate", 1, {-0.02, -0.02, 0}, {0.04, 0, 0}, {0, 0.04, 0});
  const Real t_remove = 0.05;
  gate.set_lifetime(-std::numeric_limits<Real>::infinity(), t_remove);
  s.walls = {gate};
  const Real z0 = kR - rest_overlap();
  s.particles = {sphere(1, {0, 0, z0}, kR, kRho)};
  auto sys = s.build();
  const Real dt = sys->dt();
  Real drift_before = 0;
  while (sys->time() < t_remove - 0.5 * dt) {
    sys->step();
    drift_before = std::max(drift_before, std::abs(sys->particles().x[0].z - z0));
  }
  EXPECT_EQ(sys->wall_contacts(), 1u);
  expect_abs("gate: sphere at rest before the removal (m)", drift_before, 0, 1e-9);
  const Real t_open = sys->time() + dt;  // the first step whose end time is past remove_time
  while (sys->time() < t_remove + 0.05) sys->step();
  EXPECT_EQ(sys->wall_contacts(), 0u);
  const Real fall = 0.5 * kG * (sys->time() - t_open) * (sys->time() - t_open);
  expect_rel("gate: free fall after the removal", z0 - sys->particles().x[0].z, fall, 4 * dt / 0.05);
}

TEST(WallContact, AddedShelfCatchesOnlyWhatArrivesAfterItsAddTime) {
  // A shelf (rectangle in z = 0) appears at 0.2 s. Sphere 1 falls from 5 cm and passes z = 0 at
  // 0.10 s, before the shelf exists; sphere 2 falls from 30 cm, reaches it at 0.247 s and bounces.
  Scene s = wall_scene(0.5, 0.0);
  Wall shelf = Wall::rectangle("shelf", 1, {-0.1, -0.1, 0}, {0.2, 0, 0}, {0, 0.2, 0});
  shelf.set_lifetime(0.2, std::numeric_limits<Real>::infinity());
  s.walls = {shelf};
  s.particles = {sphere(1, {-0.05, 0, 0.05 + kR}, kR, kRho), sphere(2, {0.05, 0, 0.3 + kR}, kR, kRho)};
  auto sys = s.build();
  Real v2_rebound = 0;
  bool touched = false;
  std::size_t contacts_before = 0;
  while (sys->time() < 0.32) {
    sys->step();
    if (sys->time() < 0.2) contacts_before += sys->wall_contacts();
    const ParticleStore& ps = sys->particles();
    if (sys->wall_contacts() > 0) touched = true;
    if (touched && v2_rebound == 0 && sys->wall_contacts() == 0) v2_rebound = ps.v[index_of(ps, 2)].z;
  }
  const ParticleStore& ps = sys->particles();
  EXPECT_EQ(contacts_before, 0u);
  EXPECT_LT(ps.x[index_of(ps, 1)].z, -0.2) << "sphere 1 fell through where the shelf would be";
  const Real v_impact = std::sqrt(2 * kG * 0.3);
  // Rebound close to e v_impact (dt = tc/50: e within 3 x 1.4e-2).
  expect_rel("shelf added: sphere 2 rebounds at e v_impact", v2_rebound, 0.5 * v_impact, 0.05);
  EXPECT_GT(ps.x[index_of(ps, 2)].z, 0.0) << "sphere 2 stays above the shelf";
}

}  // namespace
