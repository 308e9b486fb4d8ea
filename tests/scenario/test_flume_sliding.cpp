// The flume's measurements against a case with a closed-form answer: a monolayer of spheres, apart
// from each other, at rest on a frictionless base when the gate opens with gravity already at the
// slope. Nothing but the base touches a sphere until the first reaches the barrier, and the base
// pushes only along its normal, so every sphere slides with a = g sin(theta) along x:
//   x_i(t) = x_i(0) + a t^2 / 2,  v(t) = a t            (t after release)
// From that alone (not from the program's output) the test computes
//   - the time the front reaches plane U and its speed there, v_U = sqrt(2 a (x_U - x_front(0)));
//   - the impact time: the leading sphere touches the bed-normal barrier when x = x_barrier - r,
//     detected at the first sample after that (resolution: the output interval), as the contact
//     is soft enough to last longer than two intervals (t_c ~ pi sqrt(m / k_n)): a lone sphere's
//     shorter bounce could fall between two samples and be missed;
//   - the depth at U: one layer, the sphere diameter (its solid fraction in U exceeds the threshold);
//   - the kinetic energy in region U at every sample before impact, sum over the spheres whose centre
//     is in U of m (a t)^2 / 2.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/log.hpp"
#include "io/config.hpp"
#include "scenario/runner.hpp"
#include "support/configs.hpp"

namespace {

using namespace talus;
namespace fs = std::filesystem;

constexpr double kRadius = 0.004, kWidth = 0.03, kDensity = 2650, kGravity = 9.81, kSlopeDeg = 26;
constexpr double kGateToBarrier = 0.3, kUOffset = 0.02, kULength = 0.04, kInterval = 0.001;
constexpr int kRows = 10, kColumns = 3;  // along x, across y; 10 mm apart (2 mm gaps)
constexpr double kSpacing = 0.01;
constexpr double kStiffness = 1e3;  // N/m: soft, so that a contact lasts longer than two samples

struct Sphere {
  double x, y;
};

std::vector<Sphere> layer() {
  std::vector<Sphere> s;
  for (int i = 0; i < kRows; ++i)
    for (int j = 0; j < kColumns; ++j) s.push_back({-0.005 - kSpacing * i, 0.005 + kSpacing * j});
  return s;
}

void write_layer(const fs::path& file) {
  std::ofstream out(file);
  out << "id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s\n";
  int id = 1;
  for (const Sphere& s : layer())
    out << fmt::format("{},{},{},{},{},0,0,0\n", id++, s.x, s.y, kRadius, kRadius);
}

std::string sliding_flume(const fs::path& settled) {
  namespace toml = talus::test_support::toml;
  toml::Config c = toml::granular({.grain = "sand", .wall = "wall", .density = kDensity, .kn = kStiffness});
  c.set("simulation.time_step", 1e-5).set("output.interval", kInterval);
  c.set_all("contact", "friction", 0.0).set_all("contact", "restitution", 0.5);
  c.add(toml::Table("flume", false,
                    {{"material", "sand"},
                     {"wall_material", "wall"},
                     {"particles", kRows * kColumns},
                     {"radius", kRadius},
                     {"width", kWidth},
                     {"slope_deg", kSlopeDeg},
                     {"gravity", kGravity},
                     {"hopper_length", 0.1},
                     {"hopper_volume", 0.0003},
                     {"gate_to_barrier", kGateToBarrier},
                     {"channel_after_barrier", 0.3},
                     {"barrier_height", 0.02},
                     {"barrier_orientation", "bed_normal"},
                     {"region_u_offset", kUOffset},
                     {"region_u_length", kULength},
                     {"depth_solid_fraction", 0.2},
                     {"tilt_duration", 0.0},
                     {"tilt_hold", 0.0},
                     {"run_after_impact", 0.02},
                     {"max_flow_time", 1.0},
                     {"settled_state", settled.string()},
                     {"plots", false}}));
  return c.text();
}

struct Row {
  std::string stage;
  double after_release, ke_u, ke_u_rot;
};

std::vector<Row> read_timeseries(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  for (std::stringstream h(line); std::getline(h, line, ',');) header.push_back(line);
  const auto col = [&](const std::string& name) {
    for (std::size_t k = 0; k < header.size(); ++k)
      if (header[k] == name) return k;
    ADD_FAILURE() << "timeseries.csv has no column " << name;
    return std::size_t{0};
  };
  const std::size_t stage = col("stage"), t = col("time_after_release_s"), ke = col("ke_U_translational_J"),
                    kr = col("ke_U_rotational_J");
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    for (std::stringstream r(line); std::getline(r, line, ',');) cells.push_back(line);
    rows.push_back({cells[stage], std::stod(cells[t]), std::stod(cells[ke]), std::stod(cells[kr])});
  }
  return rows;
}

