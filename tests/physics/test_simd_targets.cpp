// The same bits on every SIMD target (core/simd.hpp): the chute benchmark and the dense pour run
// a few hundred steps on each target this CPU runs, the scalar one included, and their final
// states (final_state.csv, every Real to 17 digits, and the time series) are compared byte for
// byte. And a regression reference pins the chute benchmark's state at step 22,000.
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "core/simd.hpp"
#include "io/config.hpp"
#include "scenario/runner.hpp"
#include "support/dem.hpp"

namespace {

using namespace talus;
using namespace talus::test_support;

const std::string kChute = std::string(TALUS_SOURCE_DIR) + "/bench/chute.toml";
const std::string kPour = std::string(TALUS_SOURCE_DIR) + "/tests/data/pour.toml";

struct TargetGuard {
  ~TargetGuard() { simd::use("best"); }
};

nlohmann::json run(const config::RunConfig& cfg, const std::filesystem::path& out, int threads) {
  RunOptions opt;
  opt.out_dir = out;
  opt.threads = threads;
  opt.progress = false;
  return run_simulation(cfg, opt);
}

void expect_same_bytes_on_every_target(const std::string& path, const std::vector<std::string>& sets) {
  TargetGuard guard;
  const auto cfg = config::load_config_file(path, sets);
  TempDir tmp("simd_targets");
  std::map<std::string, std::string> final_state, series;
  for (const std::string& target : simd::available()) {
    simd::use(target);
    const auto summary = run(cfg, tmp / target, 2);
    EXPECT_EQ(summary["simd_target"].get<std::string>(), target);
    final_state[target] = read_text(tmp / target / "final_state.csv");
    series[target] = read_text(tmp / target / "timeseries.csv");
  }
  ASSERT_TRUE(final_state.count("scalar")) << "the scalar target always runs";
  ASSERT_GT(final_state["scalar"].size(), 1000u);
  for (const auto& [target, text] : final_state) {
    EXPECT_TRUE(text == final_state["scalar"])
        << path << ": final state on " << target << " differs from scalar's";
    EXPECT_TRUE(series[target] == series["scalar"]) << path << ": time series on " << target << " differs";
  }
}

TEST(SimdTargets, ChuteSameBytesOnEveryTarget) {
  expect_same_bytes_on_every_target(kChute, {"simulation.steps=400", "simulation.warmup_steps=0",
                                             "output.write_final_state=true", "output.interval=0.00002"});
}

TEST(SimdTargets, DensePourSameBytesOnEveryTarget) {
  expect_same_bytes_on_every_target(kPour, {});  // its 400 steps
}

// Regression reference, not a physical expectation: the chute benchmark's state at step 22,000 as
// recorded from the build of 2026-12-21 whose cell sort orders each cell's particles by id and
// whose neighbour rows list their partners by increasing id (the same bits whatever order they
// came in and on any number of MPI ranks; Highway targets avx512, avx2 and scalar on an AMD EPYC,
// GCC 12.2, every target giving these bits). Any build on any CPU that drifts from them has
// changed the arithmetic (an operation's order, a contraction into an fma, a new rounding) and
// must say why and record new values. The physics is checked elsewhere against LIGGGHTS (4.3328 J
// on 1 rank, 4.3347 J on 2: bench/README.md); these pin the bits.
TEST(SimdTargets, ChuteStepTwentyTwoThousandRegressionReference) {
  const auto cfg = config::load_config_file(kChute);
  TempDir tmp("chute_reference");
  const auto s = run(cfg, tmp / "chute", 2);
  EXPECT_EQ(s["steps"].get<long long>(), 22000);
  EXPECT_EQ(s["ke_translational_J"].get<double>(), 0x1.156f0695d8efbp+2) << s["ke_translational_J"];
  EXPECT_EQ(s["ke_rotational_J"].get<double>(), 0x1.035c21300fd57p-7) << s["ke_rotational_J"];
  EXPECT_EQ(s["mean_vx_m_s"].get<double>(), 0x1.2e2948794e796p+0) << s["mean_vx_m_s"];
  EXPECT_EQ(s["neighbor_builds"].get<long long>(), 56);
}

}  // namespace
