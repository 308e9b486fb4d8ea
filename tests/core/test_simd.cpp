// The SIMD target chosen with simd::use is the one the vector loops are dispatched to, and stays
// so when the targets are listed or named again (core/simd.hpp).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/simd.hpp"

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
  try {
    simd::use("avx1024");
    FAIL() << "an unknown target was accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'avx1024'"), std::string::npos) << what;
    EXPECT_NE(what.find("scalar"), std::string::npos) << what;
  }
}

}  // namespace
