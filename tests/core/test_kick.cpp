// The half-kick pass runs a vector of particles at a time on every SIMD target this CPU has
// (core/simd.hpp), the rest one at a time; a particle's result must not depend on which path or
// target it took (the thread shares, and so the blocks, move with the thread count). Each target
// against the one-particle pass on the same random states, bit for bit: every array and every
// flag, with glued particles, an unstable one, and skin tests on both sides of the limit.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include "core/kick.hpp"
#include "core/simd.hpp"

namespace talus {
namespace {

struct State {
  std::vector<Vec3> x, v, omega, f, torque;
  std::vector<Vec3f> x0;
  std::vector<Real> inv_mass, inv_inertia, mass;
  KickArrays arrays() {
    return {x.data(),        v.data(),           omega.data(), f.data(), torque.data(),
            inv_mass.data(), inv_inertia.data(), mass.data(),  x0.data()};
  }
};

State random_state(std::size_t n, unsigned seed, Real limit, bool with_unstable) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<Real> u(-1, 1);
  auto vec = [&](Real s) { return Vec3{s * u(rng), s * u(rng), s * u(rng)}; };
  State s;
  for (std::size_t i = 0; i < n; ++i) {
    const Real m = 1e-3 * (1.5 + u(rng));
    const bool glued = i % 11 == 5;
    s.mass.push_back(m);
    s.inv_mass.push_back(glued ? 0 : 1 / m);
    s.inv_inertia.push_back(glued ? 0 : 1 / (0.4 * m * 1.6e-5));
    s.x.push_back(vec(0.5));
    // displaced from the build by up to twice the skin limit: the test falls either way
    const Vec3 x0 = s.x.back() + vec(1.2 * limit);
    s.x0.push_back({static_cast<float>(x0.x), static_cast<float>(x0.y), static_cast<float>(x0.z)});
    s.v.push_back(glued ? Vec3{} : vec(2));
    s.omega.push_back(glued ? Vec3{} : vec(50));
    s.f.push_back(vec(0.05));
    s.torque.push_back(vec(1e-4));
  }
  if (with_unstable) s.f[n / 2] = {1e12, 0, 0};  // a runaway in the middle of a block
  return s;
}

void expect_same(const std::vector<Vec3>& a, const std::vector<Vec3>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)), 0) << what << " differs";
}

void expect_vector_and_scalar_passes_agree() {
  const Real dt = 5e-7, skin = 1e-3;
  const KickParams p{dt, {4.3, 0, -8.8}, 0.25 * skin * skin, 100.0 * 100.0};
  int moved_seen = 0, still_seen = 0, bad_seen = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    const std::size_t n = 37 + seed % 9;
    for (const bool finish : {false, true}) {
      for (const bool with_unstable : {false, true}) {
        // small displacements in most runs, so that some ranges stay under the limit
        const Real limit = seed % 3 == 0 ? 0.5 * skin : 0.02 * skin;
        for (const std::size_t begin : {std::size_t{0}, std::size_t{3}}) {
          const std::size_t end = n - seed % 5;
          State a = random_state(n, seed, limit, with_unstable), b = a;
          const KickFlags ra = kick_drift(finish, begin, end, a.arrays(), p);
          const KickFlags rb = kick_drift_scalar(finish, begin, end, b.arrays(), p);
          EXPECT_EQ(ra.moved, rb.moved) << "seed " << seed;
          EXPECT_EQ(ra.bad, rb.bad) << "seed " << seed;
          EXPECT_EQ(ra.vlo, rb.vlo) << "seed " << seed;
          EXPECT_EQ(ra.vhi, rb.vhi) << "seed " << seed;
          expect_same(a.x, b.x, "x");
          expect_same(a.v, b.v, "v");
          expect_same(a.omega, b.omega, "omega");
          expect_same(a.f, b.f, "f");
          expect_same(a.torque, b.torque, "torque");
          moved_seen += rb.moved;
          still_seen += !rb.moved;
          bad_seen += rb.bad;
        }
      }
    }
  }
  // the cases the comparison is meant to cover did occur
  EXPECT_GT(moved_seen, 0);
  EXPECT_GT(still_seen, 0);
  EXPECT_GT(bad_seen, 0);
}

TEST(Kick, VectorAndScalarPassesAgreeToTheBitOnEveryTarget) {
  const std::vector<std::string> targets = simd::available();
  ASSERT_GE(simd::compiled().size(), 2u) << "the binary has a vector target and the scalar one";
  ASSERT_EQ(targets.back(), "scalar");
  for (const std::string& target : targets) {
    SCOPED_TRACE("target " + target);
    simd::use(target);
    ASSERT_EQ(simd::active(), target);
    expect_vector_and_scalar_passes_agree();
  }
  simd::use("best");
}

TEST(Kick, UnstableParticleIsLeftAtTheEndOfThePreviousStep) {
  const KickParams p{1e-6, {0, 0, -9.81}, 1.0, 100.0 * 100.0};
  State s = random_state(16, 7, 1e-3, true);
  const State before = s;
  const KickFlags r = kick_drift(true, 0, 16, s.arrays(), p);
  ASSERT_TRUE(r.bad);
  const std::size_t k = 8;
  const Real hm = 0.5 * p.dt * before.inv_mass[k];
  EXPECT_EQ(s.x[k], before.x[k]);
  EXPECT_EQ(s.v[k], kick(before.v[k], before.f[k], hm)) << "the previous step's second half-kick only";
  EXPECT_EQ(s.f[k], before.f[k]) << "its force kept for the report";
}

}  // namespace
}  // namespace talus
