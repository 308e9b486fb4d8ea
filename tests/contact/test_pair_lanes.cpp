// The pair loop takes one closed pair a lane of the CPU's vectors (contact/pair_forces.cpp) and
// must give the bits of the one-pair-at-a-time contact law, on every SIMD target: a dense,
// agitated bed is run with lanes on each target and one pair at a time, and every position,
// velocity, spin and force compared exactly. The bed has every branch the lanes turn into
// selects: two materials whose pairs differ in friction, damping, tensile damping and history
// frame; free spheres against glued ones (m* and I_r of the free one); spinning and still pairs
// (CDT with zero relative spin); sticking and sliding contacts, fully mobilised rolling springs;
// and closed-pair counts that leave partial batches. Hooke and Hertz, each with no rolling
// resistance, CDT and EPSD.
#include <gtest/gtest.h>

#include <random>

#include "contact/pair_forces.hpp"
#include "core/simd.hpp"
#include "support/dem.hpp"

namespace talus {
namespace {

using test_support::hooke;
using test_support::material;
using test_support::sphere;

struct Run {
  std::vector<Vec3> x, v, w, f;
  std::size_t contacts = 0;
};

Run run_bed(config::NormalModel normal, config::RollingModel rolling, bool lanes) {
  constexpr Real kRho = 2650;
  test_support::Scene scene;
  scene.materials = {material("sand", kRho), material("rock", kRho)};
  auto ss = hooke("sand", "sand", 1e6, 0.5, 0.7);
  auto sr = hooke("sand", "rock", 2e6, 0.3, 0.4);
  sr.tensile_damping = false;
  sr.tangential_frame = config::TangentialFrame::rotate;
  auto rr = hooke("rock", "rock", 1e6, 0.8, 0.2);
  for (auto* c : {&ss, &sr, &rr}) {
    c->normal = normal;
    // Hertz's k_spec: about Hooke's stiffness at the bed's overlaps (k_n = k_spec sqrt(R* delta))
    if (normal == config::NormalModel::hertz) c->normal_stiffness = *c->normal_stiffness * 2000;
    c->rolling = rolling;
    c->rolling_damping = 0.3;
    c->rolling_friction = 0.3;
  }
  rr.rolling_lever = config::RollingLever::particle_radius;
  scene.contacts = {ss, sr, rr};
  const Real side = 0.06;
  scene.box = Box{{0, 0, 0}, {side, side, side}, {true, true, true}};
  scene.gravity = {2.0, 0, -9.81};
  scene.settings.dt = 1e-6;
  scene.settings.skin = 1e-3;
  std::mt19937 rng(7);
  std::uniform_real_distribution<Real> u(-0.5, 0.5);
  std::uint32_t id = 0;
  // Spheres of two sizes on a lattice a little closer than their diameters: most touch at once.
  const int per_side = 8;
  const Real spacing = side / per_side;
  for (int a = 0; a < per_side; ++a)
    for (int b = 0; b < per_side; ++b)
      for (int c = 0; c < per_side; ++c) {
        const Vec3 x{(a + 0.5 + 0.05 * u(rng)) * spacing, (b + 0.5 + 0.05 * u(rng)) * spacing,
                     (c + 0.5 + 0.05 * u(rng)) * spacing};
        const Real r = (id % 3 == 0 ? 0.45 : 0.53) * spacing;
        const MaterialIndex m = id % 4 == 0 ? 1 : 0;
        const bool fixed = id % 11 == 0;
        const bool still = id % 5 == 0;  // no spin: pairs of two still spheres have none to resist
        const Vec3 v = fixed ? Vec3{} : Vec3{0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng)};
        const Vec3 w = fixed || still ? Vec3{} : Vec3{60 * u(rng), 60 * u(rng), 60 * u(rng)};
        scene.particles.push_back(sphere(id++, x, r, kRho, m, v, w, fixed));
      }
  pair_lanes_enabled() = lanes;
  auto sys = scene.build();
  Run out;
  for (int s = 0; s < 400; ++s) {
    sys->step();
    out.contacts += sys->pair_contacts();
  }
  pair_lanes_enabled() = true;
  const ParticleStore& ps = sys->particles();
  const std::size_t n = ps.n_owned();
  out.x.resize(n);
  out.v.resize(n);
  out.w.resize(n);
  out.f.resize(n);
  for (std::size_t i = 0; i < n; ++i) {  // by id: the cell sort orders both runs alike, but say so
    const std::size_t k = ps.id[i].value;
    out.x[k] = ps.x[i];
    out.v[k] = ps.v[i];
    out.w[k] = ps.omega[i];
    out.f[k] = ps.f[i];
  }
  return out;
}

void expect_same(const Run& a, const Run& b) {
  ASSERT_EQ(a.x.size(), b.x.size());
  EXPECT_EQ(a.contacts, b.contacts);
  for (std::size_t k = 0; k < a.x.size(); ++k) {
    ASSERT_EQ(a.x[k], b.x[k]) << "position of id " << k;
    ASSERT_EQ(a.v[k], b.v[k]) << "velocity of id " << k;
    ASSERT_EQ(a.w[k], b.w[k]) << "spin of id " << k;
    ASSERT_EQ(a.f[k], b.f[k]) << "force on id " << k;
  }
}

void expect_same_bits(config::NormalModel normal, config::RollingModel rolling) {
  simd::use("scalar");
  const Run single = run_bed(normal, rolling, false);
  EXPECT_GT(single.contacts, 400u * single.x.size()) << "the bed should be dense (over one contact a sphere)";
  for (const std::string& target : simd::available()) {
    SCOPED_TRACE("target " + target);
    simd::use(target);
    expect_same(run_bed(normal, rolling, true), single);
  }
  simd::use("best");
}

TEST(PairLanes, HookeWithCdtRollingSameBitsOnEveryTarget) {
  expect_same_bits(config::NormalModel::hooke, config::RollingModel::cdt);
}
TEST(PairLanes, HookeWithoutRollingSameBitsOnEveryTarget) {
  expect_same_bits(config::NormalModel::hooke, config::RollingModel::none);
}
TEST(PairLanes, HookeWithEpsdRollingSameBitsOnEveryTarget) {
  expect_same_bits(config::NormalModel::hooke, config::RollingModel::epsd);
}
TEST(PairLanes, HookeWithProjectedEpsdRollingSameBitsOnEveryTarget) {
  expect_same_bits(config::NormalModel::hooke, config::RollingModel::epsd_projected);
}
TEST(PairLanes, HertzWithCdtRollingSameBitsOnEveryTarget) {
  expect_same_bits(config::NormalModel::hertz, config::RollingModel::cdt);
}
TEST(PairLanes, HertzWithEpsdRollingSameBitsOnEveryTarget) {
  expect_same_bits(config::NormalModel::hertz, config::RollingModel::epsd);
}

}  // namespace
}  // namespace talus
