// Normal impact, particle-wall and particle-particle, for the linear (Hooke, normal_stiffness) and
// Hertz (moduli, and hertz/stiffness) laws, against the closed forms of docs/verification.md R1-R2
// and the LIGGGHTS reference runs of R3.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "physics/collision.hpp"

namespace talus::physics_test {
namespace {

constexpr Real pi = std::numbers::pi;

// The sphere of the LIGGGHTS reference runs (docs/verification.md R3): d = 8 mm, rho = 2650 kg/m^3,
// Y = 70 GPa, nu = 0.3; walls and partners of the same material.
constexpr Real kRadius = 0.004;  // m
constexpr Real kDensity = 2650;  // kg/m^3
constexpr Real kYoung = 7e10;    // Pa
constexpr Real kPoisson = 0.3;
constexpr Real kSpeed = 1.0;      // m/s, approach (relative) speed
constexpr Real kHookeK = 1e6;     // N/m
constexpr Real kHertzSpec = 5e9;  // hertz/stiffness k_spec: k_n = k_spec sqrt(R* delta)

// ---- closed forms (written here from their sources, independent of the engine's helpers) ----

// zeta = -ln e / sqrt(pi^2 + ln^2 e) (LIGGGHTS hooke; docs/verification.md R1)
Real damping_ratio(Real e) {
  const Real l = std::log(e);
  return -l / std::sqrt(pi * pi + l * l);
}
// t_c = pi / (omega0 sqrt(1 - zeta^2)), omega0 = sqrt(k/m*)
Real linear_duration(Real k, Real mstar, Real e) {
  const Real z = damping_ratio(e);
  return pi / (std::sqrt(k / mstar) * std::sqrt(1 - z * z));
}
// delta_max = (v/omega_d) exp(-zeta omega0 t_m) sin(omega_d t_m), t_m =
// atan(sqrt(1-zeta^2)/zeta)/omega_d
Real linear_max_overlap(Real k, Real mstar, Real e, Real v) {
  const Real z = damping_ratio(e);
  const Real w0 = std::sqrt(k / mstar), wd = w0 * std::sqrt(1 - z * z);
  const Real tm = std::atan2(std::sqrt(1 - z * z), z) / wd;
  return v / wd * std::exp(-z * w0 * tm) * std::sin(wd * tm);
}
// Schwager & Poeschel (2007, Granular Matter 9:465), clamped F_n >= 0 (docs/verification.md R1):
// e_out = exp(-zeta/sqrt(1-zeta^2) (pi - atan(2 zeta sqrt(1-zeta^2)/(1-2 zeta^2)))), zeta < 1/sqrt
// 2
Real clamped_restitution(Real e) {
  const Real z = damping_ratio(e), s = std::sqrt(1 - z * z);
  return std::exp(-z / s * (pi - std::atan(2 * z * s / (1 - 2 * z * z))));
}

// Hertz with the LIGGGHTS damping, dimensionless: delta0 = (m* v^2 / K)^{2/5}, T = delta0 / v,
// F = K delta^{3/2} (K = 4/3 Y* sqrt(R*)); tc/T and delta_max/delta0 from the table of
// docs/verification.md R2 (integrated numerically; the e = 1 row is the elastic closed form).
struct HertzRow {
  Real e, tc_over_t, dmax_over_d0;
};
constexpr HertzRow kHertzTable[] = {{0.1, 4.8614, 0.631}, {0.3, 3.8452, 0.756}, {0.5, 3.5185, 0.861},
                                    {0.7, 3.3529, 0.958}, {0.9, 3.2537, 1.049}, {1.0, 3.2181, 1.0934}};

// ---- the laws under test ----

config::Material sphere_material() {
  config::Material m;
  m.name = "sphere";
  m.density = kDensity;
  m.youngs_modulus = kYoung;
  m.poisson_ratio = kPoisson;
  return m;
}

enum class Law { hooke, hertz_moduli, hertz_stiffness };
const char* name_of(Law l) {
  return l == Law::hooke ? "hooke" : l == Law::hertz_moduli ? "hertz(moduli)" : "hertz/stiffness";
}

ContactModel model(Law law, Real e, bool tensile) {
  ContactModel m;
  m.sphere = sphere_material();
  m.pair.normal = law == Law::hooke ? config::NormalModel::hooke : config::NormalModel::hertz;
  if (law == Law::hooke) m.pair.normal_stiffness = kHookeK;
  if (law == Law::hertz_stiffness) m.pair.normal_stiffness = kHertzSpec;
  m.pair.restitution = e;
  m.pair.friction = 0;
  m.pair.tensile_damping = tensile;
  return m;
}

struct Analytic {
  Real duration;     // s
  Real max_overlap;  // m
};

// Effective quantities of the two geometries: a wall (R* = R, m* = m) or an identical partner
// (R* = R/2, m* = m/2). Both bodies share the material: Y* = Y / (2 (1 - nu^2)).
struct Geometry {
  bool pair;
  Real rstar() const { return pair ? kRadius / 2 : kRadius; }
  Real mstar() const {
    const Real m = sphere_mass(kRadius, kDensity);
    return pair ? m / 2 : m;
  }
};

Real hertz_k(Law law, const Geometry& g) {
  const Real ystar = kYoung / (2 * (1 - kPoisson * kPoisson));
  return (law == Law::hertz_moduli ? 4.0 / 3.0 * ystar : kHertzSpec) * std::sqrt(g.rstar());
}

Analytic analytic(Law law, const Geometry& g, Real e) {
  if (law == Law::hooke)
    return {linear_duration(kHookeK, g.mstar(), e), linear_max_overlap(kHookeK, g.mstar(), e, kSpeed)};
  const Real d0 = std::pow(g.mstar() * kSpeed * kSpeed / hertz_k(law, g), 0.4);
  for (const auto& row : kHertzTable)
    if (row.e == e) return {row.tc_over_t * d0 / kSpeed, row.dmax_over_d0 * d0};
  ADD_FAILURE() << "no Hertz table row for e = " << e;
  return {1, 1};
}

CollisionResult collide(Law law, const Geometry& g, Real e, bool tensile, Real steps_per_contact,
                        WallGeometry wall = WallGeometry::plane) {
  const ContactModel m = model(law, e, tensile);
  RunOptions opt;
  opt.dt = analytic(law, g, e).duration / steps_per_contact;
  opt.wall = wall;
  const Impact imp{kSpeed, 0, {}, {}, {}};
  return g.pair ? collide_two(m, kRadius, kRadius, imp, opt) : collide_wall(m, kRadius, imp, opt);
}

std::string label(Law law, bool pair, Real e) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s %s e=%.1f", name_of(law), pair ? "pp" : "pw", e);
  return buf;
}

constexpr Real kRestitutions[] = {0.1, 0.3, 0.5, 0.7, 0.9, 1.0};
constexpr Law kLaws[] = {Law::hooke, Law::hertz_moduli, Law::hertz_stiffness};

// Tolerances. The damping is evaluated with the half-step velocity (as in LIGGGHTS nve/sphere),
// so e is first-order accurate in dt: -2.0e-2 (e = 0.1), +6.8e-3 (e = 0.5) at t_c/dt = 100 and
// -1.9e-3, +6.8e-4 at t_c/dt = 1000 (docs/verification.md R6). A 1 % bound on e over
// e = 0.1 ... 1 is therefore honest only from t_c/dt ~ 300 on; these runs use t_c/dt = 1000
// (about 1000 steps per impact, cheap) and keep 1 %. Duration and peak overlap carry the same
// first-order damping error, the interpolated entry/exit, and the 3-4 digit rounding of the
// Hertz table (<= 8e-4 relative for delta_max/delta0): 2 %.
constexpr Real kStepsPerContact = 1000;
constexpr Real kTolRestitution = 0.01;
constexpr Real kTolDuration = 0.02;
constexpr Real kTolOverlap = 0.02;

TEST(NormalImpact, RestitutionDurationOverlapTensile) {
  for (const Law law : kLaws)
    for (const bool pair : {false, true})
      for (const Real e : kRestitutions) {
        const Geometry g{pair};
        // The plane and the bounded rectangle must both reproduce the closed forms.
        const WallGeometry wall = law == Law::hertz_moduli ? WallGeometry::rectangle : WallGeometry::plane;
        const std::string what = label(law, pair, e);
        const CollisionResult r = collide(law, g, e, true, kStepsPerContact, wall);
        const Analytic a = analytic(law, g, e);
        expect_rel(what + " e_out", r.restitution, e, kTolRestitution);
        expect_rel(what + " t_c (s)", r.duration, a.duration, kTolDuration);
        expect_rel(what + " delta_max (m)", r.max_overlap, a.max_overlap, kTolOverlap);
      }
}

// The first-order error itself (docs/verification.md R6): at t_c/dt = 100 the error in e must stay
// within 3x the tabulated magnitude (the error depends on the entry phase), and it must shrink at
// t_c/dt = 1000 to within 3x that column. Linear law, particle-wall.
TEST(NormalImpact, RestitutionErrorIsFirstOrderInDt) {
  struct Row {
    Real e, err100, err1000;
  };
  for (const Row row : {Row{0.9, 1.9e-4, 1.7e-5}, Row{0.5, 6.8e-3, 6.8e-4}, Row{0.1, 2.0e-2, 1.9e-3}}) {
    const Geometry g{false};
    const std::string what = label(Law::hooke, false, row.e);
    expect_rel(what + " e_out tc/dt=100", collide(Law::hooke, g, row.e, true, 100).restitution, row.e,
               3 * row.err100);
    expect_rel(what + " e_out tc/dt=1000", collide(Law::hooke, g, row.e, true, 1000).restitution, row.e,
               3 * row.err1000);
  }
}

// Elastic Hertz (e = 1) against the closed forms (docs/verification.md R2), including the peak
// force: delta_max = (15 m* v^2 / (16 Y* sqrt R*))^{2/5}, F_max = K delta_max^{3/2}, t_c = 2.94328
// delta_max / v.
TEST(NormalImpact, HertzElasticClosedForms) {
  for (const Law law : {Law::hertz_moduli, Law::hertz_stiffness})
    for (const bool pair : {false, true}) {
      const std::string what = label(law, pair, 1.0);
      const Geometry g{pair};
      const Real k = hertz_k(law, g);  // F = k delta^{3/2}
      const Real dmax = std::pow(15 * g.mstar() * kSpeed * kSpeed / (16 * 0.75 * k), 0.4);
      const Real fmax = k * std::pow(dmax, 1.5);
      const Real tc = 2.943275 * dmax / kSpeed;
      const CollisionResult r = collide(law, g, 1.0, true, 1000);
      // dt = t_c/1000: sampling and interpolation errors are O(1e-6); 0.1 % is a loose bound that
      // still catches a wrong prefactor (e.g. 4/3, sqrt 2, or the R* of the partner).
      expect_rel(what + " delta_max (m)", r.max_overlap, dmax, 1e-3);
      expect_rel(what + " F_max (N)", r.max_normal_force, fmax, 1e-3);
      expect_rel(what + " t_c (s)", r.duration, tc, 1e-3);
      expect_rel(what + " e_out", r.restitution, 1.0, 1e-5);
    }
}

// tensile_damping = false (F_n clamped at >= 0, LIGGGHTS limitForce on): the contact effectively
// ends when F_n first reaches 0 and e_out follows Schwager & Poeschel's closed form for the linear
// law; Hertz with the LIGGGHTS damping gives the same values to 4 decimals, the table of
// docs/verification.md R1 (integrated numerically).
TEST(NormalImpact, ClampedNormalForceFollowsSchwagerPoeschel) {
  struct Row {
    Real e, table;  // e_in and the tabulated e_out (Hertz) of docs/verification.md R1
  };
  for (const Law law : kLaws)
    for (const bool pair : {false, true})
      for (const Row row : {Row{0.1, 0.2527}, Row{0.3, 0.3971}, Row{0.5, 0.5503}, Row{0.9, 0.9020}}) {
        const std::string what = label(law, pair, row.e) + " clamped";
        const Real expected = law == Law::hooke ? clamped_restitution(row.e) : row.table;
        const CollisionResult r = collide(law, Geometry{pair}, row.e, false, kStepsPerContact);
        // 1 %: the same first-order dt error as the tensile case, at t_c/dt = 1000.
        expect_rel(what + " e_out", r.restitution, expected, kTolRestitution);
      }
}

// LIGGGHTS 3.8.0 reference runs (docs/verification.md R3): limitForce on at e = 0.5 gives
// 0.550267 (hooke) and 0.550281 (hertz), sphere on a wall of its own type.
TEST(NormalImpact, ClampedMatchesLiggghtsReference) {
  const Geometry g{false};
  // 2e-3: 3x the first-order dt error at e = 0.5 and t_c/dt = 1000 (docs/verification.md R6).
  expect_rel("LIGGGHTS hooke e=0.5 clamped e_out",
             collide(Law::hooke, g, 0.5, false, kStepsPerContact).restitution, 0.550267, 2e-3);
  expect_rel("LIGGGHTS hertz e=0.5 clamped e_out",
             collide(Law::hertz_moduli, g, 0.5, false, kStepsPerContact).restitution, 0.550281, 2e-3);
}

// Hooke with the stiffness derived from the moduli (LIGGGHTS `hooke`, docs/verification.md R1):
// k_n = 16/15 sqrt(R*) Y* (15 m* V^2/(16 sqrt(R*) Y*))^{1/5} at the characteristic velocity V.
// LIGGGHTS' reference sphere on a same-type wall at V = 1 m/s has k_n = 7.972e6 N/m (R3).
Real liggghts_hooke_stiffness(Real ystar, Real rstar, Real mstar, Real v) {
  return 16.0 / 15.0 * std::sqrt(rstar) * ystar *
         std::pow(15 * mstar * v * v / (16 * std::sqrt(rstar) * ystar), 0.2);
}

// The engine's k_n, read off simulated elastic impacts (e = 1: no dashpot, F_n = k_n delta in
// every step): F_max / delta_max, and F_n / delta in each contact step, against the formula above
// and LIGGGHTS' printed value. A wall (R* = R, m* = m) and an identical partner (R/2, m/2), and a
// second characteristic velocity (k_n ~ V^{2/5}), so R*, m* and V each enter as the formula says.
TEST(NormalImpact, HookeFromModuliStiffnessMatchesLiggghts) {
  const Real ystar = kYoung / (2 * (1 - kPoisson * kPoisson));
  for (const bool pair : {false, true})
    for (const Real velocity : {1.0, 3.0}) {
      const Geometry g{pair};
      const Real kn = liggghts_hooke_stiffness(ystar, g.rstar(), g.mstar(), velocity);
      ContactModel hooke = model(Law::hooke, 1.0, true);
      hooke.pair.normal_stiffness.reset();  // from the moduli at characteristic_velocity
      hooke.characteristic_velocity = velocity;
      RunOptions opt;
      opt.dt = linear_duration(kn, g.mstar(), 1.0) / kStepsPerContact;
      Real worst = 0;  // largest relative deviation of F_n / delta from kn over the contact steps
      const auto observe = [&](const CollisionRig& rig) {
        const Real delta = pair ? 2 * kRadius - norm(rig.x(0) - rig.x(1)) : kRadius - rig.x(0).z;
        if (delta <= 1e-6 * kRadius) return;  // closed, and deep enough for the ratio to be exact
        worst = std::max(worst, rel_error(norm(rig.force(0)) / delta, kn));
      };
      const Impact imp{kSpeed, 0, {}, {}, {}};
      const CollisionResult r = pair ? collide_two(hooke, kRadius, kRadius, imp, opt, observe)
                                     : collide_wall(hooke, kRadius, imp, opt, observe);
      const std::string what = fmt::format("hooke(moduli) {} V={} ", pair ? "pp" : "pw", velocity);
      // Both peaks are refined by the same parabola (CollisionResult): their ratio is k_n to
      // round-off and the interpolation, well inside 1e-6.
      expect_rel(what + "F_max / delta_max (N/m)", r.max_normal_force / r.max_overlap, kn, 1e-6);
      expect_abs(what + "F_n / delta in every contact step, rel. to k_n", worst, 0, 1e-9);
      if (!pair && velocity == 1.0)
        expect_rel("LIGGGHTS hooke k_n (N/m), sphere on a same-type wall, V = 1 m/s",
                   r.max_normal_force / r.max_overlap, 7.972e6, 1e-3);
    }
}

// LIGGGHTS' reference sphere on a same-type wall at V = 1 m/s: hooke from the moduli gives a
// predicted t_c = 30.37 us at e = 0.5; Hertz gives t_c = 30.38 us (e = 0.5) and 28.09 us (e = 0.9)
// (docs/verification.md R3).
TEST(NormalImpact, LiggghtsReferenceContactTimes) {
  const Geometry g{false};
  const Real m = g.mstar();
  const Real kn = liggghts_hooke_stiffness(kYoung / (2 * (1 - kPoisson * kPoisson)), g.rstar(), m, kSpeed);

  ContactModel hooke = model(Law::hooke, 0.5, true);
  hooke.pair.normal_stiffness.reset();  // from the moduli at characteristic_velocity
  hooke.characteristic_velocity = kSpeed;
  RunOptions opt;
  opt.dt = 30.37e-6 / kStepsPerContact;
  const CollisionResult rh = collide_wall(hooke, kRadius, Impact{kSpeed, 0, {}, {}, {}}, opt);
  // 1e-3 against the closed form (interpolated entry/exit at t_c/dt = 1000); 1 % against the
  // printed LIGGGHTS value (4 digits, and LIGGGHTS sampled its run at 0.5 us).
  expect_rel("hooke(moduli) pw e=0.5 t_c (s)", rh.duration, linear_duration(kn, m, 0.5), 1e-3);
  expect_rel("LIGGGHTS hooke(moduli) e=0.5 t_c (s)", rh.duration, 30.37e-6, 1e-2);
  expect_rel("hooke(moduli) pw e=0.5 e_out", rh.restitution, 0.5, kTolRestitution);

  for (const auto& [e, tc] : {std::pair{0.5, 30.38e-6}, std::pair{0.9, 28.09e-6}}) {
    opt.dt = tc / kStepsPerContact;
    const CollisionResult rz =
        collide_wall(model(Law::hertz_moduli, e, true), kRadius, Impact{kSpeed, 0, {}, {}, {}}, opt);
    const std::string what = label(Law::hertz_moduli, false, e);
    expect_rel("LIGGGHTS " + what + " t_c (s)", rz.duration, tc, 1e-2);
    expect_rel(what + " e_out", rz.restitution, e, kTolRestitution);
  }
}

}  // namespace
}  // namespace talus::physics_test
