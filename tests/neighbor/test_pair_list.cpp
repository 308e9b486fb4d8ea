// The half neighbour list: one entry per pair (id order), history kept across rebuilds by id,
// and a restored contact that opens is cleared, so touching again starts a fresh spring.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <string>

#include "contact/pair_forces.hpp"
#include "core/error.hpp"
#include "core/simd.hpp"
#include "domain/comm.hpp"
#include "support/dem.hpp"
#include "support/refusal.hpp"

namespace talus {
namespace {

using test_support::hooke;
using test_support::material;

constexpr Real kR = 0.004, kRho = 2650, kSkin = 0.002;

struct Pair {
  ParticleStore ps;
  ContactTable table = make_contact_table({material("m", kRho)}, {hooke("m", "m", 1e5, 0.5, 0.5)}, 1.0);
  CellGrid grid;
  PairList pl{contact_history_size(NormalKind::hooke, RollingKind::none)};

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
  /// The tangential spring of the pair (the first three Reals of its history slot).
  Vec3 shear() const { return {pl.slot(0)[0], pl.slot(0)[1], pl.slot(0)[2]}; }
  Vec3 force_on_smaller_id() {
    for (auto& f : ps.f) f = Vec3{};
    for (auto& t : ps.torque) t = Vec3{};
    compute_pair_forces(ps, pl, table, NormalKind::hooke, RollingKind::none, 1e-6);
    return ps.f[1];  // id 3 is stored second
  }
};

TEST(PairList, RefusesMorePairsThanThirtyTwoBitNumbersHold) {
  EXPECT_NO_THROW(PairList::check_size(0));
  EXPECT_NO_THROW(PairList::check_size(PairList::kMaxPairs));
  EXPECT_EQ(PairList::kMaxPairs, (std::size_t{1} << 31) - 1);  // a signed 32-bit index
  talus::test_support::expect_refused<Error>([] { PairList::check_size(std::size_t{1} << 31); },
                                             {"2147483648 pairs", "at most 2147483647", "MPI ranks"},
                                             "2^31 pairs were accepted");
}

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
  const Vec3 shear = p.shear();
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
  EXPECT_EQ(p.shear(), shear);
}

TEST(PairList, RestoredContactThatOpensStartsAfreshWhenItClosesAgain) {
  // Reference: the same contact made for the first time.
  Pair fresh(-1e-5, {0, 0.1, 0});
  const Vec3 f_first = fresh.force_on_smaller_id();

  Pair p(-1e-5, {0, 0.1, 0});
  for (int s = 0; s < 5; ++s) p.force_on_smaller_id();  // a spring builds up
  p.rebuild();                                          // and is restored
  ASSERT_GT(norm(p.shear()), 0);
  p.ps.x[1].x += 2e-5;  // apart, still within the skin: the entry stays
  p.force_on_smaller_id();
  EXPECT_EQ(norm(p.shear()), 0) << "an opened contact keeps no history";
  p.ps.x[1].x -= 2e-5;  // touching again, exactly as the fresh contact
  const Vec3 f = p.force_on_smaller_id();
  EXPECT_EQ(f, f_first);
}

// The list build's candidate runs (neighbor/pair_list.cpp, partners_in_run) take a vector of
// candidates at a time on the vector targets and one at a time on the one-lane target. On the
// same particles every target must list the same pairs in the same order: a dense, polydisperse
// cloud with periodic images, ids shuffled (the id test passes about half the candidates), runs of
// every length, and centre distances near the reach (radius sums plus the skin).
TEST(PairList, VectorAndOneLaneCandidateRunsListTheSamePairsInTheSameOrder) {
  const std::vector<std::string> targets = simd::available();
  if (std::find(targets.begin(), targets.end(), "scalar") == targets.end() || targets.size() < 2)
    GTEST_SKIP() << "no vector target besides the one-lane one on this CPU";
  constexpr Real kSide = 0.06, kRmin = 0.0015, kRmax = 0.003;
  constexpr std::uint32_t kCount = 3000;
  std::mt19937 rng(2024);
  std::uniform_real_distribution<Real> u(0, 1);
  std::vector<std::uint32_t> ids(kCount);
  std::iota(ids.begin(), ids.end(), 0u);
  std::shuffle(ids.begin(), ids.end(), rng);
  ParticleStore ps;
  for (std::uint32_t k = 0; k < kCount; ++k) {
    const Vec3 x{kSide * u(rng), kSide * u(rng), kSide * u(rng)};
    ps.add({ParticleId{ids[k]}, x, {}, {}, kRmin + (kRmax - kRmin) * u(rng), kRho, 0, false});
  }
  const Real cutoff = 2 * kRmax + kSkin;
  SerialComm comm;
  comm.build_ghosts(ps, Box{{0, 0, 0}, {kSide, kSide, kSide}, {true, false, true}}, cutoff);
  ASSERT_GT(ps.n_ghost(), 0u);
  CellGrid grid;
  grid.build(ps.x, cutoff);

  auto list_on = [&](const std::string& target) {
    simd::use(target);
    PairList pl;
    pl.build(ps, grid, kSkin);
    return std::pair{pl.offset, pl.j};
  };
  const auto one_lane = list_on("scalar");
  ASSERT_GT(one_lane.second.size(), 5u * kCount) << "a dense cloud: many candidates pass";
  for (const std::string& target : targets) {
    if (target == "scalar") continue;
    const auto vector = list_on(target);
    EXPECT_EQ(vector.first, one_lane.first) << target << ": the rows' lengths differ from one lane's";
    EXPECT_EQ(vector.second, one_lane.second) << target << ": other pairs, or another order, than one lane's";
  }
  simd::use("best");
}

}  // namespace
}  // namespace talus
