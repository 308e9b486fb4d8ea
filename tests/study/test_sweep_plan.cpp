// The plan every way of running a sweep shares: --list names each case's index and the case whose
// settled hopper it waits for, an index out of range is refused naming the range, and the
// fingerprint that --case checks a folder against changes with any case's configuration, its name
// or the study's, and with nothing else.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>

#include "core/error.hpp"
#include "study/study.hpp"
#include "study/sweep_plan.hpp"

namespace talus::study {
namespace {

namespace fs = std::filesystem;

SweepPlan plan_of(const std::string& body) {
  const fs::path path = fs::temp_directory_path() / ("talus_plan_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << "[study]\nname = \"p\"\nbase = \"" << TALUS_SOURCE_DIR << "/tests/data/pour.toml\"\n"
                      << body;
  SweepPlan p = plan_sweep(load_study(path.string()), fs::temp_directory_path() / "talus_plan_out");
  fs::remove(path);
  return p;
}

constexpr const char* kGrid = "[grid]\n\"simulation.seed\" = [1, 2, 3]\n";

TEST(SweepPlan, ListsEveryCaseWithItsIndex) {
  const SweepPlan p = plan_of(kGrid);
  EXPECT_EQ(
      list_cases(p),
      "# study p: 3 cases. after: the index of the case whose settled hopper this one starts from (run that "
      "one first), or -\n# "
      "index\tcase\trole\tafter\n0\tseed=1\tcase\t-\n1\tseed=2\tcase\t-\n2\tseed=3\tcase\t-\n");
}

TEST(SweepPlan, AnIndexOutOfRangeIsRefusedNamingTheRange) {
  const SweepPlan p = plan_of(kGrid);
  EXPECT_EQ(checked_case_index(p, 2), 2u);
  for (const long long bad : {-1LL, 3LL, 1LL << 40}) {
    try {
      checked_case_index(p, bad);
      ADD_FAILURE() << bad << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(
          std::string(e.what()).find(fmt::format("--case = {}: study 'p' has 3 cases (expected 0 to 2", bad)),
          std::string::npos)
          << e.what();
    }
  }
}

TEST(SweepPlan, TheFingerprintFollowsTheCasesAndNothingElse) {
  const std::string print = plan_of(kGrid).fingerprint;
  EXPECT_EQ(print.size(), 16u);
  EXPECT_EQ(plan_of(kGrid).fingerprint, print);                                        // the same study
  EXPECT_EQ(plan_of(std::string("# a comment\n") + kGrid).fingerprint, print);         // not a case
  EXPECT_NE(plan_of("[grid]\n\"simulation.seed\" = [1, 2, 4]\n").fingerprint, print);  // a value
  EXPECT_NE(plan_of("[grid]\n\"simulation.seed\" = [1, 3, 2]\n").fingerprint, print);  // the order
  EXPECT_NE(plan_of(std::string("[study.set]\n\"simulation.steps\" = 9\n") + kGrid).fingerprint, print);
}

}  // namespace
}  // namespace talus::study
