// Chung & Ooi (2011) benchmark tests at the particle-impact level (Granular Matter 13:643-656),
// with the closed forms and published numbers of docs/verification.md R2 and R4: Test 1 (two
// identical spheres, elastic Hertz), Test 2 (sphere on a rigid plane), Test 3 (restitution sweep)
// and Test 4 (oblique impact against incidence angle).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "physics/collision.hpp"
#include "support/configs.hpp"
#include "support/dem.hpp"

namespace talus::physics_test {
namespace {

constexpr Real pi = std::numbers::pi;
constexpr Real kStiffWall = 1000;  // wall Young's modulus / sphere's (YADE's "rigid" plane)

using test_support::material;  // (name, density, Young's modulus, Poisson ratio)

// 1/Y* = (1-nu1^2)/Y1 + (1-nu2^2)/Y2 (Hertz; docs/verification.md R1)
Real effective_modulus(const config::Material& a, const config::Material& b) {
  return 1.0 / ((1 - *a.poisson_ratio * *a.poisson_ratio) / *a.youngs_modulus +
                (1 - *b.poisson_ratio * *b.poisson_ratio) / *b.youngs_modulus);
}

// Elastic Hertz impact at relative normal speed v (Hertz 1882; Johnson, Contact Mechanics, 1985;
// docs/verification.md R2):
// delta_max = (15 m* v^2 / (16 Y* sqrt R*))^{2/5}, F_max = 4/3 Y* sqrt(R*) delta_max^{3/2},
// t_c = 2.94328 delta_max / v (2.943275 = 2 sqrt(pi) Gamma(7/5) / Gamma(9/10)).
struct HertzElastic {
  Real delta_max, f_max, t_c;
};
HertzElastic hertz_elastic(Real ystar, Real rstar, Real mstar, Real v) {
  const Real d = std::pow(15 * mstar * v * v / (16 * ystar * std::sqrt(rstar)), 0.4);
  return {d, 4.0 / 3.0 * ystar * std::sqrt(rstar) * std::pow(d, 1.5), 2.943275 * d / v};
}

/// A simulated elastic impact against the closed forms h (F_max and delta_max 0.5 %, t_c 1 %)
/// and the published values (F_max and delta_max within tol_published, t_c 1 %).
void expect_elastic_impact(const std::string& what, const CollisionResult& res, const HertzElastic& h,
                           const HertzElastic& published, Real tol_published) {
  expect_rel(what + " F_max (N) closed form", res.max_normal_force, h.f_max, 5e-3);
  expect_rel(what + " delta_max (m) closed form", res.max_overlap, h.delta_max, 5e-3);
  expect_rel(what + " t_c (s) closed form", res.duration, h.t_c, 1e-2);
  expect_rel(what + " F_max (N) published", res.max_normal_force, published.f_max, tol_published);
  expect_rel(what + " delta_max (m) published", res.max_overlap, published.delta_max, tol_published);
  expect_rel(what + " t_c (s) published", res.duration, published.t_c, 1e-2);
}

config::ContactPair hertz_pair(Real e, Real mu) {
  config::ContactPair p;
  p.normal = config::NormalModel::hertz;
  p.restitution = e;
  p.friction = mu;
  return p;
}

ContactModel on_stiff_wall(const config::Material& m, Real e, Real mu) {
  config::Material wall = m;
  wall.name = "wall";
  wall.youngs_modulus = *m.youngs_modulus * kStiffWall;
  return {m, wall, hertz_pair(e, mu), 1.0};
}

// ---------------------------------------------------------------------------------------------
// Test 1: elastic normal impact of two identical spheres, R = 10 mm, +-10 m/s (20 m/s relative).
// Published (docs/verification.md R4): glass F_max 10.70 kN (Chung & Ooi figure, digitised by
// Kratos), delta_max 274.1 um, t_c 40.34 us (closed form; the digitised F(t) returns to 0 at 40.48
// us); limestone F_max 7.108 kN (Kratos: "7108"), delta_max 368.30 um, t_c 54.20 us. Tolerances:
// F_max and delta_max 0.5 %, t_c 1 % (at dt <= t_c/100 the error is the entry/exit quantisation, of
// order dt/t_c; here t_c/1000): they cover the published numbers' 3-4 digits and the digitisation.

struct Test1Case {
  const char* name;
  std::string toml;            // the model as a run config states it (parsed by load_config_string)
  Real f_max, delta_max, t_c;  // published, N, m, s
  Real t_end_digitised;        // s, F -> 0 in the digitised figure (0: none)
};

/// Two spheres of one material (named `name` and `name`2) and their elastic Hertz [[contact]],
/// mu = 0.35, as TOML.
std::string two_spheres_toml(const std::string& name, Real rho, Real youngs, Real nu) {
  namespace toml = test_support::toml;
  toml::Config c;
  c.add(toml::elastic_material(name, rho, youngs, nu));
  c.add(toml::elastic_material(name + "2", rho, youngs, nu));
  c.add(toml::hertz_contact(name, name + "2", 1.0).set("friction", 0.35));
  return c.text();
}
const std::string kGlassToml = two_spheres_toml("glass", 2800, 4.8e10, 0.20);
const std::string kLimestoneToml = two_spheres_toml("limestone", 2500, 2.0e10, 0.25);

TEST(ChungOoi, Test1TwoIdenticalSpheresElastic) {
  const Test1Case cases[] = {{"glass", kGlassToml, 10.697e3, 274.11e-6, 40.34e-6, 40.48e-6},
                             {"limestone", kLimestoneToml, 7.108e3, 368.30e-6, 54.20e-6, 0}};
  constexpr Real r = 0.010, v = 20.0;
  for (const auto& c : cases) {
    const std::string what = std::string("C&O T1 ") + c.name;
    const ContactModel m = contact_model_from_toml(c.toml);
    const Real mass = sphere_mass(r, m.sphere.density);
    const HertzElastic h = hertz_elastic(effective_modulus(m.sphere, *m.other), r / 2, mass / 2, v);
    RunOptions opt;
    opt.dt = c.t_c / 1000;
    const CollisionResult res = collide_two(m, r, r, Impact{v, 0, {}, {}, {}}, opt);
    expect_elastic_impact(what, res, h, {c.delta_max, c.f_max, c.t_c}, 5e-3);
    if (c.t_end_digitised > 0)
      expect_rel(what + " t_c (s) digitised figure", res.duration, c.t_end_digitised, 1e-2);
    expect_rel(what + " e_out", res.restitution, 1.0, 1e-5);
  }
  // Chung & Ooi's peak force for glass as read off their figure: 10.70 kN.
  const ContactModel g = contact_model_from_toml(kGlassToml);
  RunOptions opt;
  opt.dt = 40.34e-6 / 1000;
  expect_rel("C&O T1 glass F_max (N) digitised figure",
             collide_two(g, r, r, Impact{v, 0, {}, {}, {}}, opt).max_normal_force, 10.70e3, 5e-3);
}

// ---------------------------------------------------------------------------------------------
// Test 2: elastic normal impact of a sphere (R = 0.1 m, v = 0.2 m/s) on a rigid plane. The plane
// is given a Young's modulus 1000x the sphere's (as YADE does), which lowers Y* by 0.1 %: the
// closed form is evaluated with the actual Y* (tolerances as in Test 1), the published numbers
// (rigid plane) within 1 % (0.1 % of that is the finite wall stiffness).
// Published: Al alloy F_max 11.37 kN (figure: 11.36 kN), delta_max 49.72 um, t_c 731.7 us
// (figure: F -> 0 at ~727.5 us); Mg alloy 7.233 kN, 52.12 um, 767.1 us.

TEST(ChungOoi, Test2SphereOnRigidPlaneElastic) {
  struct Case {
    const char* name;
    config::Material m;
    Real f_max, delta_max, t_c;     // published (rigid plane)
    Real f_digitised, t_digitised;  // Chung & Ooi's figure (0: none)
  };
  const Case cases[] = {
      {"Al alloy", material("al_alloy", 2699, 7.0e10, 0.30), 11.370e3, 49.72e-6, 731.7e-6, 11.36e3, 727.5e-6},
      {"Mg alloy", material("mg_alloy", 1800, 4.0e10, 0.35), 7.233e3, 52.12e-6, 767.1e-6, 0, 0}};
  constexpr Real r = 0.10, v = 0.2;
  for (const auto& c : cases) {
    const std::string what = std::string("C&O T2 ") + c.name;
    const ContactModel m = on_stiff_wall(c.m, 1.0, 0.0);
    const HertzElastic h =
        hertz_elastic(effective_modulus(m.sphere, *m.other), r, sphere_mass(r, c.m.density), v);
    // The rigid-plane Y* = Y/(1-nu^2) is 1.001x the one used here.
    RunOptions opt;
    opt.dt = c.t_c / 1000;
    const CollisionResult res = collide_wall(m, r, Impact{v, 0, {}, {}, {}}, opt);
    expect_elastic_impact(what, res, h, {c.delta_max, c.f_max, c.t_c}, 1e-2);
    if (c.f_digitised > 0) {
      expect_rel(what + " F_max (N) digitised figure", res.max_normal_force, c.f_digitised, 1e-2);
      expect_rel(what + " t_c (s) digitised figure", res.duration, c.t_digitised, 1e-2);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Test 3: normal impact on the rigid plane with restitution 0.2 ... 1.0, Al oxide and cast iron (R
// = 2.5 mm, v = 3.9 m/s). With the LIGGGHTS Hertz damping and tensile damping allowed, e_out lies
// on the identity line (docs/verification.md R1, R4) within 1 % (first-order dt error at t_c/dt =
// 1000, docs/verification.md R6). The elastic case also checks the closed forms (rigid plane,
// printed to 3 digits: Al oxide 8.09 um / 0.615 kN / 6.10 us, cast iron 17.19 um / 0.507 kN / 12.97
// us), 1 %.

TEST(ChungOoi, Test3RestitutionSweep) {
  struct Case {
    const char* name;
    config::Material m;
    Real delta_max, f_max, t_c;  // elastic, published (rigid plane)
  };
  const Case cases[] = {
      {"Al oxide", material("al_oxide", 4000, 3.8e11, 0.23), 8.09e-6, 0.615e3, 6.10e-6},
      {"cast iron", material("cast_iron", 7000, 1.0e11, 0.25), 17.19e-6, 0.507e3, 12.97e-6}};
  constexpr Real r = 0.0025, v = 3.9;
  for (const auto& c : cases) {
    for (const Real e : {0.2, 0.4, 0.6, 0.8, 1.0}) {
      char what[64];
      std::snprintf(what, sizeof what, "C&O T3 %s e=%.1f", c.name, e);
      RunOptions opt;
      opt.dt = c.t_c / 1000;
      const CollisionResult res = collide_wall(on_stiff_wall(c.m, e, 0.0), r, Impact{v, 0, {}, {}, {}}, opt);
      expect_rel(std::string(what) + " e_out", res.restitution, e, 1e-2);
      if (e == 1.0) {
        expect_rel(std::string(what) + " delta_max (m) published", res.max_overlap, c.delta_max, 1e-2);
        expect_rel(std::string(what) + " F_max (N) published", res.max_normal_force, c.f_max, 1e-2);
        expect_rel(std::string(what) + " t_c (s) published", res.duration, c.t_c, 1e-2);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Test 4: oblique impact of an Al oxide sphere (R = 2.5 mm, |v| = 3.9 m/s, no initial spin) on the
// rigid plane, mu = 0.092, e = 0.98, against the incidence angle theta (from the normal).
//
// Gross sliding (rigid-body impulse theory, docs/verification.md R4): the whole contact slides when
// tan(theta) > 3.5 mu (1 + e), i.e. theta > 32.52 deg; then Delta v_t = mu (1 + e) v_n,
// e_t = v_t'/v_t = 1 - mu (1 + e)/tan(theta), |omega'| = 5 mu (1 + e) v_n / (2 R), and the rebound
// angle at the contact patch is atan(v_c'/v_n') with v_c' = v_t - 3.5 Delta v_t. Tolerance 1 %.
// (The compliance of the tangential spring moves the start of gross sliding down to ~29.5 deg:
// Test4StickSlipBoundary.)

struct Oblique {
  Real e_t;      // v_t' / v_t of the centre
  Real omega;    // omega'_y, rad/s (the sphere moves along +x: friction spins it about +y)
  Real rebound;  // deg, atan(v_c' / v_n') at the contact point
  CollisionResult raw;
};

constexpr Real kT4Radius = 0.0025, kT4Speed = 3.9, kT4Mu = 0.092, kT4E = 0.98;

Oblique oblique_impact(Real theta_deg, bool tangential_damping = true, Real e = kT4E,
                       Real steps_per_contact = 1000) {
  ContactModel m = on_stiff_wall(material("al_oxide", 4000, 3.8e11, 0.23), e, kT4Mu);
  m.pair.tangential_damping = tangential_damping;
  RunOptions opt;
  opt.dt = 6.1e-6 / steps_per_contact;  // t_c = 6.1 us at v_n = 3.9 m/s (longer at lower v_n)
  const Real th = theta_deg * pi / 180;
  const CollisionResult r = collide_wall(m, kT4Radius, Impact{kT4Speed, th, {}, {}, {}}, opt);
  // sphere moves in +x; friction spins it about +y; contact point at -R z moves at v_x - R w_y
  const Real vc = r.v_a.x - kT4Radius * r.omega_a.y;
  return {r.v_a.x / r.v_a0.x, r.omega_a.y, std::atan2(vc, r.v_a.z) * 180 / pi, r};
}

Oblique impulse_theory(Real theta_deg) {
  const Real th = theta_deg * pi / 180;
  const Real vn = kT4Speed * std::cos(th), vt = kT4Speed * std::sin(th);
  const Real dvt = kT4Mu * (1 + kT4E) * vn;
  return {1 - dvt / vt, 2.5 * dvt / kT4Radius, std::atan((vt - 3.5 * dvt) / (kT4E * vn)) * 180 / pi, {}};
}

TEST(ChungOoi, Test4ObliqueImpactGrossSliding) {
  // The impulse theory's values are tabulated in docs/verification.md R4.
  for (const Real theta : {35.0, 40.0, 50.0, 60.0, 70.0, 80.0, 85.0}) {
    char what[48];
    std::snprintf(what, sizeof what, "C&O T4 theta=%.0f", theta);
    const Oblique th = impulse_theory(theta);
    const Oblique got = oblique_impact(theta);
    // The rebound angle at 35 deg is the closest to its bound: v_c' = v_t' - R omega' is a small
    // difference there, and the lever arm R - delta/2 (LIGGGHTS' contact radius) makes omega'
    // about 0.1 % smaller than the rigid-body value.
    expect_rel(std::string(what) + " e_t", got.e_t, th.e_t, 1e-2);
    expect_rel(std::string(what) + " omega' (rad/s)", got.omega, th.omega, 1e-2);
    expect_rel(std::string(what) + " rebound angle (deg)", got.rebound, th.rebound, 1e-2);
    // Gross sliding: the spring never sticks (F_n > 0 and |F_t| < mu F_n in no step). Steps at
    // entry and exit may exceed mu |F_n| through the tangential dashpot (LIGGGHTS convention).
    expect_abs(std::string(what) + " sticking steps", static_cast<Real>(got.raw.below_limit_steps), 0, 0);
  }
}

}  // namespace
}  // namespace talus::physics_test

namespace talus::physics_test {
namespace {

// Where gross sliding begins. Rigid-body theory: tan(theta) > 3.5 mu (1 + e) (32.52 deg). The
// spring of the tangential law shifts it: while sliding, the stored shear is held at the cap
// s = mu F_n / k_t = mu (4/3 Y* sqrt(R) delta^{3/2}) / (8 G* sqrt(R delta)) = (2 mu / (3 kappa))
// delta with kappa = 4 G* / Y* = 2 (1 - nu) / (2 - nu) (the tangential/normal stiffness ratio
// k_t/S_n). The contact keeps sliding as long as the slip velocity of the contact point, v_c = v_t
// - 3.5 mu (v_n - d delta/dt), exceeds the rate at which the cap moves, (2 mu / (3 kappa)) d
// delta/dt; the margin is smallest at separation (d delta/dt = -e v_n), so for an elastic normal
// force gross sliding holds iff tan(theta) >= mu (3.5 (1 + e) - 2 e / (3 kappa)) [DER here]. For nu
// = 0.23 and e = 1: 29.83 deg. Below it the spring sticks near the end of the contact. (The normal
// dashpot, which dominates F_n as delta -> 0, moves the e = 0.98 boundary to about 29.45 deg.) The
// Chung & Ooi curve agrees: at 30 deg their e_t is the gross-sliding value.
TEST(ChungOoi, Test4StickSlipBoundary) {
  const Real kappa = 2 * (1 - 0.23) / (2 - 0.23);
  const Real theta_elastic = std::atan(kT4Mu * (7 - 2 / (3 * kappa))) * 180 / pi;  // 29.83 deg
  // e = 1 (no dashpot), t_c/dt = 3000 to resolve the boundary to 0.05 deg.
  EXPECT_GT(oblique_impact(theta_elastic - 0.05, false, 1.0, 3000).raw.below_limit_steps, 0);
  EXPECT_EQ(oblique_impact(theta_elastic + 0.05, false, 1.0, 3000).raw.below_limit_steps, 0);
  // The benchmark itself (e = 0.98): sticking at 29 deg, gross sliding from 30 deg, where the
  // impulse-theory e_t and omega' hold to 1 % although theta < 32.52 deg.
  EXPECT_GT(oblique_impact(29.0).raw.below_limit_steps, 0);
  for (const Real theta : {30.0, 31.0, 32.0}) {
    char what[48];
    std::snprintf(what, sizeof what, "C&O T4 theta=%.0f", theta);
    const Oblique got = oblique_impact(theta);
    const Oblique th = impulse_theory(theta);
    EXPECT_EQ(got.raw.below_limit_steps, 0) << what;
    expect_rel(std::string(what) + " e_t", got.e_t, th.e_t, 1e-2);
    expect_rel(std::string(what) + " omega' (rad/s)", got.omega, th.omega, 1e-2);
    // The rebound angle passes through 0 near 32.5 deg, so it is compared in degrees here: the
    // ~0.1 % smaller omega' (lever arm R - delta/2) shifts it by ~0.03 deg.
    expect_abs(std::string(what) + " rebound angle (deg)", got.rebound, th.rebound, 0.05);
  }
  // Coulomb cap (LIGGGHTS tangential history, docs/verification.md R1, R7): without the tangential
  // dashpot, |F_t| <= mu |F_n| in every step, sliding or sticking.
  for (const Real theta : {10.0, 25.0, 45.0})
    EXPECT_EQ(oblique_impact(theta, false).raw.above_limit_steps, 0) << "theta " << theta;
}

// Partial slip (theta < 29.5 deg) against the Chung & Ooi curves (Hertz-Mindlin, digitised by
// Kratos; docs/verification.md R4), with the 10 % band Kratos uses, at t_c/dt = 1000. This law
// (k_t = 8 G* sqrt(R* delta) times the total stored shear, LIGGGHTS tangential history, tangential
// dashpot on) is not Mindlin-Deresiewicz's incremental loading and unloading, and recoils about
// 1 deg less than Hertz-Mindlin between 5 and 15 deg. So: e_t within 10 %; omega' within 10 %,
// 12 % at 5 deg (19 rad/s, a small value read off a plot spanning ~650 rad/s); the rebound angle,
// which crosses zero near 10 deg (a relative band is meaningless there), within 1.25 deg
// everywhere and 10 % from 20 deg on.
TEST(ChungOoi, Test4ObliqueImpactPartialSlip) {
  // Digitised Chung & Ooi (their omega is negative in their axes; compared as a magnitude).
  struct Row {
    Real theta, e_t, omega, rebound;
    Real omega_tol;
  };
  const Row rows[] = {{5, 0.948, 19, 3.8, 0.12},    {10, 0.687, 213, -1.6, 0.10},
                      {15, 0.624, 378, -5.5, 0.10}, {20, 0.616, 511, -7.5, 0.10},
                      {25, 0.634, 599, -7.5, 0.10}, {30, 0.684, 617, -3.5, 0.10}};
  for (const Row& row : rows) {
    char what[48];
    std::snprintf(what, sizeof what, "C&O T4 theta=%.0f", row.theta);
    const Oblique got = oblique_impact(row.theta);
    expect_rel(std::string(what) + " e_t vs C&O", got.e_t, row.e_t, 0.10);
    expect_rel(std::string(what) + " omega' (rad/s) vs C&O", got.omega, row.omega, row.omega_tol);
    expect_abs(std::string(what) + " rebound angle (deg) vs C&O", got.rebound, row.rebound, 1.25);
    if (row.theta >= 20)
      expect_rel(std::string(what) + " rebound angle (deg) vs C&O", got.rebound, row.rebound, 0.10);
  }
}

}  // namespace
}  // namespace talus::physics_test
