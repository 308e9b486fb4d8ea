// The pair force loop skips open pairs that cannot have closed since their last check
// (PairList::recheck, System::next_travel). A skipped pair that touches would be a lost contact:
// in a dense, agitated gas every skipped pair must be apart, and the loop must find every
// overlapping pair of the list, step after step.
#include <gtest/gtest.h>

#include <random>

#include "support/dem.hpp"

namespace talus {
namespace {

using test_support::hooke;
using test_support::material;
using test_support::sphere;

TEST(PairForces, SkippedPairsAreApartAndNoContactIsMissed) {
  constexpr Real kR = 0.004, kRho = 2650, kSpacing = 2 * kR + 2e-3;  // gaps wider than the skin
  constexpr int kSide = 6;
  test_support::Scene scene;
  scene.materials = {material("m", kRho)};
  scene.contacts = {hooke("m", "m", 1e6, 0.8, 0.5)};
  const Real length = kSide * kSpacing;
  scene.box = Box{{0, 0, 0}, {length, length, length}, {true, true, true}};
  scene.gravity = {0, 0, 0};
  scene.settings.dt = 2e-6;  // contact time about 6e-5 s
  scene.settings.skin = 1e-3;
  std::mt19937 rng(12);
  std::uniform_real_distribution<Real> u(-0.5, 0.5);
  std::uint32_t id = 0;
  for (int a = 0; a < kSide; ++a)
    for (int b = 0; b < kSide; ++b)
      for (int c = 0; c < kSide; ++c) {
        const Vec3 x{(a + 0.5) * kSpacing, (b + 0.5) * kSpacing, (c + 0.5) * kSpacing};
        // a bulk drift, which the bound must not count, and a spread of 6 m/s, which it must
        const Vec3 v{2.0 + 6 * u(rng), 6 * u(rng), 6 * u(rng)};
        scene.particles.push_back(sphere(id++, x, kR, kRho, 0, v));
      }
  auto sys = scene.build();

  std::size_t contact_steps = 0, skipped = 0, entries = 0;
  for (int s = 0; s < 3000; ++s) {
    sys->step();
    const ParticleStore& ps = sys->particles();
    const PairList& pl = sys->pair_list();
    std::size_t overlapping = 0;
    for (std::size_t i = 0; i < pl.n_rows(); ++i)
      for (std::uint32_t p = pl.offset[i]; p < pl.offset[i + 1]; ++p) {
        const std::uint32_t k = pl.j[p];
        const Real rsum = ps.radius[i] + ps.radius[k];
        const Real d2 = norm2(ps.x[i] - ps.x[k]);
        const bool closed = d2 < rsum * rsum && d2 != 0;
        overlapping += closed;
        if (sys->pair_travel() < pl.recheck[p]) {
          ++skipped;
          ASSERT_FALSE(closed) << "step " << s << ": pair " << p << " skipped while touching";
          // the bound is conservative: the gap now is at least twice the travel still to go
          ASSERT_GE(std::sqrt(d2) - rsum, 2 * (pl.recheck[p] - sys->pair_travel()) - 1e-12)
              << "step " << s << ", pair " << p;
        }
      }
    entries += pl.n_pairs();
    ASSERT_EQ(sys->pair_contacts(), overlapping) << "step " << s;
    // and the list holds every touching pair (owned or image partner, smaller id first): a
    // rebuild that came late, or a list built short, would miss some
    std::size_t touching_pairs = 0;
    for (std::size_t i = 0; i < ps.n_owned(); ++i)
      for (std::size_t k = 0; k < ps.size(); ++k) {
        if (!(ps.id[i] < ps.id[k])) continue;
        const Real rsum = ps.radius[i] + ps.radius[k];
        const Real d2 = norm2(ps.x[i] - ps.x[k]);
        touching_pairs += d2 < rsum * rsum && d2 != 0;
      }
    ASSERT_EQ(overlapping, touching_pairs) << "step " << s;
    contact_steps += overlapping;
  }
  EXPECT_GT(contact_steps, 3000u) << "the gas should collide";
  // Most list entries are skipped (the gaps are wider than the skin): otherwise the first check
  // above would hold for lack of skipped pairs.
  const double skipped_share = static_cast<double>(skipped) / static_cast<double>(entries);
  EXPECT_GT(skipped_share, 0.5) << "most list entries should be skipped; skipped " << skipped_share;
}

}  // namespace
}  // namespace talus