TEST(FlumeSliding, FrontDepthImpactAndEnergyInUFollowTheSlidingLayer) {
  log::set_level(log::Level::warn);
  const fs::path dir = fs::temp_directory_path() / fmt::format("talus_flume_sliding_{}", ::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  write_layer(dir / "layer.csv");
  const config::RunConfig cfg =
      config::load_config_string(sliding_flume(dir / "layer.csv"), "sliding", ".", {});
  RunOptions opt;
  opt.out_dir = dir / "run";
  opt.progress = false;
  opt.threads = 1;
  const nlohmann::json s = run_simulation(cfg, opt);

  const double a = kGravity * std::sin(kSlopeDeg * std::numbers::pi / 180);
  const double mass = kDensity * 4.0 / 3.0 * std::numbers::pi * std::pow(kRadius, 3);
  const double x_front = -0.005;  // the leading row
  const double x_u_in = kGateToBarrier - kUOffset - kULength, x_u_out = kGateToBarrier - kUOffset;

  // The front reaches plane U (interpolated between samples: the front is quadratic in time, the
  // interpolation linear, an error of a dt^2 / 8 in position, some 1e-6 of the speed).
  const double t_u = std::sqrt(2 * (x_u_in - x_front) / a);
  EXPECT_NEAR(s.at("plane_u_time_s").get<double>(), t_u, 1e-5);
  EXPECT_NEAR(s.at("front_velocity_at_impact_m_s").get<double>(), a * t_u, 1e-4 * a * t_u);

  // Contact with the barrier, seen at the first sample after it, still pressing (the compression
  // lasts about half the contact time, longer than one interval).
  ASSERT_GT(std::numbers::pi * std::sqrt(mass / kStiffness) / 2, kInterval);
  const double t_contact = std::sqrt(2 * (kGateToBarrier - kRadius - x_front) / a);
  const double t_impact = s.at("impact_time_s").get<double>();
  EXPECT_GE(t_impact, t_contact);
  EXPECT_LE(t_impact, t_contact + kInterval * (1 + 1e-9));

  // One layer deep: 9 to 15 spheres in U of 40 mm x 30 mm x 8 mm, solid fraction 0.25 to 0.42 > 0.2.
  EXPECT_DOUBLE_EQ(s.at("flow_depth_at_U_m").get<double>(), 2 * kRadius);

  // Energy in U at every sample of the flow before the first sphere reaches the barrier.
  int compared = 0;
  for (const Row& r : read_timeseries(opt.out_dir / "timeseries.csv")) {
    if (r.stage != "flow" || r.after_release >= t_contact) continue;
    const double t = r.after_release, shift = a * t * t / 2;
    int in_u = 0;
    for (const Sphere& sp : layer())
      if (sp.x + shift >= x_u_in && sp.x + shift <= x_u_out) ++in_u;
    const double expected = in_u * mass * (a * t) * (a * t) / 2;
    EXPECT_NEAR(r.ke_u, expected, 1e-6 * mass * a * a * t * t + 1e-15)
        << "at t = " << t << " s, " << in_u << " in U";
    EXPECT_NEAR(r.ke_u_rot, 0.0, 1e-15) << "at t = " << t << " s";
    if (in_u > 0) ++compared;
  }
  EXPECT_GT(compared, 5) << "too few samples with spheres in U";
  fs::remove_all(dir);
}

}  // namespace
