// The Coulomb limit at the end of a contact, where the damping pulls (tensile_damping = true, the
// LIGGGHTS default of limitForce off): LIGGGHTS 3.8 (gran tangential_history) caps the spring at
// mu |F_n| with F_n the total normal force, damping included, so a pulling contact still carries
// friction mu |F_n|; no tangential damping is added while it slides, and the spring is reset to
// -F_t / k_t. With tensile_damping = false (limitForce on) F_n is clipped at zero and so is the
// friction.
#include <gtest/gtest.h>

#include <cmath>

#include "io/contact_description.hpp"
#include "support/dem.hpp"

namespace {

using namespace talus;
using namespace talus::test_support;

struct Tail {
  Real fn;     // normal force on i, N (negative: pulling)
  Vec3 ft;     // tangential force on i, N
  Vec3 shear;  // the spring after the step, m
  Real kt;     // N/m
};

/// One Hooke contact (k_n = 1e4 N/m, e = 0.5, mu = 0.5) separating at 1 m/s with a tiny overlap and
/// a stretched spring, so that the spring force exceeds any Coulomb limit and the damping
/// outweighs the elastic force.
Tail tail(bool tensile) {
  config::ContactPair c = hooke("grain", "grain", 1e4, 0.5, 0.5);
  c.tensile_damping = tensile;
  const ContactTable table = make_contact_table({material("grain", 2650)}, {c}, 1.0);
  const ContactParams& p = table(0, 0);
  ContactInput in;
  in.n = Vec3{0, 0, 1};
  in.delta = 1e-6;
  in.rstar = 0.002;
  in.mstar = 1e-3;
  in.cri = in.crj = 0.002;
  in.vrel = Vec3{0.1, 0, 1.0};  // separating along n, slipping along x
  ContactState s;
  s.shear = Vec3{-1e-3, 0, 0};
  const ContactOutput out = contact_kernel<HookeNormal, NoRolling>(p, in, 1e-6, s);
  const Real fn = dot(out.force_i, in.n);
  return {fn, out.force_i - in.n * fn, s.shear, p.hooke.k_t};
}

TEST(Tangential, PullingContactKeepsFrictionOfTheTotalNormalForce) {
  const Tail t = tail(true);
  ASSERT_LT(t.fn, 0) << "the damping should outweigh the elastic force at this speed";
  EXPECT_NEAR(norm(t.ft), 0.5 * std::abs(t.fn), 1e-12 * std::abs(t.fn)) << "|F_t| = mu |F_n|";
  EXPECT_GT(t.ft.x, 0) << "friction opposes the spring's stretch along -x";
  const Vec3 reset = t.ft * (-1.0 / t.kt);
  EXPECT_NEAR(norm(t.shear - reset), 0, 1e-15) << "spring reset to -F_t / k_t";
}

TEST(Tangential, WithoutTensileDampingTheTailCarriesNoFriction) {
  const Tail t = tail(false);
  EXPECT_EQ(t.fn, 0) << "F_n clipped at zero";
  EXPECT_EQ(norm(t.ft), 0) << "mu |F_n| = 0";
}

}  // namespace
