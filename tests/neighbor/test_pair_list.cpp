// The half neighbour list: one entry per pair (id order), history kept across rebuilds by id,
// and a restored contact that opens is cleared, so touching again starts a fresh spring.
#include <gtest/gtest.h>

#include "contact/pair_forces.hpp"
#include "support/dem.hpp"

namespace talus {
namespace {

using test_support::hooke;
using test_support::material;

constexpr Real kR = 0.004, kRho = 2650, kSkin = 0.002;

struct Pair {
  ParticleStore ps;
  ContactTable table{{material("m", kRho)}, {hooke("m", "m", 1e5, 0.5, 0.5)}, 1.0};
  CellGrid grid;
  PairList pl;

  Pair(Real gap, const Vec3& v2) {
    ParticleInit a{ParticleId{7}, {0, 0, 0}, {}, {}, kR, kRho, 0, false};
    ParticleInit b{ParticleId{3}, {2 * kR + gap, 0, 0}, v2, {}, kR, kRho, 0, false};
    ps.add(a);
    ps.add(b);
    rebuild();
  }
  void rebuild() {
    const auto saved = pl.save_history(ps);
    grid.build(ps.x, 2 * kR + kSkin);
    pl.build(ps, grid, kSkin);
    pl.restore_history(ps, saved);
  }
  Vec3 force_on_smaller_id() {
    for (auto& f : ps.f) f = Vec3{};
    for (auto& t : ps.torque) t = Vec3{};
    compute_pair_forces(ps, pl, table, NormalKind::hooke, RollingKind::none, 1e-6);
    return ps.f[1];  // id 3 is stored second
  }
};

TEST(PairList, OneEntryPerPairInIdOrder) {
  Pair p(-1e-5, {});
  ASSERT_EQ(p.pl.n_pairs(), 1u);
  // the row belongs to the smaller id (3, index 1) and points at id 7 (index 0)
  EXPECT_EQ(p.pl.offset[1] - p.pl.offset[0], 0u);
  EXPECT_EQ(p.pl.offset[2] - p.pl.offset[1], 1u);
  EXPECT_EQ(p.pl.j[p.pl.offset[1]], 0u);
}

TEST(PairList, HistoryFollowsIdsThroughARebuild) {
  Pair p(-1e-5, {0, 0.1, 0});  // overlapping and sliding along y
  p.force_on_smaller_id();
  const Vec3 shear = p.pl.shear[0];
  ASSERT_GT(norm(shear), 0);
  // As System::rebuild does: save by id, reorder the particles, rebuild, restore.
  const auto saved = p.pl.save_history(p.ps);
  const std::uint32_t reversed[] = {1, 0};
  p.ps.permute_owned(reversed);
  ASSERT_EQ(p.ps.id[0].value, 3u);
  p.grid.build(p.ps.x, 2 * kR + kSkin);
  p.pl.build(p.ps, p.grid, kSkin);
  p.pl.restore_history(p.ps, saved);
  ASSERT_EQ(p.pl.n_pairs(), 1u);
  EXPECT_EQ(p.pl.shear[0], shear);
}

TEST(PairList, RestoredContactThatOpensStartsAfreshWhenItClosesAgain) {
  // Reference: the same contact made for the first time.
  Pair fresh(-1e-5, {0, 0.1, 0});
  const Vec3 f_first = fresh.force_on_smaller_id();

  Pair p(-1e-5, {0, 0.1, 0});
  for (int s = 0; s < 5; ++s) p.force_on_smaller_id();  // a spring builds up
  p.rebuild();                                           // and is restored
  ASSERT_GT(norm(p.pl.shear[0]), 0);
  p.ps.x[1].x += 2e-5;  // apart, still within the skin: the entry stays
  p.force_on_smaller_id();
  EXPECT_EQ(norm(p.pl.shear[0]), 0) << "an opened contact keeps no history";
  p.ps.x[1].x -= 2e-5;  // touching again, exactly as the fresh contact
  const Vec3 f = p.force_on_smaller_id();
  EXPECT_EQ(f, f_first);
}

}  // namespace
}  // namespace talus
