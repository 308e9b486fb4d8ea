// The two forms of the EPSD rolling resistance (Ai et al. 2011 model C) at a single contact.
// LIGGGHTS 3.8 rolling_friction epsd, talus' default (`rolling = "epsd"`): the spring torque is
// capped at the full mobilisation torque mu_r R* |F_n| with F_n the total normal force (damping
// included), and the stored spring is not turned as the contact turns. `rolling = "epsd_projected"`
// caps with the elastic force k_n delta and keeps the spring in the current tangent plane.
#include <gtest/gtest.h>

#include <cmath>

#include "io/contact_description.hpp"
#include "support/dem.hpp"

namespace {

using namespace talus;
using namespace talus::test_support;

constexpr Real kKn = 1e4, kDelta = 1e-6, kMuR = 0.3, kLever = 0.002;

struct Step {
  Real fn;        // total normal force on i, N
  Vec3 torque_i;  // N m
  Vec3 spring;    // the stored spring torque after the step, N m
};

/// One Hooke contact along z (k_n = 1e4 N/m, e = 0.5) with EPSD rolling, a stored spring
/// `spring`, approaching or separating at `vn` (m/s along the normal), no spin and no slip.
Step step(config::RollingModel form, Vec3 spring, Real vn) {
  config::ContactPair c = hooke("grain", "grain", kKn, 0.5, 0.5);
  c.rolling = form;
  c.rolling_friction = kMuR;
  const ContactTable table = make_contact_table({material("grain", 2650)}, {c}, 1.0);
  ContactInput in;
  in.n = Vec3{0, 0, 1};
  in.delta = kDelta;
  in.rstar = 0.002;
  in.mstar = 1e-3;
  in.cri = in.crj = 0.002;
  in.vrel = Vec3{0, 0, vn};
  in.inertia_r = 1.4 * 1e-3 * 0.002 * 0.002;
  in.rolling_lever = kLever;
  ContactState s;
  s.rolling = spring;
  const ContactOutput out = contact_kernel<HookeNormal, EpsdRolling>(table(0, 0), in, 1e-6, s);
  return {dot(out.force_i, in.n), out.torque_i, s.rolling};
}

TEST(Rolling, EpsdCapsWithTheTotalNormalForce) {
  // Separating at 1 m/s: the damping outweighs k_n delta = 0.01 N and F_n pulls. A stretched
  // spring (1 N m) is far beyond either cap: the torque is the cap.
  const Step liggghts = step(config::RollingModel::epsd, {1, 0, 0}, 1.0);
  ASSERT_LT(liggghts.fn, 0);
  EXPECT_NEAR(norm(liggghts.torque_i), kMuR * kLever * std::abs(liggghts.fn), 1e-12 * std::abs(liggghts.fn))
      << "LIGGGHTS: mu_r R* |F_n|, F_n total";
  const Step projected = step(config::RollingModel::epsd_projected, {1, 0, 0}, 1.0);
  EXPECT_NEAR(norm(projected.torque_i), kMuR * kLever * kKn * kDelta, 1e-15)
      << "projected: mu_r R* k_n delta";
  // Approaching, the damping pushes: the LIGGGHTS cap is above the elastic one.
  const Step pushed = step(config::RollingModel::epsd, {1, 0, 0}, -0.01);
  ASSERT_GT(pushed.fn, kKn * kDelta);
  EXPECT_NEAR(norm(pushed.torque_i), kMuR * kLever * pushed.fn, 1e-12 * pushed.fn);
}

TEST(Rolling, EpsdKeepsTheStoredSpringAsTheContactTurns) {
  // A spring left from before the normal turned to z: part of it now lies along the normal. Below
  // the cap and without spin nothing is added; LIGGGHTS keeps it whole, the projected form drops
  // the normal part.
  const Vec3 spring{1e-9, 0, 1e-9};
  const Step liggghts = step(config::RollingModel::epsd, spring, 0.0);
  EXPECT_EQ(liggghts.spring, spring);
  EXPECT_NEAR(norm(liggghts.torque_i - spring), 0, 1e-24);
  const Step projected = step(config::RollingModel::epsd_projected, spring, 0.0);
  EXPECT_EQ(projected.spring, (Vec3{1e-9, 0, 0}));
  EXPECT_NEAR(norm(projected.torque_i - Vec3{1e-9, 0, 0}), 0, 1e-24);
}

}  // namespace
