// The SIMD target chosen with simd::use is the one the vector loops are dispatched to, and stays
// so when the targets are listed or named again (core/simd.hpp).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/simd.hpp"
#include "support/refusal.hpp"

namespace {

using namespace talus;

struct TargetGuard {
  ~TargetGuard() { simd::use("best"); }
};

TEST(Simd, EachTargetChosenIsTheOneDispatchedAndStaysChosen) {
  TargetGuard guard;
  const std::vector<std::string> targets = simd::available();
  ASSERT_GE(targets.size(), 2u) << "a vector target and the scalar one";
  ASSERT_EQ(targets.back(), "scalar");
  for (const std::string& target : targets) {
    SCOPED_TRACE("target " + target);
    simd::use(target);
    EXPECT_EQ(simd::active(), target);
    // listing the targets (which asks the CPU again) must not undo the choice
    EXPECT_EQ(simd::available(), targets);
    EXPECT_EQ(simd::active(), target);
    EXPECT_EQ(simd::active(), target);
  }
  simd::use("best");
  EXPECT_EQ(simd::active(), targets.front());
}

TEST(Simd, UnknownTargetIsRefusedNamingTheAllowedOnes) {
  TargetGuard guard;
  talus::test_support::expect_refused<ConfigError>([] { simd::use("avx1024"); }, {"'avx1024'", "scalar"},
                                                   "an unknown target was accepted");
}

}  // namespace
