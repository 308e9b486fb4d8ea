// A solid sphere on an incline without rolling resistance (rigid-body mechanics, I = 2/5 m R^2;
// docs/verification.md R5): it rolls without slip for tan(theta) <= 7/2 mu, with
// a = 5/7 g sin(theta); above that it slides, with a = g (sin(theta) - mu cos(theta)) and
// dw/dt = 5 mu g cos(theta) / (2R).
//
// The incline is a horizontal plane wall with gravity tilted by theta about y, so the sphere runs
// along +x. It starts at rest at the equilibrium overlap m g cos(theta) / k_n, so the normal
// spring does not oscillate; the tangential spring does at first (and may slip while it loads),
// which is why the accelerations are measured between two times after that transient.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/dem.hpp"

namespace {

using namespace talus;
using namespace talus::test_support;

constexpr Real kR = 0.004;   // m
constexpr Real kRho = 2650;  // kg/m^3
constexpr Real kKn = 1e4;    // N/m: soft, so the run is short; k_t = k_n
constexpr Real kE = 0.5;
constexpr Real kMu = 0.3;
constexpr Real kG = 9.81;  // m/s^2

struct InclineRun {
  Real accel;       // m/s^2 along the slope, from v between t0 and t1
  Real spin_accel;  // rad/s^2 about y
  Real slip;        // m/s, contact-point slip v - omega_y (R - delta/2) at t1
  Real speed;       // m/s at t1
  std::size_t wall_contacts;
};

InclineRun run_incline(Real theta_deg, Real t0, Real t1) {
  const Real th = theta_deg * std::numbers::pi / 180;
  Scene s;
  s.materials = {material("grain", kRho), material("plane")};
  s.contacts = {hooke("grain", "grain", kKn, kE, kMu), hooke("grain", "plane", kKn, kE, kMu)};
  s.gravity = {kG * std::sin(th), 0, -kG * std::cos(th)};
  s.box = Box{{-1, -1, -1}, {3, 1, 1}, {false, false, false}};
  s.walls = {Wall::plane("plane", 1, {0, 0, 0}, {0, 0, 1})};
  const Real m = sphere_mass(kR, kRho);
  const Real delta0 = m * kG * std::cos(th) / kKn;
  s.settings.dt = hooke_contact_time(kKn, m, kE) / 50;
  s.settings.skin = 0.3 * kR;
  s.particles = {sphere(1, {0, 0, kR - delta0}, kR, kRho)};
  auto sys = s.build();
  const auto n0 = static_cast<std::int64_t>(std::llround(t0 / s.settings.dt));
  const auto n1 = static_cast<std::int64_t>(std::llround(t1 / s.settings.dt));
  Real v0 = 0, w0 = 0;
  for (std::int64_t k = 1; k <= n1; ++k) {
    sys->step();
    if (k == n0) {
      v0 = sys->particles().v[0].x;
      w0 = sys->particles().omega[0].y;
    }
  }
  const ParticleStore& ps = sys->particles();
  const Real dt_meas = static_cast<Real>(n1 - n0) * s.settings.dt;
  const Real delta = kR - ps.x[0].z;
  return {(ps.v[0].x - v0) / dt_meas, (ps.omega[0].y - w0) / dt_meas,
          ps.v[0].x - ps.omega[0].y * (kR - 0.5 * delta), ps.v[0].x, sys->wall_contacts()};
}

void expect_rolls(Real theta_deg) {
  const Real th = theta_deg * std::numbers::pi / 180;
  ASSERT_LE(std::tan(th), 3.5 * kMu);
  const InclineRun r = run_incline(theta_deg, 0.05, 0.3);
  EXPECT_EQ(r.wall_contacts, 1u);
  const Real a = 5.0 / 7.0 * kG * std::sin(th);
  expect_rel(fmt::format("incline {} deg: rolling a = 5/7 g sin", theta_deg), r.accel, a, 5e-3);
  expect_rel(fmt::format("incline {} deg: rolling dw/dt = a/R", theta_deg), r.spin_accel, a / kR, 5e-3);
  // Rolling without slip: the contact point is at rest (up to the tangential spring's creep).
  EXPECT_LT(std::abs(r.slip), 1e-4 * r.speed) << "theta " << theta_deg << ": slip " << r.slip;
}

void expect_slides(Real theta_deg) {
  const Real th = theta_deg * std::numbers::pi / 180;
  ASSERT_GT(std::tan(th), 3.5 * kMu);
  const InclineRun r = run_incline(theta_deg, 0.02, 0.2);
  EXPECT_EQ(r.wall_contacts, 1u);
  expect_rel(fmt::format("incline {} deg: sliding a = g (sin - mu cos)", theta_deg), r.accel,
             kG * (std::sin(th) - kMu * std::cos(th)), 5e-3);
  expect_rel(fmt::format("incline {} deg: sliding dw/dt = 5 mu g cos / (2R)", theta_deg), r.spin_accel,
             5 * kMu * kG * std::cos(th) / (2 * kR), 5e-3);
  // Sliding: the slip grows at a - R dw/dt = g (sin - 3.5 mu cos) > 0.
  EXPECT_GT(r.slip, 0.5 * kG * (std::sin(th) - 3.5 * kMu * std::cos(th)) * 0.2) << "theta " << theta_deg;
}

TEST(Incline, RollsWithoutSlipAt30Degrees) {
  // a = 5/7 g sin 30 = 3.504 m/s^2.
  expect_rolls(30);
}

TEST(Incline, RollsJustBelowTheSlipThreshold) {
  // tan 45 = 1 <= 3.5 * 0.3 = 1.05 (threshold 46.4 degrees).
  expect_rolls(45);
}

TEST(Incline, SlidesJustAboveTheSlipThreshold) {
  // tan 48 = 1.11 > 1.05.
  expect_slides(48);
}

TEST(Incline, SlidesAt60Degrees) {
  // a = g (sin 60 - 0.3 cos 60) = 7.024 m/s^2.
  expect_slides(60);
}

}  // namespace
