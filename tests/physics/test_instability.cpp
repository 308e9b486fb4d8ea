// A run that becomes unphysical stops with InstabilityError naming the step, the particle and its
// state, and the runner leaves failure.json, last_good_state.csv and a "failed" summary.json.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <regex>
#include <string>

#include "core/error.hpp"
#include "io/config.hpp"
#include "io/particle_csv.hpp"
#include "scenario/build.hpp"
#include "scenario/runner.hpp"
#include "support/configs.hpp"
#include "support/dem.hpp"

namespace {

using namespace talus;
using namespace talus::test_support;
using json = nlohmann::json;

// A glass sphere thrown at 2 m/s onto a glass plate, Hertz contact. The time step is half the
// Hertz contact time at characteristic_velocity = 1e-4 m/s (the config accepts it because
// max_time_step_fraction = 0.5), which is about 2.5 contact times at the real impact speed
// (t_c ~ v^-1/5): the sphere jumps deep into the plate in one step and is shot out.
std::string too_large_step() {
  toml::Config c;
  c.table("simulation")
      .set("steps", 400)
      .set("max_time_step_fraction", 0.5)
      .set("time_step_fraction", 0.5)
      .set("characteristic_velocity", 1e-4);
  c.domain({-0.05, -0.05, -0.05}, {0.05, 0.05, 0.1});
  c.add(toml::elastic_material("glass", 2500, 7e10, 0.3));
  c.add(toml::hertz_contact("glass", "glass", 0.9));
  c.add(toml::insert("drop", "random", "glass", {-0.006, -0.006, 0.006}, {0.006, 0.006, 0.018})
            .set("count", 1)
            .set("radius", 0.005)
            .set("velocity", Vec3{0, 0, -2}));
  c.add(toml::plane_wall("plate", "glass"));
  c.set("output.interval", 1e-4);
  return c.text();
}

void expect_names_step_particle_and_state(const std::string& m, std::int64_t& step, std::uint32_t& id) {
  std::smatch s;
  ASSERT_TRUE(std::regex_search(m, s, std::regex(R"(at step (\d+) \(t = [0-9.eE+-]+ s\))"))) << m;
  step = std::stoll(s[1]);
  ASSERT_TRUE(std::regex_search(m, s, std::regex(R"(particle id (\d+))"))) << m;
  id = static_cast<std::uint32_t>(std::stoul(s[1]));
  EXPECT_TRUE(std::regex_search(m, std::regex(R"(x = \([^)]+\) m)"))) << m;
  EXPECT_TRUE(std::regex_search(m, std::regex(R"(v = \([^)]+\) m/s)"))) << m;
  EXPECT_TRUE(std::regex_search(m, std::regex(R"(omega = \([^)]+\) rad/s)"))) << m;
  EXPECT_NE(m.find("max_velocity"), std::string::npos) << m;
}

/// Runs `text` through run_simulation in a temp dir and checks the failure files.
void expect_failed_run(const std::string& text, const std::string& base_dir, std::size_t particles) {
  const auto cfg = config::load_config_string(text, "<unstable>", base_dir);
  {
    // Straight through the System: the step that blows up throws.
    auto built = build_system(cfg);
    System& sys = *built.system;
    sys.setup();
    std::string message;
    std::int64_t at = -1;
    try {
      for (std::int64_t k = 0; k < built.derived.steps; ++k) sys.step();
    } catch (const InstabilityError& e) {
      message = e.what();
      at = sys.step_count();
    }
    ASSERT_FALSE(message.empty()) << "the run did not become unstable";
    std::int64_t step = 0;
    std::uint32_t id = 0;
    expect_names_step_particle_and_state(message, step, id);
    EXPECT_EQ(step, at);
    bool known = false;
    for (std::size_t i = 0; i < sys.particles().n_owned(); ++i)
      known = known || sys.particles().id[i].value == id;
    EXPECT_TRUE(known) << "the named particle exists";
  }
  TempDir tmp("unstable");
  RunOptions opt;
  opt.out_dir = tmp.path();
  opt.progress = false;
  std::string message;
  try {
    run_simulation(cfg, opt);
  } catch (const InstabilityError& e) {
    message = e.what();
  }
  ASSERT_FALSE(message.empty()) << "run_simulation must rethrow InstabilityError";
  std::int64_t step = 0;
  std::uint32_t id = 0;
  expect_names_step_particle_and_state(message, step, id);

  ASSERT_TRUE(std::filesystem::exists(tmp / "failure.json"));
  const json failure = json::parse(read_text(tmp / "failure.json"));
  EXPECT_EQ(failure["error"].get<std::string>(), message);
  EXPECT_EQ(failure["step"].get<std::int64_t>(), step);
  EXPECT_EQ(failure["last_good_state"].get<std::string>(), "last_good_state.csv");
  EXPECT_LE(failure["last_good_time_s"].get<double>(), failure["time_s"].get<double>());
  EXPECT_GT(failure["time_s"].get<double>(), 0.0);

  ASSERT_TRUE(std::filesystem::exists(tmp / "last_good_state.csv"));
  const auto last_good = io::read_particles_csv(tmp / "last_good_state.csv");
  EXPECT_EQ(last_good.size(), particles);
  for (const auto& p : last_good) {
    EXPECT_TRUE(is_finite(p.position) && is_finite(p.velocity)) << "particle " << p.id.value;
    EXPECT_LE(norm(p.velocity), cfg.simulation.max_velocity) << "the last good state is good";
  }

  const json summary = json::parse(read_text(tmp / "summary.json"));
  EXPECT_EQ(summary["status"].get<std::string>(), "failed");
  EXPECT_EQ(summary["error"].get<std::string>(), message);
  EXPECT_EQ(summary["steps"].get<std::int64_t>(), step);
  EXPECT_FALSE(std::filesystem::exists(tmp / "final_state.csv")) << "no final state for a failed run";
}

TEST(Instability, TimeStepFarTooLargeStopsTheRun) {
  const std::string text = too_large_step();
  const auto cfg = config::load_config_string(text, "<unstable>");
  const auto built = build_system(cfg);
  // The premise: the step is a large multiple of the contact time at the actual impact speed.
  const ContactParams& p = built.system->contacts()(0, 0);
  const Real m = 2500 * 4.0 / 3.0 * std::numbers::pi * 0.005 * 0.005 * 0.005;
  const Real tc_impact = estimate_normal_impact(p, 0.005, m, 2.0).duration;
  EXPECT_GT(built.derived.time_step / tc_impact, 2.0) << "dt / t_c at 2 m/s";
  expect_failed_run(text, ".", 1);
}

TEST(Instability, DeeplyOverlappingParticlesStopTheRun) {
  // Two spheres from a file, overlapping by 90 % of a radius: the spring sends them apart at
  // delta sqrt(k_n / m*) = 3.6e-3 m * sqrt(4e6 / 3.55e-4) = 380 m/s relative, 190 m/s each, above
  // max_velocity = 100 m/s.
  TempDir tmp("overlap");
  write_text(tmp / "pair.csv",
             "id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s\n"
             "5,0.0,0.0,0.0,0.004,0,0,0\n"
             "9,0.0044,0.0,0.0,0.004,0,0,0\n");
  toml::Config c = toml::granular({.wall = "", .kn = 4e6});
  c.set("simulation.steps", 1000).set("simulation.time_step", 1e-7);
  c.domain({-0.1, -0.1, -0.1}, {0.1, 0.1, 0.1}).set("gravity.vector", Vec3{0, 0, 0});
  c.add(toml::file_insert("pair", "grain", "pair.csv"));
  expect_failed_run(c.text(), tmp.path().string(), 2);
}

}  // namespace
