// Invariants of a two-body contact (docs/verification.md R7): linear and angular momentum with
// every contact force on (friction, damping, CDT rolling resistance), energy of an elastic
// frictionless impact (the velocity-Verlet error of docs/verification.md R6), and time
// reversibility. These are self-referential properties: talus is compared with its own initial
// state.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "physics/collision.hpp"
#include "support/dem.hpp"

namespace talus::physics_test {
namespace {

constexpr Real pi = std::numbers::pi;

using test_support::material;  // (name, density, Young's modulus, Poisson ratio)

// Two unlike spheres, a (sand-like: 2650 kg/m^3, 70 GPa, nu = 0.3) and b (steel-like: 7800 kg/m^3,
// 200 GPa, nu = 0.28), with the given normal law, restitution e and friction mu.
ContactModel unlike_pair(config::NormalModel normal, Real e, Real mu) {
  ContactModel m;
  m.sphere = material("a", 2650, 7e10, 0.3);
  m.other = material("b", 7800, 2e11, 0.28);
  m.pair.normal = normal;
  m.pair.restitution = e;
  m.pair.friction = mu;
  return m;
}

// Two unlike spheres (4 mm sand-like, 3 mm steel-like), Hertz from the moduli, restitution 0.5,
// friction 0.5 with the tangential dashpot, CDT rolling resistance mu_r = 0.1: every force and
// torque of a pair contact is on.
ContactModel dissipative_pair() {
  ContactModel m = unlike_pair(config::NormalModel::hertz, 0.5, 0.5);
  m.pair.rolling = config::RollingModel::cdt;
  m.pair.rolling_friction = 0.1;
  return m;
}

// An oblique (40 deg), spinning, drifting impact: the contact both sticks and slides, and the
// relative rolling velocity is not zero, so CDT acts.
Impact spinning_oblique_impact() {
  Impact imp;
  imp.speed = 1.5;
  imp.angle = 40 * pi / 180;
  imp.omega_a = {120, -300, 40};
  imp.omega_b = {-250, 80, -60};
  imp.drift = {0.3, -0.2, 0.1};
  return imp;
}

constexpr Real kRa = 0.004, kRb = 0.003;

TEST(Conservation, LinearAndAngularMomentumOfAPairContact) {
  const ContactModel model = dissipative_pair();
  const Impact imp = spinning_oblique_impact();
  RunOptions opt;
  opt.dt = 2e-8;  // t_c ~ 14 us at 1.5 m/s: t_c/dt ~ 700

  Vec3 p0{}, l0{};
  Real p_scale = 0, l_scale = 0, p_err = 0, l_err = 0, wrong_lever = 0;
  bool first = true;
  auto observe = [&](const CollisionRig& rig) {
    if (first) {
      // The first step ends before the contact closes: the state is the initial one.
      p0 = rig.momentum();
      l0 = rig.angular_momentum();
      for (std::uint32_t id : {0u, 1u}) {
        p_scale += rig.mass(id) * norm(rig.v(id));
        l_scale += norm(cross(rig.x(id), rig.v(id) * rig.mass(id))) + rig.inertia(id) * norm(rig.omega(id));
      }
      first = false;
    }
    p_err = std::max(p_err, norm(rig.momentum() - p0));
    l_err = std::max(l_err, norm(rig.angular_momentum() - l0));
    // With the particle radii as lever arms (instead of R - delta/2), each step would add
    // dt * delta * |n x F_t| of spurious angular momentum: the size of the error this test catches.
    const Vec3 d = rig.x(0) - rig.x(1);
    const Real dist = norm(d);
    const Real delta = kRa + kRb - dist;
    if (delta > 0) {
      const Vec3 n = d * (1.0 / dist);
      const Vec3 f = rig.force(0);
      wrong_lever += opt.dt * delta * norm(cross(n, f - n * dot(f, n)));
    }
  };
  const CollisionResult r = collide_two(model, kRa, kRb, imp, opt, observe);
  // The contact did all it can: slid, stuck, rolled.
  EXPECT_GT(r.sliding_steps, 0);
  EXPECT_GT(r.below_limit_steps, 0);
  EXPECT_LT(r.restitution, 0.6);
  // Round-off only: ~1e-16 per step over ~800 steps; 1e-12 relative to sum m |v| and to
  // sum (|x x m v| + I |w|).
  expect_abs("pair momentum drift / sum m|v|", p_err / p_scale, 0, 1e-12);
  expect_abs("pair angular momentum drift / scale", l_err / l_scale, 0, 1e-12);
  // The check is sensitive: with the particle radius as the lever, L drifts by O(delta/R), > 1e-6
  // relative here.
  EXPECT_GT(wrong_lever / l_scale, 1e-6);
}

// The lever arm of the tangential force at a wall is the LIGGGHTS contact radius R - delta/2
// (LIGGGHTS tangential_model_history.h, docs/verification.md R1; the pair version is pinned by the
// angular-momentum test above). In an oblique sliding impact the spin gained must equal the angular
// impulse sum dt (R - delta_k/2) F_t,k of the forces the sphere felt (its linear momentum change,
// sum dt F_t,k, is the check that every force was seen): I dw = -sum dt (R - delta/2) F_x to
// round-off, while the particle radius as the lever would be ~1e-3 off for this impact (Al oxide,
// 2.5 mm, 3.9 m/s at 45 deg).
TEST(Conservation, WallTangentialLeverArmIsRMinusHalfOverlap) {
  ContactModel m;
  m.sphere = material("al_oxide", 4000, 3.8e11, 0.23);
  m.pair.normal = config::NormalModel::hertz;
  m.pair.restitution = 0.9;
  m.pair.friction = 0.1;
  constexpr Real r = 0.0025;
  RunOptions opt;
  opt.dt = 6e-9;
  Real impulse = 0, angular_impulse = 0;
  const CollisionResult res =
      collide_wall(m, r, Impact{3.9, 45 * pi / 180, {}, {}, {}}, opt, [&](const CollisionRig& rig) {
        const Real delta = r - rig.x(0).z;
        if (delta <= 0) return;
        const Real fx = rig.force(0).x;
        impulse += opt.dt * fx;
        angular_impulse += opt.dt * (r - 0.5 * delta) * fx;
      });
  const Real mass = res.mass_a, inertia = 0.4 * mass * r * r;
  expect_rel("wall contact m dv_x / sum dt F_x", mass * (res.v_a.x - res.v_a0.x), impulse, 1e-9);
  expect_rel("wall contact I dw_y / -sum dt (R - delta/2) F_x", inertia * (res.omega_a.y - res.omega_a0.y),
             -angular_impulse, 1e-9);
  EXPECT_GT(std::abs(angular_impulse / (r * impulse) - 1), 1e-4);
}

// Energy of an elastic, frictionless impact: e = 1, mu = 0, no rolling resistance. Velocity Verlet
// is second order; over one impact its relative kinetic-energy error is -1.7e-4 (t_c/dt = 20) and
// -1.3e-6 (100) for the linear law, -4.2e-4 and -7.1e-6 for Hertz (docs/verification.md R6); the
// error depends on the entry phase, so the bound is 3x those magnitudes. The error is taken
// relative to the energy of the normal relative motion, 1/2 m* v_n^2 (drift, tangential motion and
// spin do not take part in a frictionless impact).
TEST(Conservation, KineticEnergyOfAnElasticFrictionlessImpact) {
  struct Law {
    const char* name;
    bool hertz;
    Real err20, err100;
  };
  for (const Law law : {Law{"hooke", false, 1.7e-4, 1.3e-6}, Law{"hertz", true, 4.2e-4, 7.1e-6}}) {
    ContactModel m =
        unlike_pair(law.hertz ? config::NormalModel::hertz : config::NormalModel::hooke, 1.0, 0.0);
    if (!law.hertz) m.pair.normal_stiffness = 1e6;
    Impact imp = spinning_oblique_impact();
    imp.angle = 25 * pi / 180;
    for (const bool wall : {false, true}) {
      const Real ma = sphere_mass(kRa, 2650), mb = sphere_mass(kRb, 7800);
      const Real mstar = wall ? ma : ma * mb / (ma + mb);
      const Real vn = imp.speed * std::cos(imp.angle);
      // The contact time of this very impact, measured at a fine step (only sets dt).
      RunOptions fine;
      fine.dt = 1e-8;
      const Real tc =
          wall ? collide_wall(m, kRa, imp, fine).duration : collide_two(m, kRa, kRb, imp, fine).duration;
      for (const auto& [steps, table] : {std::pair{20.0, law.err20}, std::pair{100.0, law.err100}}) {
        RunOptions opt;
        opt.dt = tc / steps;
        const CollisionResult r = wall ? collide_wall(m, kRa, imp, opt) : collide_two(m, kRa, kRb, imp, opt);
        auto ke = [&](const Vec3& va, const Vec3& wa, const Vec3& vb, const Vec3& wb) {
          Real e = 0.5 * ma * norm2(va) + 0.5 * 0.4 * ma * kRa * kRa * norm2(wa);
          if (!wall) e += 0.5 * mb * norm2(vb) + 0.5 * 0.4 * mb * kRb * kRb * norm2(wb);
          return e;
        };
        const Real e0 = ke(r.v_a0, r.omega_a0, r.v_b0, r.omega_b0);
        const Real e1 = ke(r.v_a, r.omega_a, r.v_b, r.omega_b);
        char what[80];
        std::snprintf(what, sizeof what, "%s %s tc/dt=%.0f dE/(m* v_n^2/2)", law.name, wall ? "pw" : "pp",
                      steps);
        expect_abs(what, (e1 - e0) / (0.5 * mstar * vn * vn), 0, 3 * table);
        // Without friction the spin is untouched.
        EXPECT_NEAR(norm(r.omega_a - r.omega_a0), 0, 1e-12 * norm(r.omega_a0));
      }
    }
  }
}

// During a linear elastic contact, velocity Verlet conserves 1/2 m* v^2 + 1/2 k x^2 (1 - (w
// dt)^2/4) exactly, so the plain energy 1/2 m* v^2 + 1/2 k x^2 oscillates by at most (w0 dt)^2/4 of
// the impact energy (w0 = sqrt(k/m*)) [DER]. Checked at t_c/dt = 50 with 10 % margin (the entry
// into the contact perturbs the invariant slightly); the bound also catches an elastic force that
// is not k delta or a force applied with the wrong half-step.
TEST(Conservation, EnergyDuringALinearContactStaysWithinTheVerletBound) {
  ContactModel m;
  m.sphere = material("a", 2650, 7e10, 0.3);
  m.pair.normal = config::NormalModel::hooke;
  m.pair.normal_stiffness = 1e6;
  m.pair.restitution = 1.0;
  m.pair.friction = 0.0;
  const Real mass = sphere_mass(kRa, 2650);
  const Real w0 = std::sqrt(1e6 / mass);
  RunOptions opt;
  opt.dt = pi / w0 / 50;
  const Real v = 1.0;
  Real e_dev = 0, e_max_seen = 0;
  const CollisionResult r = collide_wall(m, kRa, Impact{v, 0, {}, {}, {}}, opt, [&](const CollisionRig& rig) {
    const Real delta = std::max(0.0, kRa - rig.x(0).z);
    const Real e = 0.5 * mass * norm2(rig.v(0)) + 0.5 * 1e6 * delta * delta;
    e_dev = std::max(e_dev, std::abs(e / (0.5 * mass * v * v) - 1));
    e_max_seen = std::max(e_max_seen, delta);
  });
  ASSERT_GT(r.contact_steps, 40);
  const Real bound = (w0 * opt.dt) * (w0 * opt.dt) / 4;
  expect_abs("hooke in-contact energy deviation / (m v^2/2)", e_dev, 0, 1.1 * bound);
  // ... and the oscillation is really there (the bound is not vacuous): at least half of it.
  EXPECT_GT(e_dev, 0.5 * bound);
}

// Time reversibility (docs/verification.md R7): conservative forces only (elastic Hertz, mu = 0, so
// the tangential spring stays empty, no rolling resistance). Two spheres and a plane: a hits b, b
// hits the wall; after N = 1e4 steps negate v and w and run N steps: velocity Verlet retraces the
// trajectory up to round-off, so positions return to within 1e-10 of the distance travelled.
TEST(Conservation, TimeReversibilityOfElasticFrictionlessContacts) {
  const ContactModel m = unlike_pair(config::NormalModel::hertz, 1.0, 0.0);
  std::vector<ParticleInit> s(2);
  s[0].id = ParticleId{0};
  s[0].position = {0.0011, 0.0004, 0.01013};  // above b, off-centre, 0.2 mm apart
  s[0].velocity = {-0.2, 0.05, -1.0};
  s[0].angular_velocity = {30, -50, 10};
  s[0].radius = kRa;
  s[0].material = 0;
  s[1].id = ParticleId{1};
  s[1].position = {0, 0, kRb + 3e-5};  // 30 um above the wall
  s[1].velocity = {0.1, 0, -0.1};
  s[1].angular_velocity = {-20, 0, 70};
  s[1].radius = kRb;
  s[1].material = 1;
  CollisionRig rig(m, s, WallGeometry::plane, 1e-7);  // t_c ~ 15 us: t_c/dt ~ 150
  constexpr int n = 10000;
  std::size_t pair_contact_steps = 0, wall_contact_steps = 0;
  for (int k = 0; k < n; ++k) {
    rig.system().step();
    pair_contact_steps += rig.system().pair_contacts();
    wall_contact_steps += rig.system().wall_contacts();
  }
  ASSERT_GT(pair_contact_steps, 50u);  // both contacts happened, fully resolved
  ASSERT_GT(wall_contact_steps, 50u);
  Real travelled = 0;
  for (std::uint32_t id : {0u, 1u}) travelled = std::max(travelled, norm(rig.x(id) - s[id].position));
  auto& ps = rig.system().particles();
  for (std::size_t i = 0; i < ps.n_owned(); ++i) {
    ps.v[i] = -ps.v[i];
    ps.omega[i] = -ps.omega[i];
  }
  for (int k = 0; k < n; ++k) rig.system().step();
  for (std::uint32_t id : {0u, 1u}) {
    const std::string what = std::string("reversibility sphere ") + (id == 0 ? "a" : "b");
    expect_abs(what + " |x - x0| / travelled", norm(rig.x(id) - s[id].position) / travelled, 0, 1e-10);
    expect_abs(what + " |v + v0| / |v0|", norm(rig.v(id) + s[id].velocity) / norm(s[id].velocity), 0, 1e-10);
    expect_abs(what + " |w + w0| / |w0|",
               norm(rig.omega(id) + s[id].angular_velocity) / norm(s[id].angular_velocity), 0, 1e-10);
  }
}

}  // namespace
}  // namespace talus::physics_test
