// The thread shares of core/parallel.hpp: contiguous, covering [0, n) once, balanced by weight,
// and share_of inverting them; the spin barrier of the fused step loop.
#include <gtest/gtest.h>

#include <numeric>
#include <vector>

#include "core/parallel.hpp"

namespace talus {
namespace {

void expect_cover(const Split& s, std::size_t n, int nt) {
  ASSERT_EQ(s.shares(), nt);
  EXPECT_EQ(s.begin(0), 0u);
  EXPECT_EQ(s.end(nt - 1), n);
  for (int t = 0; t < nt; ++t) {
    EXPECT_LE(s.begin(t), s.end(t));
    for (std::size_t i = s.begin(t); i < s.end(t); ++i) ASSERT_EQ(s.share_of(i), t) << "item " << i;
  }
}

TEST(Split, EvenSplitIsTheSplitOfParallelRanges) {
  for (const int nt : {1, 2, 3, 7}) {
    const Split s = even_split(1001, nt);
    expect_cover(s, 1001, nt);
    for (int t = 0; t <= nt; ++t)
      EXPECT_EQ(s.bounds[static_cast<std::size_t>(t)], detail::share_begin(1001, t, nt));
  }
}

TEST(Split, WeightedSplitBalancesADensePileAgainstADiluteFront) {
  // 1000 particles: the first 200 weigh 10 (a dense pile), the rest 1. Half the total, 1400, is
  // reached at particle 140, so two shares are [0, 140) and [140, 1000).
  std::vector<std::uint32_t> w(1000, 1);
  for (std::size_t i = 0; i < 200; ++i) w[i] = 10;
  const Split s = weighted_split(w, 2);
  expect_cover(s, 1000, 2);
  EXPECT_EQ(s.end(0), 140u);
  // Three shares: a third of 2800 (933.3) is first reached at 94 particles (940), two thirds
  // (1866.7) at 187 (1870), both inside the pile.
  const Split s3 = weighted_split(w, 3);
  expect_cover(s3, 1000, 3);
  EXPECT_EQ(s3.end(0), 94u);
  EXPECT_EQ(s3.end(1), 187u);
}

TEST(Split, WeightedSplitOfUniformWeightsIsEven) {
  const std::vector<std::uint32_t> w(999, 5);
  const Split s = weighted_split(w, 3);
  expect_cover(s, 999, 3);
  EXPECT_EQ(s.end(0), 333u);
  EXPECT_EQ(s.end(1), 666u);
}

TEST(Split, AFasterThreadTakesAProportionalPart) {
  // Uniform weights; the second of two threads runs three times as fast: a quarter and three
  // quarters. Three threads of capacity 2, 1, 1: a half and two quarters.
  const std::vector<std::uint32_t> w(1000, 3);
  const Split s = weighted_split(w, std::vector<double>{1.0, 3.0});
  expect_cover(s, 1000, 2);
  EXPECT_EQ(s.end(0), 250u);
  const Split s3 = weighted_split(w, std::vector<double>{2.0, 1.0, 1.0});
  expect_cover(s3, 1000, 3);
  EXPECT_EQ(s3.end(0), 500u);
  EXPECT_EQ(s3.end(1), 750u);
}

TEST(Split, AGrainMovesEachInnerBoundToItsNearestMultiple) {
  // Uniform weights: over 999 items the even bounds are 333 and 666 (three shares), over 1000 it
  // is 500 (two). With a grain of 64 they move to 320, 640 and 512; the ends stay.
  const std::vector<std::uint32_t> w(999, 5);
  const Split s = weighted_split(w, std::vector<double>(3, 1.0), 64);
  expect_cover(s, 999, 3);
  EXPECT_EQ(s.end(0), 320u);
  EXPECT_EQ(s.end(1), 640u);
  const Split s2 = weighted_split(std::vector<std::uint32_t>(1000, 1), std::vector<double>(2, 1.0), 64);
  expect_cover(s2, 1000, 2);
  EXPECT_EQ(s2.end(0), 512u);
  // Fewer items than a grain: the bounds stay in order inside the range.
  const Split tiny = weighted_split(std::vector<std::uint32_t>(40, 1), std::vector<double>(3, 1.0), 64);
  expect_cover(tiny, 40, 3);
}

TEST(Split, MoreSharesThanItemsLeavesEmptySharesAtTheEnd) {
  const Split s = weighted_split(std::vector<std::uint32_t>(2, 1), 4);
  expect_cover(s, 2, 4);
  const Split e = weighted_split({}, 2);
  expect_cover(e, 0, 2);
}

}  // namespace
}  // namespace talus

// Every thread publishes a value, meets the others, and must then see every thread's value of
// this round (none of the last): with the barrier's wait removed, or its orderings relaxed on a
// machine that reorders, the readers see stale slots. Four threads on two cores also run through
// the yield after the spin.
TEST(SpinBarrier, EveryThreadSeesTheOthersWritesOfTheRound) {
  constexpr int kThreads = 4, kRounds = 3000;
  talus::SpinBarrier barrier(kThreads);
  std::vector<long> slot(kThreads * 16, -1);  // a cache line apart
  std::vector<int> stale(kThreads, 0);
#pragma omp parallel num_threads(kThreads)
  {
    const int t = omp_get_thread_num();
    for (int r = 0; r < kRounds; ++r) {
      slot[static_cast<std::size_t>(t) * 16] = static_cast<long>(r) * kThreads + t;
      barrier.wait(t);
      for (int u = 0; u < kThreads; ++u)
        if (slot[static_cast<std::size_t>(u) * 16] != static_cast<long>(r) * kThreads + u) ++stale[t];
      barrier.wait(t);  // nobody writes the next round before everyone has read this one
    }
  }
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(stale[t], 0) << "thread " << t;
}
