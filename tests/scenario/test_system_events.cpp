// Scheduled events and boundaries of a System: gravity that turns (ramped) and jumps at its
// configured times; particles leaving through an open (non-periodic) face, removed and counted
// with the mass balance exact; fixed (glued) particles that never move yet collide.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "io/config.hpp"
#include "scenario/build.hpp"
#include "scenario/runner.hpp"
#include "support/configs.hpp"
#include "support/dem.hpp"

namespace {

using namespace talus;
using namespace talus::test_support;

// Vertical gravity; at 0.1 s it turns over 0.05 s to 25 degrees from the vertical (same
// magnitude), at 0.3 s it jumps to a weaker horizontal one.
std::string gravity_config() {
  toml::Config c = toml::granular({.wall = ""});
  c.set("simulation.duration", 0.4).set("simulation.time_step", 2e-5);
  c.domain({-10, -10, -10}, {10, 10, 10}).set("gravity.vector", Vec3{0, 0, -9.81});
  c.add(toml::Table("gravity.change", true,
                    {{"time", 0.1},
                     {"vector", Vec3{4.145885147676262, 0.0, -8.890879390829536}},
                     {"ramp_duration", 0.05}}));
  c.add(toml::Table("gravity.change", true, {{"time", 0.3}, {"vector", Vec3{0, 2, 0}}}));
  c.add(toml::insert("one", "random", "grain", {-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01})
            .set("count", 1)
            .set("radius", 0.004));
  return c.text();
}

TEST(SystemEvents, GravityRampTurnsAtConfiguredTimesKeepingItsMagnitude) {
  const auto cfg = config::load_config_string(gravity_config(), "<gravity>");
  auto built = build_system(cfg);
  System& sys = *built.system;
  const GravitySchedule& g = sys.gravity();
  const Vec3 g0{0, 0, -9.81}, g1{4.145885147676262, 0, -8.890879390829536}, g2{0, 2, 0};
  const Real mag = norm(g0);
  ASSERT_NEAR(norm(g1), mag, 1e-13);
  const Real total = std::acos(dot(g0, g1) / (norm(g0) * norm(g1)));
  EXPECT_NEAR(total * 180 / std::numbers::pi, 25.0, 1e-4);
  // Before the ramp, and exactly at its start.
  EXPECT_EQ(g.at(0.0), g0);
  EXPECT_EQ(g.at(0.0999999), g0);
  EXPECT_NEAR(norm(g.at(0.1) - g0), 0, 1e-14 * mag);
  // During: the direction turns at a constant rate in the plane of g0 and g1.
  const Vec3 u = g0 / norm(g0);
  Vec3 w = g1 - u * dot(g1, u);
  w = w / norm(w);
  for (const Real s : {0.1, 0.25, 0.5, 0.75, 0.9}) {
    const Vec3 got = g.at(0.1 + s * 0.05);
    const Real mag_expected = mag + (norm(g1) - mag) * s;
    const Vec3 expected = (u * std::cos(s * total) + w * std::sin(s * total)) * mag_expected;
    EXPECT_NEAR(norm(got - expected), 0, 1e-12 * mag) << "fraction " << s;
    EXPECT_NEAR(norm(got), mag_expected, 1e-12 * mag) << "magnitude at fraction " << s;
  }
  // After the ramp, up to the jump, then the new vector at once.
  EXPECT_NEAR(norm(g.at(0.15) - g1), 0, 1e-14 * mag);  // 0.1 + 0.05 rounds just above 0.15
  EXPECT_EQ(g.at(0.16), g1);
  EXPECT_EQ(g.at(0.2999999), g1);
  EXPECT_EQ(g.at(0.3), g2);
  EXPECT_EQ(g.at(5.0), g2);

  // A free particle integrates that gravity: v(t) = integral of g (velocity Verlet is the
  // trapezoid rule here, second order through the ramp). The turn at rate Omega = total / T:
  // integral over the ramp = |g| T / total [sin(total) u + (1 - cos(total)) w].
  sys.setup();
  const Vec3 v0 = sys.particles().v[0];
  const Real dt = sys.dt();
  while (sys.time() < 0.29 - 0.5 * dt) sys.step();
  const Real T = 0.05;
  const Vec3 ramp = (u * std::sin(total) + w * (1 - std::cos(total))) * (mag * T / total);
  const Vec3 at_029 = v0 + g0 * 0.1 + ramp + g1 * 0.14;
  expect_abs("gravity ramp: velocity of a free particle at 0.29 s (m/s)", norm(sys.particles().v[0] - at_029),
             0, 1e-7);
  // The jump at 0.3 s falls on a step boundary; velocity Verlet averages the force over that
  // step, so up to half a step of the jump, dt |g2 - g1| / 2, is unavoidable.
  while (sys.time() < 0.35 - 0.5 * dt) sys.step();
  const Vec3 at_035 = at_029 + g1 * 0.01 + g2 * 0.05;
  expect_abs("gravity jump: velocity of a free particle at 0.35 s (m/s)", norm(sys.particles().v[0] - at_035),
             0, 0.5 * dt * norm(g2 - g1) * 1.01 + 1e-7);
}

// 200 spheres thrown out of a closed-free box: every face open, no walls, no periodic axis.
std::string leak_config() {
  toml::Config c = toml::granular({.wall = "", .kn = 1e3});
  c.contact("grain", "grain").set("friction", 0.3);
  c.set("simulation.duration", 0.25).set("simulation.time_step", 2e-5);
  c.domain({-0.05, -0.05, -0.05}, {0.05, 0.05, 0.05});
  c.add(toml::insert("cloud", "random", "grain", {-0.04, -0.04, -0.02}, {0.0, 0.04, 0.04})
            .set("count", 150)
            .set("radius_min", 0.0015)
            .set("radius_max", 0.003)
            .set("velocity", Vec3{0.3, 0.0, 0.2}));
  c.add(toml::insert("second", "random", "grain", {0.005, -0.04, -0.02}, {0.04, 0.04, 0.04})
            .set("count", 50)
            .set("radius", 0.002)
            .set("velocity", Vec3{-0.5, 0.1, 0.5}));
  c.set("output.interval", 0.01);
  return c.text();
}

TEST(SystemEvents, ParticlesLeavingTheBoxAreRemovedAndCounted) {
  const auto cfg = config::load_config_string(leak_config(), "<leak>");
  auto built = build_system(cfg);
  System& sys = *built.system;
  sys.setup();
  const Real mass_in = sys.particles().owned_mass();
  const std::size_t n_in = sys.particles().n_owned();
  ASSERT_EQ(n_in, 200u);
  EXPECT_NEAR(mass_in, built.derived.total_mass, 1e-13 * mass_in);  // summed in another order
  std::size_t checks = 0, contacts = 0;
  bool partial = false;
  while (sys.time() < 0.25) {
    sys.step();
    contacts += sys.pair_contacts();
    const ParticleStore& ps = sys.particles();
    // Removal happens at neighbour rebuilds; every particle still owned is inside the box or
    // within half a skin of it.
    EXPECT_EQ(ps.n_owned() + sys.removed_count(), n_in);
    const Real balance = ps.owned_mass() + sys.removed_mass();
    if (std::abs(balance - mass_in) > 1e-14 * mass_in)
      ADD_FAILURE() << "t = " << sys.time() << ": mass present + removed = " << balance << " kg, in "
                    << mass_in;
    if (sys.removed_count() > 0 && ps.n_owned() > 0) partial = true;
    ++checks;
  }
  EXPECT_TRUE(partial);
  EXPECT_GT(contacts, 0u) << "the cloud collides on its way out";
  EXPECT_EQ(sys.particles().n_owned(), 0u) << "gravity carries every particle out of the bottom";
  EXPECT_EQ(sys.removed_count(), n_in);
  expect_rel("leaving the box: removed mass = mass in", sys.removed_mass(), mass_in, 1e-14);

  // The runner reports the same balance.
  TempDir tmp("leak");
  RunOptions opt;
  opt.out_dir = tmp.path();
  opt.progress = false;
  const auto summary = run_simulation(cfg, opt);
  EXPECT_EQ(summary["removed"].get<std::size_t>(), n_in);
  EXPECT_EQ(summary["particles"].get<std::size_t>(), 0u);
  EXPECT_NEAR(summary["mass_present_kg"].get<double>() + summary["removed_mass_kg"].get<double>(),
              summary["mass_in_kg"].get<double>(), 1e-14 * mass_in);
  EXPECT_NEAR(summary["mass_in_kg"].get<double>(), mass_in, 1e-13 * mass_in);
}

// ---- fixed particles
// -----------------------------------------------------------------------------

constexpr Real kR = 0.004, kRho = 2650, kKn = 1e4;

TEST(SystemEvents, FixedSphereNeverMovesButBouncesAFallingOne) {
  // Sphere 2 falls onto glued sphere 1 (head-on, frictionless); a glued sphere is immovable, so
  // the rebound is that of the same impact on a plane wall: e, to round-off, when both start at
  // the same distance from contact.
  const Real e = 0.5;
  Scene s;
  s.materials = {material("grain", kRho), material("wall")};
  s.contacts = {hooke("grain", "grain", kKn, e, 0.0), hooke("grain", "wall", kKn, e, 0.0)};
  s.box = Box{{-0.1, -0.1, -0.1}, {0.1, 0.1, 0.2}, {false, false, false}};
  const Real m = sphere_mass(kR, kRho);
  s.settings.dt = hooke_contact_time(kKn, m, e) / 50;
  s.settings.skin = 0.3 * kR;
  const Real v = 0.6, gap = 10.37 * v * s.settings.dt;
  s.gravity = {};
  Scene glued = s, plane = s;
  glued.particles = {sphere(1, {0, 0, 0}, kR, kRho, 0, {0, 0, 0}, {0, 0, 0}, true),
                     sphere(2, {0, 0, 2 * kR + gap}, kR, kRho, 0, {0, 0, -v})};
  plane.walls = {Wall::plane("floor", 1, {0, 0, kR}, {0, 0, 1})};
  plane.particles = {sphere(2, {0, 0, 2 * kR + gap}, kR, kRho, 0, {0, 0, -v})};
  auto a = glued.build();
  auto b = plane.build();
  const ParticleStore& pa = a->particles();
  const Vec3 x1 = pa.x[index_of(pa, 1)];
  std::size_t contact_steps = 0;
  for (int k = 0; k < 400; ++k) {
    a->step();
    b->step();
    contact_steps += a->pair_contacts();
    const std::size_t i1 = index_of(pa, 1);
    ASSERT_EQ(pa.x[i1], x1) << "the glued sphere moved at step " << k;
    ASSERT_EQ(pa.v[i1], Vec3{});
    ASSERT_EQ(pa.omega[i1], Vec3{});
  }
  EXPECT_GT(contact_steps, 20u);
  EXPECT_EQ(a->pair_contacts(), 0u);
  const Real e_glued = pa.v[index_of(pa, 2)].z / v;
  const Real e_plane = b->particles().v[0].z / v;
  expect_rel("glued sphere: rebound e vs plane wall", e_glued, e_plane, 1e-9);
  // Velocity Verlet with the damping at the half-step velocity is first order in dt: the error in
  // e = 0.5 at t_c/dt = 50 is +1.4e-2 (docs/verification.md R6); 3 times that.
  expect_rel("glued sphere: rebound e vs nominal", e_glued, e, 4.2e-2);
  // Fixed particles carry no kinetic energy.
  EXPECT_NEAR(a->kinetic_energy().translational, 0.5 * m * norm2(pa.v[index_of(pa, 2)]), 1e-18);
}

}  // namespace
