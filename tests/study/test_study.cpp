// The study reader: a grid expands to the Cartesian product (first key slowest) with readable
// folder names, [study.set] applies to every case, and each case's overrides reach its config.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "study/study.hpp"
#include "support/refusal.hpp"

namespace talus::study {
namespace {

std::string write_study(const std::string& body) {
  const auto path =
      std::filesystem::temp_directory_path() / ("talus_study_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << "[study]\nbase = \"" << TALUS_SOURCE_DIR << "/tests/data/pour.toml\"\n" << body;
  return path.string();
}

TEST(Study, GridIsTheCartesianProductFirstKeySlowest) {
  Study s = load_study(write_study(R"(
[study.set]
"simulation.steps" = 7
[grid]
"simulation.seed" = [1, 2]
"contact.grain-grain.friction" = [0.1, 0.2, 0.3]
)"));
  ASSERT_EQ(s.cases.size(), 6u);
  EXPECT_EQ(s.cases[0].name, "seed=1,friction=0.1");
  EXPECT_EQ(s.cases[2].name, "seed=1,friction=0.3");
  EXPECT_EQ(s.cases[3].name, "seed=2,friction=0.1");
  const auto configs = resolve_cases(s);
  ASSERT_EQ(configs.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(*configs[i].simulation.steps, 7) << "[study.set] reaches every case";
    EXPECT_EQ(configs[i].simulation.seed, i < 3 ? 1u : 2u);
    EXPECT_DOUBLE_EQ(configs[i].contacts[0].friction, 0.1 * static_cast<double>(i % 3 + 1));
  }
}

TEST(Study, ABadValueNamesTheCase) {
  Study s = load_study(write_study(R"(
[[case]]
name = "negative"
set = { "contact.grain-grain.friction" = -1.0 }
)"));
  talus::test_support::expect_refused<ConfigError>(
      [&] { resolve_cases(s); }, {"case \"negative\"", "friction"}, "a negative friction was accepted");
}

TEST(Study, ReplicatesAreIndependentFillsEachWithItsOwnControls) {
  const auto path =
      std::filesystem::temp_directory_path() / ("talus_study_rep_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << "[study]\nbase = \"" << TALUS_SOURCE_DIR << "/examples/quick_look.toml\"\n"
                      << R"(
controls = ["same_effective_height"]
replicates = 3
[[case]]
name = "A90"
set = { "flume.deflector_angle_deg" = 90, "flume.deflector_length" = 0.07 }
)";
  Study s = load_study(path.string());
  const auto configs = resolve_cases(s);
  ASSERT_EQ(s.cases.size(), 6u);
  ASSERT_EQ(configs.size(), 6u);
  const std::uint64_t seed = configs[0].simulation.seed;
  for (int k = 1; k <= 3; ++k) {
    const Case& c = s.cases[k - 1];
    EXPECT_EQ(c.name, "A90_r" + std::to_string(k));
    EXPECT_EQ(c.replicate_of, "A90");
    EXPECT_EQ(c.replicate, k);
    EXPECT_EQ(configs[k - 1].simulation.seed, seed + static_cast<std::uint64_t>(k - 1));
    // Its control: the same fill (seed), a plain barrier, named for the replicate.
    const std::string ctl = c.controls.at("same_effective_height");
    EXPECT_EQ(ctl, "control_B65.9mm_r" + std::to_string(k));
    const auto it =
        std::find_if(s.cases.begin(), s.cases.end(), [&](const Case& o) { return o.name == ctl; });
    ASSERT_NE(it, s.cases.end());
    EXPECT_EQ(it->replicate, k);
    EXPECT_EQ(it->replicate_of, "control_B65.9mm");
    EXPECT_EQ(configs[static_cast<std::size_t>(it - s.cases.begin())].simulation.seed,
              configs[k - 1].simulation.seed);
  }
  std::ofstream(path) << "[study]\nbase = \"" << TALUS_SOURCE_DIR
                      << "/examples/quick_look.toml\"\nreplicates = 0\n"
                      << "[[case]]\nname = \"a\"\n";
  talus::test_support::expect_refused<ConfigError>(
      [&] { load_study(path.string()); }, {"replicates", "from 1 to 1000"}, "replicates = 0 was accepted");
  std::filesystem::remove(path);
}

TEST(Study, RefusesAStudyWithoutCasesOrBase) {
  EXPECT_THROW(load_study(write_study("")), ConfigError);
  const auto path = std::filesystem::temp_directory_path() / "talus_study_nobase.toml";
  std::ofstream(path) << "[study]\nname = \"x\"\n[[case]]\nname = \"a\"\n";
  EXPECT_THROW(load_study(path.string()), ConfigError);
}

TEST(Study, FolderNamesAreSafe) {
  EXPECT_EQ(folder_name("alpha=30,L/h=0.1"), "alpha=30,L_h=0.1");
  EXPECT_EQ(folder_name(".."), "_..");
  EXPECT_EQ(folder_name("A90-L07-H07"), "A90-L07-H07");
}

}  // namespace
}  // namespace talus::study
