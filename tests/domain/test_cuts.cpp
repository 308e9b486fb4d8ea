// Where MpiComm::balance puts the cuts between the ranks' slabs (domain/cuts.hpp): equal shares
// of the binned work, every slab at least the narrowest allowed width.
#include "domain/cuts.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

namespace talus {
namespace {

TEST(WorkBins, CoverTheBoxAtAFractionOfTheNarrowestSlab) {
  const WorkBins b = WorkBins::over(-1.0, 4.0, 0.1, 2);
  EXPECT_EQ(b.count, 320u);  // 4 m in bins of 0.1 / 8 m
  EXPECT_EQ(b.bin_of(-1.0), 0u);
  EXPECT_EQ(b.bin_of(-5.0), 0u);  // outside: the end bins
  EXPECT_EQ(b.bin_of(3.0), 319u);
  EXPECT_EQ(b.bin_of(1.0), 160u);
  EXPECT_EQ(WorkBins::over(0, 1, 1, 4).count, 64u);  // at least 16 a rank
}

TEST(AddWork, SharesTheTimeByWeight) {
  const WorkBins b{0, 4, 4};
  std::vector<double> hist(4, 0.0);
  const std::vector<Vec3> x{{0.5, 0, 0}, {1.5, 0, 0}, {1.6, 0, 0}, {3.5, 0, 0}};
  const std::vector<std::uint32_t> w{1, 2, 1, 4};
  add_work(hist, b, x, w, 8.0);
  EXPECT_DOUBLE_EQ(hist[0], 1.0);
  EXPECT_DOUBLE_EQ(hist[1], 3.0);
  EXPECT_DOUBLE_EQ(hist[2], 0.0);
  EXPECT_DOUBLE_EQ(hist[3], 4.0);
  // no weights (or none for these particles): equal shares
  std::vector<double> even(4, 0.0);
  add_work(even, b, x, {}, 8.0);
  EXPECT_DOUBLE_EQ(even[0], 2.0);
  EXPECT_DOUBLE_EQ(even[1], 4.0);
  EXPECT_DOUBLE_EQ(even[3], 2.0);
  EXPECT_DOUBLE_EQ(std::accumulate(even.begin(), even.end(), 0.0), 8.0);
}

TEST(EqualWorkCuts, SplitTheWorkIntoEqualShares) {
  // uniform work over [0, 10): cuts at 10 r / ranks
  const WorkBins b{0, 10, 100};
  const std::vector<double> uniform(100, 1.0);
  const std::vector<Real> c = equal_work_cuts(uniform, b, 4, 0.5);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_NEAR(c[0], 2.5, 1e-12);
  EXPECT_NEAR(c[1], 5.0, 1e-12);
  EXPECT_NEAR(c[2], 7.5, 1e-12);
  // work rising linearly with x (bin k holds k + 1/2): half of it lies above x = 10 / sqrt(2)
  std::vector<double> ramp(100);
  for (std::size_t k = 0; k < ramp.size(); ++k) ramp[k] = static_cast<double>(k) + 0.5;
  const std::vector<Real> r = equal_work_cuts(ramp, b, 2, 0.5);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NEAR(r[0], 10 / std::sqrt(2.0), 0.01);  // within a tenth of a bin
}

TEST(EqualWorkCuts, KeepEverySlabAtLeastTheNarrowestWidth) {
  // all the work in the first bin: the cuts crowd as far down as the width allows
  const WorkBins b{0, 10, 100};
  std::vector<double> first(100, 0.0);
  first[0] = 1.0;
  const std::vector<Real> c = equal_work_cuts(first, b, 3, 2.0);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_NEAR(c[0], 2.0, 1e-12);
  EXPECT_NEAR(c[1], 4.0, 1e-12);
  // all in the last: as far up
  std::vector<double> last(100, 0.0);
  last[99] = 1.0;
  const std::vector<Real> d = equal_work_cuts(last, b, 3, 2.0);
  EXPECT_NEAR(d[0], 6.0, 1e-12);
  EXPECT_NEAR(d[1], 8.0, 1e-12);
  // one rank: no cut
  EXPECT_TRUE(equal_work_cuts(first, b, 1, 2.0).empty());
}

}  // namespace
}  // namespace talus
