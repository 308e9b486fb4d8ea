// Rolling resistance: CDT (Ai et al. 2011, Powder Technol. 206:269) and EPSD.
//
// CDT on a flat plane and on an incline, against the closed forms and the LIGGGHTS 3.8.0 reference
// runs of docs/verification.md R3 (closed forms: R5): hertz from Y = 7e10 Pa, nu = 0.3 (the wall of
// the same material), e = 0.5, mu = 0.5, mu_r = 0.1, d = 8 mm, rho = 2650 kg/m^3, dt = 1e-6 s,
// g = 9.81 m/s^2. The particle-particle lever convention (R* or the particle radius), and the EPSD
// rolling spring (k_r = 2.25 k_n mu_r^2 R^2 up to the cap mu_r R F_n).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "support/dem.hpp"

namespace {

using namespace talus;
using namespace talus::test_support;

constexpr Real kR = 0.004;   // m
constexpr Real kRho = 2650;  // kg/m^3
constexpr Real kY = 7e10;    // Pa
constexpr Real kNu = 0.3;
constexpr Real kG = 9.81;  // m/s^2
constexpr Real kMu = 0.5;
constexpr Real kMuR = 0.1;
constexpr Real kDt = 1e-6;  // s, as the LIGGGHTS runs

/// Hertz sphere-on-plane static overlap: m g = 4/3 Y* sqrt(R) delta^{3/2}, 1/Y* = 2 (1 - nu^2) / Y.
Real hertz_rest_overlap(Real weight) {
  const Real ystar = kY / (2 * (1 - kNu * kNu));
  return std::pow(weight / (4.0 / 3.0 * ystar * std::sqrt(kR)), 2.0 / 3.0);
}

/// One glass sphere on the plane z = 0 (gravity tilted by theta about y), CDT at the wall.
Scene cdt_scene(Real theta, const Vec3& v0) {
  Scene s;
  s.materials = {material("glass", kRho, kY, kNu), material("plate", 0, kY, kNu)};
  auto pp = hertz("glass", "glass", 0.5, kMu);
  auto pw = hertz("glass", "plate", 0.5, kMu);
  for (auto* c : {&pp, &pw}) {
    c->rolling = config::RollingModel::cdt;
    c->rolling_friction = kMuR;
  }
  s.contacts = {pp, pw};
  s.gravity = {kG * std::sin(theta), 0, -kG * std::cos(theta)};
  s.box = Box{{-1, -1, -1}, {2, 1, 1}, {false, false, false}};
  s.walls = {Wall::plane("plate", 1, {0, 0, 0}, {0, 0, 1})};
  s.settings.dt = kDt;
  s.settings.skin = 0.3 * kR;
  const Real delta0 = hertz_rest_overlap(sphere_mass(kR, kRho) * kG * std::cos(theta));
  s.particles = {sphere(1, {0, 0, kR - delta0}, kR, kRho, 0, v0)};
  return s;
}

TEST(RollingResistance, CdtSlidingThenRollingOnAFlatPlane) {
  // docs/verification.md R5: sliding v = v0 - mu g t, w = 5 g (mu - mu_r) t / (2R) until
  // t* = v0 / (g (mu + 2.5 (mu - mu_r))); then rolling at a = -5/7 mu_r g until it stops.
  const Real v0 = 1.0;
  auto sys = cdt_scene(0, {v0, 0, 0}).build();
  const Real t_star = v0 / (kG * (kMu + 2.5 * (kMu - kMuR)));
  const Real v_star = v0 - kMu * kG * t_star;
  const Real a_roll = 5.0 / 7.0 * kMuR * kG;
  const Real t_stop = t_star + v_star / a_roll;
  const Real distance = v0 * t_star - 0.5 * kMu * kG * t_star * t_star + v_star * v_star / (2 * a_roll);

  const ParticleStore& ps = sys->particles();
  const Real x0 = ps.x[0].x;
  Real v_a = 0, w_a = 0, v_b = 0, w_b = 0, v_r0 = 0, v_r1 = 0, v_half = 0;
  Real t_switch = -1, t_halt = -1, late_speed = 0;
  const auto at = [](Real t) { return static_cast<std::int64_t>(std::llround(t / kDt)); };
  const std::int64_t n_end = at(t_stop + 0.03);
  for (std::int64_t k = 1; k <= n_end; ++k) {
    sys->step();
    const Real t = sys->time();
    const Real v = ps.v[0].x, w = ps.omega[0].y;
    if (k == at(0.01)) v_a = v, w_a = w;
    if (k == at(0.05)) v_b = v, w_b = w;
    if (k == at(0.2)) v_r0 = v;
    if (k == at(0.8)) v_r1 = v;
    if (k == at(0.5)) v_half = v;
    const Real slip = v - w * (kR - 0.5 * (kR - ps.x[0].z));
    if (t_switch < 0 && slip <= 0) t_switch = t;
    if (t_halt < 0 && v < 1e-4) t_halt = t;
    // CDT chatters at rest (the torque flips every step): |v| < 1e-4, not 0.
    if (t > t_stop + 0.005) late_speed = std::max(late_speed, norm(ps.v[0]));
  }
  expect_rel("CDT plane: sliding dv/dt = -mu g", (v_b - v_a) / 0.04, -kMu * kG, 1e-3);
  expect_rel("CDT plane: sliding dw/dt = 5 g (mu - mu_r) / (2R)", (w_b - w_a) / 0.04,
             5 * kG * (kMu - kMuR) / (2 * kR), 1e-3);
  // The LIGGGHTS run of the same set-up (docs/verification.md R3): dv/dt = -4.905 m/s^2,
  // dw/dt = 2452.5 rad/s^2 while sliding, dv/dt = -0.70071 m/s^2 while rolling.
  expect_rel("CDT plane: sliding dv/dt vs LIGGGHTS -4.905", (v_b - v_a) / 0.04, -4.905, 1e-3);
  expect_rel("CDT plane: sliding dw/dt vs LIGGGHTS 2452.5", (w_b - w_a) / 0.04, 2452.5, 1e-3);
  expect_rel("CDT plane: switch time t*", t_switch, t_star, 5e-3);
  expect_rel("CDT plane: rolling dv/dt = -5/7 mu_r g", (v_r1 - v_r0) / 0.6, -a_roll, 1e-3);
  expect_rel("CDT plane: rolling dv/dt vs LIGGGHTS -0.70071", (v_r1 - v_r0) / 0.6, -0.70071, 1e-3);
  expect_rel("CDT plane: v(0.5 s) vs LIGGGHTS 0.363939", v_half, 0.363939, 1e-3);
  expect_rel("CDT plane: v(0.5 s) vs analytic", v_half, v_star - a_roll * (0.5 - t_star), 1e-3);
  expect_rel("CDT plane: stop time", t_halt, t_stop, 2e-3);
  expect_abs("CDT plane: |v| after the stop (chatter bound 1e-4)", late_speed, 0, 1e-4);
  expect_rel("CDT plane: distance to the stop", ps.x[0].x - x0, distance, 2e-3);
}

TEST(RollingResistance, CdtInclineBelowThresholdStaysPut) {
  // tan 4 deg = 0.070 <= mu_r = 0.1: static (docs/verification.md R5: displacement < 0.01 R over
  // 1 s).
  // Twice the LIGGGHTS step: the static balance does not depend on it, and the run is half as long.
  const Real theta = 4 * std::numbers::pi / 180;
  Scene s = cdt_scene(theta, {});
  s.settings.dt = 2 * kDt;
  auto sys = s.build();
  const Vec3 x0 = sys->particles().x[0];
  Real drift = 0, speed = 0;
  const auto n = static_cast<std::int64_t>(std::llround(1.0 / s.settings.dt));
  for (std::int64_t k = 1; k <= n; ++k) {
    sys->step();
    drift = std::max(drift, norm(sys->particles().x[0] - x0));
    if (sys->time() > 0.1) speed = std::max(speed, norm(sys->particles().v[0]));
  }
  expect_abs("CDT incline 4 deg: displacement over 1 s", drift, 0, 0.01 * kR);
  // LIGGGHTS: v stays at 1.6e-6 m/s; no drift.
  expect_abs("CDT incline 4 deg: speed after 0.1 s", speed, 0, 1e-4);
}

TEST(RollingResistance, CdtInclineAboveThresholdRolls) {
  // tan 8 deg = 0.141 > mu_r: a = 5/7 g (sin - mu_r cos); LIGGGHTS v(0.5 s) = 0.140666.
  const Real theta = 8 * std::numbers::pi / 180;
  auto sys = cdt_scene(theta, {}).build();
  Real v_a = 0;
  const auto n = static_cast<std::int64_t>(std::llround(0.5 / kDt));
  for (std::int64_t k = 1; k <= n; ++k) {
    sys->step();
    if (k == n / 5) v_a = sys->particles().v[0].x;
  }
  const Real v = sys->particles().v[0].x;
  const Real a = 5.0 / 7.0 * kG * (std::sin(theta) - kMuR * std::cos(theta));
  expect_rel("CDT incline 8 deg: v(0.5 s) vs LIGGGHTS 0.140666", v, 0.140666, 1e-3);
  expect_rel("CDT incline 8 deg: v(0.5 s) vs analytic", v, 0.5 * a, 1e-3);
  expect_rel("CDT incline 8 deg: a = 5/7 g (sin - mu_r cos)", (v - v_a) / 0.4, a, 1e-3);
}

// ---- particle-particle lever: M = mu_r (k_n delta) R_lever, R_lever = R* or 2 R*
// -------------------

/// Two equal spheres overlapping by delta along z, sphere 1 spinning about x, no gravity and no
/// friction (so the rolling torque is the only torque). Returns the torques after setup().
std::pair<Vec3, Vec3> pair_rolling_torques(config::RollingLever lever, Real kn, Real delta, Real mu_r) {
  Scene s;
  s.materials = {material("grain", kRho)};
  auto c = hooke("grain", "grain", kn, 0.5, 0.0);
  c.rolling = config::RollingModel::cdt;
  c.rolling_friction = mu_r;
  c.rolling_lever = lever;
  s.contacts = {c};
  s.gravity = {};
  s.settings.dt = 1e-6;
  s.settings.skin = 0.3 * kR;
  s.particles = {sphere(1, {0, 0, 0}, kR, kRho, 0, {}, {3.0, 0, 0}),
                 sphere(2, {0, 0, 2 * kR - delta}, kR, kRho)};
  auto sys = s.build();
  const ParticleStore& ps = sys->particles();
  return {ps.torque[index_of(ps, 1)], ps.torque[index_of(ps, 2)]};
}

TEST(RollingResistance, CdtLeverBetweenEqualSpheres) {
  const Real kn = 1e5, delta = 1e-5, mu_r = 0.2;
  const Real rstar = kR / 2;  // R* = R R / (R + R)
  {
    // effective_radius (LIGGGHTS): |M| = mu_r k_n delta R*
    const auto [t1, t2] = pair_rolling_torques(config::RollingLever::effective_radius, kn, delta, mu_r);
    expect_rel("CDT pair lever effective_radius: |M| = mu_r k_n delta R*", -t1.x, mu_r * kn * delta * rstar,
               1e-9);
    EXPECT_EQ(t1.y, 0.0);
    EXPECT_EQ(t1.z, 0.0);
    EXPECT_EQ(t2.x, -t1.x) << "equal and opposite couple";
  }
  {
    // particle_radius (seed paper Eq. 3): |M| = mu_r k_n delta R = mu_r k_n delta 2 R*
    const auto [t1, t2] = pair_rolling_torques(config::RollingLever::particle_radius, kn, delta, mu_r);
    expect_rel("CDT pair lever particle_radius: |M| = mu_r k_n delta 2R*", -t1.x,
               mu_r * kn * delta * 2 * rstar, 1e-9);
    EXPECT_EQ(t2.x, -t1.x);
  }
}

/// A sphere spinning on top of a glued (fixed) sphere, frictionless: the spin decays at
/// dw/dt = mu_r m g R_lever / I (R_lever = R/2 or R); returns the measured rate.
Real spin_decay_on_glued_sphere(config::RollingLever lever, Real& stop_residual) {
  Scene s;
  s.materials = {material("grain", kRho)};
  const Real kn = 1e4;
  auto c = hooke("grain", "grain", kn, 0.5, 0.0);
  c.rolling = config::RollingModel::cdt;
  c.rolling_friction = kMuR;
  c.rolling_lever = lever;
  s.contacts = {c};
  const Real m = sphere_mass(kR, kRho);
  s.settings.dt = hooke_contact_time(kn, m, 0.5) / 50;
  s.settings.skin = 0.3 * kR;
  const Real delta = m * kG / kn;  // at rest on the glued sphere
  const Real w0 = 10;
  s.particles = {sphere(1, {0, 0, 0}, kR, kRho, 0, {}, {}, true),
                 sphere(2, {0, 0, 2 * kR - delta}, kR, kRho, 0, {}, {w0, 0, 0})};
  auto sys = s.build();
  const ParticleStore& ps = sys->particles();
  const std::size_t top = index_of(ps, 2);
  const Real dt = s.settings.dt;
  // Measure over the first 0.01 s (the spin lasts 0.016 s or 0.033 s), then run past the stop.
  const auto n_meas = static_cast<std::int64_t>(std::llround(0.01 / dt));
  for (std::int64_t k = 0; k < n_meas; ++k) sys->step();
  const Real rate = (ps.omega[index_of(ps, 2)].x - w0) / (static_cast<Real>(n_meas) * dt);
  const auto n_more = static_cast<std::int64_t>(std::llround(0.04 / dt));
  stop_residual = 0;
  for (std::int64_t k = 0; k < n_more; ++k) {
    sys->step();
    if (sys->time() > 0.035) stop_residual = std::max(stop_residual, std::abs(ps.omega[index_of(ps, 2)].x));
  }
  EXPECT_EQ(ps.x[index_of(ps, 1)].z, 0.0) << "the glued sphere never moves";
  (void)top;
  return rate;
}

TEST(RollingResistance, CdtSpinDecayOnAGluedSphere) {
  const Real inertia_over_m = 0.4 * kR * kR;
  Real residual = 0;
  const Real r_eff = spin_decay_on_glued_sphere(config::RollingLever::effective_radius, residual);
  expect_rel("CDT on glued sphere, effective_radius: dw/dt = -mu_r g (R/2) / (0.4 R^2)", r_eff,
             -kMuR * kG * (kR / 2) / inertia_over_m, 1e-3);
  // CDT chatter at rest: one step of torque, |dw| = mu_r m g R* dt / I.
  EXPECT_LT(residual, 0.1) << "spin after the predicted stop";
  const Real r_part = spin_decay_on_glued_sphere(config::RollingLever::particle_radius, residual);
  expect_rel("CDT on glued sphere, particle_radius: dw/dt = -mu_r g R / (0.4 R^2)", r_part,
             -kMuR * kG * kR / inertia_over_m, 1e-3);
  EXPECT_LT(residual, 0.1);
}

// ---- EPSD: a rolling spring k_r = 2.25 k_n mu_r^2 R^2 on the accumulated angle, capped
// -------------

struct EpsdTrace {
  std::vector<Real> angle;   // rad, accumulated rolling angle (trapezoid of omega_y)
  std::vector<Real> torque;  // N m, torque_y on the sphere
  std::vector<Real> omega;   // rad/s
  Real dt = 0, kn = 0, weight = 0, inertia = 0;
};

EpsdTrace epsd_spin(Real w0, Real duration) {
  Scene s;
  s.materials = {material("grain", kRho), material("plane")};
  const Real kn = 1e4;
  auto pp = hooke("grain", "grain", kn, 0.5, 0.0);
  auto pw = hooke("grain", "plane", kn, 0.5, 0.0);  // frictionless: the rolling spring alone
  for (auto* c : {&pp, &pw}) {
    c->rolling = config::RollingModel::epsd;
    c->rolling_friction = kMuR;
    c->rolling_damping = 0;
  }
  s.contacts = {pp, pw};
  s.walls = {Wall::plane("plane", 1, {0, 0, 0}, {0, 0, 1})};
  const Real m = sphere_mass(kR, kRho);
  s.settings.dt = hooke_contact_time(kn, m, 0.5) / 50;
  s.settings.skin = 0.3 * kR;
  s.particles = {sphere(1, {0, 0, kR - m * kG / kn}, kR, kRho, 0, {}, {0, w0, 0})};
  auto sys = s.build();
  EpsdTrace tr;
  tr.dt = s.settings.dt;
  tr.kn = kn;
  tr.weight = m * kG;
  tr.inertia = 0.4 * m * kR * kR;
  const ParticleStore& ps = sys->particles();
  Real angle = 0, w_prev = ps.omega[0].y;
  const auto n = static_cast<std::int64_t>(std::llround(duration / tr.dt));
  for (std::int64_t k = 0; k < n; ++k) {
    sys->step();
    angle += 0.5 * (w_prev + ps.omega[0].y) * tr.dt;
    w_prev = ps.omega[0].y;
    tr.angle.push_back(angle);
    tr.torque.push_back(ps.torque[0].y);
    tr.omega.push_back(ps.omega[0].y);
  }
  return tr;
}

TEST(RollingResistance, EpsdSpringSlopeAndPeriod) {
  // Below the cap: I dw/dt = -k_r theta, a harmonic oscillation of period 2 pi sqrt(I / k_r).
  const EpsdTrace tr = epsd_spin(0.3, 0.02);
  const Real kr = 2.25 * tr.kn * kMuR * kMuR * kR * kR;
  const Real mmax = kMuR * kR * tr.weight;
  // Least-squares slope of torque against angle over the whole trace.
  Real sxx = 0, sxy = 0, peak = 0;
  for (std::size_t k = 0; k < tr.angle.size(); ++k) {
    sxx += tr.angle[k] * tr.angle[k];
    sxy += tr.angle[k] * tr.torque[k];
    peak = std::max(peak, std::abs(tr.torque[k]));
  }
  ASSERT_LT(peak, 0.9 * mmax) << "the elastic test must stay below the cap";
  expect_rel("EPSD: k_r = 2.25 k_n mu_r^2 R^2 (torque-angle slope)", -sxy / sxx, kr, 1e-3);
  // Period from the first two downward zero crossings of omega.
  std::vector<Real> crossings;
  for (std::size_t k = 1; k < tr.omega.size(); ++k)
    if (tr.omega[k - 1] > 0 && tr.omega[k] <= 0)
      crossings.push_back(tr.dt * (static_cast<Real>(k) + tr.omega[k - 1] / (tr.omega[k - 1] - tr.omega[k])));
  ASSERT_GE(crossings.size(), 2u);
  expect_rel("EPSD: oscillation period 2 pi sqrt(I/k_r)", crossings[1] - crossings[0],
             2 * std::numbers::pi * std::sqrt(tr.inertia / kr), 2e-3);
}

TEST(RollingResistance, EpsdTorqueCapsAtMuRRFn) {
  // A spin far above the elastic range: the spring torque saturates at mu_r R F_n and the spin
  // then decays at that constant torque.
  const Real w0 = 5.0;
  const EpsdTrace tr = epsd_spin(w0, 0.004);
  const Real mmax = kMuR * kR * tr.weight;
  Real peak = 0;
  std::size_t first_capped = tr.torque.size();
  for (std::size_t k = 0; k < tr.torque.size(); ++k) {
    peak = std::max(peak, std::abs(tr.torque[k]));
    if (first_capped == tr.torque.size() && std::abs(tr.torque[k]) >= 0.999 * mmax) first_capped = k;
  }
  // The wall lever is the contact radius R - delta/2 (delta/R = 1.7e-4 here).
  expect_rel("EPSD: torque cap mu_r R F_n", peak, mmax, 1e-3);
  ASSERT_LT(first_capped + 20, tr.torque.size());
  const std::size_t a = first_capped + 2, b = tr.torque.size() - 1;
  ASSERT_GT(tr.omega[b], 0.0) << "still spinning forward at the end of the window";
  expect_rel("EPSD: capped deceleration mu_r R F_n / I",
             (tr.omega[b] - tr.omega[a]) / (tr.dt * static_cast<Real>(b - a)), -mmax / tr.inertia, 1e-3);
}

}  // namespace
