// Periodic images (docs/verification.md R7): a contact across a periodic face is the same contact
// as inside the box; its tangential history survives the particles crossing the face (and the
// neighbour rebuilds that wrap them); and shifting a whole periodic system changes nothing but
// round-off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "scenario/insertion.hpp"
#include "support/dem.hpp"

namespace {

using namespace talus;
using namespace talus::test_support;

constexpr Real kL = 0.125;       // m, box edge (binary exact)
constexpr Real kR = 0.00390625;  // m, 2^-8
constexpr Real kRho = 2650;      // kg/m^3
constexpr Real kKn = 1e3;        // N/m

Scene periodic_scene(std::array<bool, 3> periodic) {
  Scene s;
  s.materials = {material("grain", kRho)};
  s.contacts = {hooke("grain", "grain", kKn, 0.7, 0.4)};
  s.gravity = {};
  s.box = Box{{0, 0, 0}, {kL, kL, kL}, periodic};
  s.settings.dt = hooke_contact_time(kKn, 0.5 * sphere_mass(kR, kRho), 0.7) / 64;
  s.settings.skin = 0.0009765625;  // 2^-10 m
  return s;
}

/// Minimum-image difference a - b in a fully periodic box of edge kL.
Vec3 min_image(Vec3 d) {
  for (int a = 0; a < 3; ++a) d[a] -= kL * std::round(d[a] / kL);
  return d;
}

struct PairState {
  Vec3 f1, f2, t1, t2, x1, x2;
};

PairState pair_state(const System& sys) {
  const ParticleStore& ps = sys.particles();
  const std::size_t i1 = index_of(ps, 1), i2 = index_of(ps, 2);
  return {ps.f[i1], ps.f[i2], ps.torque[i1], ps.torque[i2], ps.x[i1], ps.x[i2]};
}

TEST(Periodic, ContactAcrossTheFaceEqualsTheInteriorContact) {
  // B near the upper x face, A the minimum image of B + d across it; every coordinate, velocity
  // and shift is a short binary fraction, so both geometries are exact.
  const Vec3 d{7.5 * 0.0009765625, 0.0009765625, 0.00048828125};  // |d| = 7.58e-3 m < 2R
  const Vec3 xb_face{kL - 4 * 0.0009765625, 0.0625, 0.0625};
  const Vec3 xa_face = xb_face + d - Vec3{kL, 0, 0};
  const Vec3 xb_in = xb_face - Vec3{kL / 2, 0, 0}, xa_in = xb_in + d;
  ASSERT_GT(xa_face.x, 0.0);
  const Vec3 va{-0.25, 0.5, 0.125}, vb{0.125, -0.25, 0}, wa{10, -20, 5}, wb{0, 4, -8};
  auto make = [&](const Vec3& xa, const Vec3& xb) {
    Scene s = periodic_scene({true, true, true});
    s.particles = {sphere(1, xa, kR, kRho, 0, va, wa), sphere(2, xb, kR, kRho, 0, vb, wb)};
    return s.build();
  };
  auto across = make(xa_face, xb_face);
  auto inside = make(xa_in, xb_in);
  ASSERT_EQ(across->pair_contacts(), 1u);
  ASSERT_EQ(inside->pair_contacts(), 1u);
  ASSERT_GT(across->particles().n_ghost(), 0u);
  {
    const PairState p = pair_state(*across), q = pair_state(*inside);
    EXPECT_EQ(p.f1, q.f1) << "force on A, bitwise";
    EXPECT_EQ(p.f2, q.f2);
    EXPECT_EQ(p.t1, q.t1) << "torque on A, bitwise";
    EXPECT_EQ(p.t2, q.t2);
    EXPECT_GT(norm(p.f1), 0.1);
  }
  // The whole contact (tangential history included) and the separation: the positions are no
  // longer exact, so equal to round-off.
  Real worst_f = 0, worst_x = 0, fmax = 0;
  for (int k = 0; k < 300; ++k) {
    across->step();
    inside->step();
    const PairState p = pair_state(*across), q = pair_state(*inside);
    worst_f = std::max({worst_f, norm(p.f1 - q.f1), norm(p.t1 - q.t1) / kR});
    worst_x = std::max({worst_x, norm(min_image(p.x1 - q.x1 - Vec3{kL / 2, 0, 0})),
                        norm(min_image(p.x2 - q.x2 - Vec3{kL / 2, 0, 0}))});
    fmax = std::max(fmax, norm(q.f1));
  }
  EXPECT_EQ(inside->pair_contacts(), 0u) << "the pair has separated by the end";
  expect_abs("periodic: force across the face vs inside, relative to the peak", worst_f / fmax, 0, 1e-12);
  expect_abs("periodic: trajectory across the face vs inside (m)", worst_x, 0, 1e-13);
}

TEST(Periodic, TangentialHistorySurvivesCrossingTheFace) {
  // An oblique, sticking-then-sliding collision of two spheres that drift together through the
  // periodic x face while in contact; the skin is small, so the lists are rebuilt (and the
  // spheres wrapped) several times during the contact. The reference is the same collision
  // without the drift, in the middle of the box, with a skin so large that its lists are never
  // rebuilt during the contact (forces depend only on relative motion: Galilean invariance);
  // the drifting collision in the middle of the box is compared too.
  const Real drift = 3.0;  // m/s, common x velocity
  const Vec3 vrel{0.4, 0.1, -0.5};
  auto make = [&](Real x_start, Real v_drift, Real skin) {
    Scene s = periodic_scene({true, false, false});
    s.settings.skin = skin;
    const Vec3 xa{x_start, 0.0625, 0.0625};
    const Vec3 xb = xa + Vec3{-0.5 * 0.0009765625, 0, 2 * kR + 0.0001220703125};
    s.particles = {sphere(1, xa, kR, kRho, 0, {v_drift, 0, 0}),
                   sphere(2, xb, kR, kRho, 0, Vec3{v_drift, 0, 0} + vrel)};
    return s.build();
  };
  // Chosen so the spheres reach the face about half-way through the contact.
  const Real x_face = kL - 0.004;
  const Real small_skin = 0.00048828125;  // 2^-11 m: a rebuild every ~0.08 ms at 3 m/s
  auto across = make(x_face, drift, small_skin);
  auto inside = make(x_face - kL / 2, drift, small_skin);
  auto ref = make(x_face - kL / 2, 0, 0.02);
  std::int64_t contact_steps = 0, wraps = 0, sliding = 0;
  std::size_t builds_in_contact = 0, ref_builds_in_contact = 0;
  Real worst_across = 0, worst_inside = 0, fmax = 0, ft_max = 0;
  Real x_prev = across->particles().x[index_of(across->particles(), 1)].x;
  for (int k = 0; k < 3000; ++k) {
    const std::size_t builds = across->n_builds(), ref_builds = ref->n_builds();
    across->step();
    inside->step();
    ref->step();
    const PairState p = pair_state(*across), q = pair_state(*inside), r = pair_state(*ref);
    if (ref->pair_contacts() == 1) {
      ++contact_steps;
      builds_in_contact += across->n_builds() - builds;
      ref_builds_in_contact += ref->n_builds() - ref_builds;
      if (p.x1.x < x_prev - kL / 2) ++wraps;
      const Vec3 n = (r.x1 - r.x2) / norm(r.x1 - r.x2);
      const Real fn = dot(r.f1, n);
      const Real ft = norm(r.f1 - n * fn);
      ft_max = std::max(ft_max, ft);
      if (ft >= 0.4 * std::abs(fn) * (1 - 1e-9)) ++sliding;
    }
    x_prev = p.x1.x;
    auto diff = [&](const PairState& a) {
      return std::max({norm(a.f1 - r.f1), norm(a.f2 - r.f2), norm(a.t1 - r.t1) / kR, norm(a.t2 - r.t2) / kR});
    };
    worst_across = std::max(worst_across, diff(p));
    worst_inside = std::max(worst_inside, diff(q));
    fmax = std::max(fmax, norm(r.f1));
  }
  ASSERT_GT(contact_steps, 20);
  EXPECT_EQ(ref->pair_contacts(), 0u);
  EXPECT_EQ(across->pair_contacts(), 0u);
  EXPECT_EQ(wraps, 1) << "sphere 1 crossed the face while in contact";
  EXPECT_GE(builds_in_contact, 3u) << "neighbour rebuilds during the contact";
  EXPECT_EQ(ref_builds_in_contact, 0u) << "the reference keeps its first lists";
  EXPECT_GT(sliding, 0) << "the contact reached the Coulomb limit";
  EXPECT_LT(sliding, contact_steps) << "and stuck part of the time";
  EXPECT_GT(ft_max, 0.05 * fmax);
  expect_abs("periodic: history across the face and rebuilds, force vs unrebuilt reference (rel. to peak)",
             worst_across / fmax, 0, 1e-10);
  expect_abs("periodic: history through rebuilds inside the box, force vs reference (rel. to peak)",
             worst_inside / fmax, 0, 1e-10);
}

TEST(Periodic, ShiftedSystemGivesTheSameTrajectories) {
  // 300 spheres with random velocities in a fully periodic box, many collisions; the copy has
  // every position shifted by s (mod L). Round-off differs (other images, other cell order), so
  // the trajectories agree to round-off over a short horizon (docs/verification.md R7: <= 1e-12).
  const Vec3 shift{0.3 * kL, 0.71 * kL, 0.13 * kL};
  Rng rng(42);
  std::vector<ParticleInit> base;
  std::vector<std::pair<Vec3, Real>> placed;
  std::uint32_t id = 1;
  while (base.size() < 300) {
    const Real r = rng.uniform(0.6, 1.0) * kR;
    const Vec3 x{rng.uniform(0, kL), rng.uniform(0, kL), rng.uniform(0, kL)};
    bool ok = true;
    for (const auto& [y, ry] : placed)
      if (norm(min_image(x - y)) < r + ry) ok = false;
    if (!ok) continue;
    placed.emplace_back(x, r);
    base.push_back(sphere(id++, x, r, kRho, 0, {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)},
                          {rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-50, 50)}));
  }
  auto make = [&](const Vec3& s_shift) {
    Scene s = periodic_scene({true, true, true});
    s.particles = base;
    for (auto& p : s.particles) {
      p.position += s_shift;
      for (int a = 0; a < 3; ++a) p.position[a] -= kL * std::floor(p.position[a] / kL);
    }
    return s.build();
  };
  auto a = make({});
  auto b = make(shift);
  std::size_t contacts = 0;
  for (int k = 0; k < 400; ++k) {
    a->step();
    b->step();
    contacts += a->pair_contacts();
  }
  EXPECT_GT(contacts, 400u) << "the test needs collisions";
  std::map<std::uint32_t, std::size_t> ib;
  for (std::size_t i = 0; i < b->particles().n_owned(); ++i) ib[b->particles().id[i].value] = i;
  Real worst_x = 0, worst_v = 0;
  const ParticleStore& pa = a->particles();
  const ParticleStore& pb = b->particles();
  for (std::size_t i = 0; i < pa.n_owned(); ++i) {
    const std::size_t j = ib.at(pa.id[i].value);
    worst_x = std::max(worst_x, norm(min_image(pb.x[j] - pa.x[i] - shift)));
    worst_v = std::max(worst_v, norm(pb.v[j] - pa.v[i]));
  }
  expect_abs("periodic: shifted system, positions (m, 400 steps)", worst_x, 0, 1e-12 * kL);
  expect_abs("periodic: shifted system, velocities (m/s, 400 steps)", worst_v, 0, 1e-10);
}

}  // namespace
