// The flume scenario: the barrier/deflector convention against every run of Ng et al. (2017)
// Table 3 (tests/data/ng2017_table3.csv, the paper's and the computed B and R_c), the refusals of
// bad input before any step, and a reduced flume run end to end (mass conserved particle by
// particle, impact detected, energy in U dropping at impact, settled state reused).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/log.hpp"
#include "io/builtin_configs.hpp"
#include "io/config.hpp"
#include "scenario/flume.hpp"
#include "scenario/flume_geometry.hpp"
#include "scenario/flume_run.hpp"
#include "scenario/runner.hpp"
#include "support/configs.hpp"

namespace {

using namespace talus;
namespace fs = std::filesystem;

std::string source_dir() { return TALUS_SOURCE_DIR; }

// A flume of 300 soft spheres: fill, settle, tilt and flow in a few seconds.
std::string tiny_flume() {
  namespace toml = talus::test_support::toml;
  toml::Config c = toml::granular({.grain = "sand", .wall = "wall"});
  c.set("simulation.time_step", 1e-5).set("simulation.seed", 7);
  c.set_all("contact", "rolling", "cdt").set_all("contact", "rolling_friction", 0.3);
  c.contact("sand", "sand").set("friction", 0.7);
  c.contact("sand", "wall").set("friction", 0.42);
  c.add(toml::Table("flume", false,
                    {{"material", "sand"},
                     {"wall_material", "wall"},
                     {"particles", 300},
                     {"radius", 0.004},
                     {"width", 0.03},
                     {"hopper_length", 0.1},
                     {"hopper_volume", 0.0003},
                     {"gate_to_barrier", 0.3},
                     {"channel_after_barrier", 0.3},
                     {"barrier_height", 0.02},
                     {"deflector_angle_deg", 90.0},
                     {"deflector_length", 0.01},
                     {"fill_friction", 0.1},
                     {"tilt_duration", 0.05},
                     {"tilt_hold", 0.05},
                     {"run_after_impact", 0.3},
                     {"max_flow_time", 1.0},
                     {"deadzone_times", toml::Value::array({0.4})},
                     {"plots", false}}));
  return c.text();
}
const std::string kTiny = tiny_flume();

config::RunConfig tiny(const std::vector<std::string>& sets = {}) {
  return config::load_config_string(kTiny, "tiny", ".", sets);
}

/// The ConfigError message of planning (and checking the settled state of) the flume.
std::string refusal(const std::vector<std::string>& sets) {
  try {
    const config::RunConfig cfg = tiny(sets);
    const FlumePlan plan = plan_flume(cfg);
    if (!cfg.flume->settled_state.empty()) check_settled_state(plan, *cfg.flume, cfg.flume->settled_state);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

struct Row {
  std::map<std::string, std::string> v;
  double num(const std::string& k) const { return std::stod(v.at(k)); }
};

std::vector<Row> table3() {
  std::ifstream in(source_dir() + "/tests/data/ng2017_table3.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) header.push_back(h);
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ls(line);
    Row r;
    std::size_t k = 0;
    for (std::string c; std::getline(ls, c, ','); ++k) r.v[header.at(k)] = c;
    rows.push_back(r);
  }
  return rows;
}

config::Flume deflector(double alpha, double b) {
  config::Flume f;
  f.slope_deg = 26;
  f.barrier_height = b;
  f.deflector_angle_deg = alpha;
  return f;
}

TEST(FlumeGeometry, ReproducesTheComputedColumnsOfTable3) {
  const auto rows = table3();
  ASSERT_EQ(rows.size(), 33u);
  for (const Row& r : rows) {
    SCOPED_TRACE(r.v.at("run_id"));
    const double alpha = r.num("angle_deg"), L = r.num("L_mm") / 1000;
    // Table 3 rounds to 0.1 mm: half of that on B or R_c, and on l through 1 / sin(alpha).
    const double tol = 0.05e-3 + 1e-12;
    if (r.v.at("given") == "B") {
      // B and the plate length given: R_c follows.
      config::Flume f = deflector(alpha, r.num("B_paper_mm") / 1000);
      f.deflector_length = r.num("l_mm") / 1000;
      const FlumeGeometry g = derive_flume_geometry(f);
      EXPECT_NEAR(g.Rc, r.num("Rc_computed_mm") / 1000, tol + 0.05e-3);
      EXPECT_NEAR(g.L, L, tol);
      // The R_c target gives the plate back.
      config::Flume t = deflector(alpha, r.num("B_paper_mm") / 1000);
      t.effective_height = g.Rc;
      EXPECT_NEAR(derive_flume_geometry(t).l, g.l, 1e-12);
    } else {
      // L and R_c given (B derived in the table): with the computed B, R_c comes back as given.
      config::Flume f = deflector(alpha, r.num("B_computed_mm") / 1000);
      f.deflector_horizontal_length = L;
      const FlumeGeometry g = derive_flume_geometry(f);
      EXPECT_NEAR(g.Rc, r.num("Rc_paper_mm") / 1000, tol);
      EXPECT_NEAR(g.l, r.num("l_mm") / 1000, 0.05e-3 / std::sin(alpha * M_PI / 180) + 1e-12);
    }
  }
}

TEST(FlumeGeometry, PointsAgreeWithTheDerivedLengths) {
  config::Flume f = deflector(30, 0.1);
  f.deflector_length = 0.07;
  f.gate_to_barrier = 0.8;
  const FlumeGeometry g = derive_flume_geometry(f);
  // The tip lies R_c above the base along the vertical, L upstream of the barrier horizontally.
  EXPECT_NEAR(height_above_base(g, g.tip), g.Rc, 1e-12);
  EXPECT_NEAR(height_above_base(g, g.top), g.B, 1e-12);
  const double c = std::cos(g.slope), s = std::sin(g.slope);
  const double horizontal = (g.tip.x - g.top.x) * c + (g.tip.z - g.top.z) * s;  // world horizontal
  EXPECT_NEAR(-horizontal, g.L, 1e-12);
  EXPECT_NEAR(g.highest, 0.1 + 0.07 * std::cos(M_PI / 6), 1e-12);
  // A bed-normal barrier: along the bed axes, no tan(theta) term.
  f.barrier_orientation = config::BarrierOrientation::bed_normal;
  const FlumeGeometry n = derive_flume_geometry(f);
  EXPECT_NEAR(n.Rc, 0.1 + 0.07 * std::cos(M_PI / 6), 1e-12);
  EXPECT_NEAR(n.foot.x - n.tip.x, 0.035, 1e-12);
  EXPECT_NEAR(n.tip.z, n.Rc, 1e-12);
}

TEST(FlumeGeometry, ControlBarrierHasNoDeflector) {
  config::Flume f;
  f.barrier_height = 0.066;
  const FlumeGeometry g = derive_flume_geometry(f);
  EXPECT_FALSE(g.has_deflector);
  EXPECT_EQ(g.Rc, 0.066);
  EXPECT_EQ(g.highest, 0.066);
  EXPECT_EQ(g.l, 0.0);
}

TEST(FlumeConfig, RefusesBadInputNamingKeyAndValue) {
  struct Case {
    std::vector<std::string> sets;
    std::vector<std::string> want;
  };
  const std::vector<Case> cases{
      {{"flume.barrier_height=0"}, {"[flume] barrier_height = 0", "barrier_height > 0"}},
      {{"flume.barrier_height=-0.1"}, {"barrier_height = -0.1"}},
      {{"flume.deflector_angle_deg=0"}, {"deflector_angle_deg = 0", "0 < deflector_angle_deg <= 90"}},
      {{"flume.deflector_angle_deg=95"}, {"deflector_angle_deg = 95"}},
      {{"flume.deflector_horizontal_length=0.01"},
       {"deflector_length = 0.01 and deflector_horizontal_length = 0.01", "at most one of"}},
      {{"flume.effective_height=0.03"}, {"deflector_length = 0.01 and effective_height = 0.03"}},
      // A deflector longer than the channel between gate and barrier.
      {{"flume.deflector_angle_deg=30", "flume.deflector_length=0.5"},
       {"deflector tip lies at x = ", "upstream of the gate", "deflector_length = 0.5"}},
      {{"flume.deflector_length=0.5"},
       {"deflector tip ends", "below the channel base", "deflector_length = 0.5"}},
      {{"flume.particles=3000"}, {"hopper_volume = 0.0003", "too small for particles = 3000", "0.64"}},
      {{"flume.region_u_length=0.4"}, {"region U", "upstream of the gate", "region_u_length"}},
      {{"flume.region_d_offset=0.29"}, {"region D", "past the channel end", "region_d_offset"}},
      {{"flume.effective_height=0.05", "flume.deflector_length=0.0"}, {"deflector_length = 0"}},
      {{"flume.particles=0"}, {"particles = 0"}},
      {{"flume.slope_deg=95"}, {"slope_deg = 95"}},
      {{"flume.barrier_orientation=slanted"},
       {"barrier_orientation = \"slanted\"", "\"vertical\", \"bed_normal\""}},
      {{"flume.deadzone_times=[0.5, 0.2]"}, {"deadzone_times", "increasing"}},
      {{"flume.stations=[5.0]"}, {"stations[0] = 5 m upstream", "outside the channel", "expected"}},
      {{"flume.stations=[0.0001]"}, {"stations[0] = 0.0001 m upstream", "outside the channel"}},
      {{"flume.stations=[0]"}, {"stations", "distances > 0 m upstream"}},
      {{"flume.stations=[0.1, 0.1]"}, {"stations", "distinct distances; elements 0 and 1"}},
      {{"flume.widht=0.1"}, {"unknown key 'widht'", "did you mean 'width'"}},
      {{"simulation.duration=1"}, {"[simulation] duration is given", "[flume] stages set the run length"}},
      {{"domain.lo=[0,0,0]"}, {"[domain] is given together with [flume]"}},
      {{"flume.wall_material=steel"}, {"wall_material = \"steel\""}},
      {{"flume.width=0.01"}, {"width = 0.01", "periodic image"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.sets.front());
    const std::string msg = refusal(c.sets);
    for (const auto& w : c.want) EXPECT_NE(msg.find(w), std::string::npos) << msg;
  }
  // The plate fits but the angle makes the R_c target unreachable: at 64 deg R_c hardly depends on l.
  const std::string msg = refusal({"flume.deflector_length=0.0", "flume.deflector_angle_deg=30"});
  EXPECT_NE(msg.find("deflector_length = 0"), std::string::npos) << msg;
  try {
    config::Flume f = deflector(30, 0.1);
    f.effective_height = 0.05;  // below B with a plate rising upstream: no l > 0 gives it
    derive_flume_geometry(f);
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("effective_height = 0.05"), std::string::npos) << e.what();
  }
  EXPECT_EQ(refusal({}), "(accepted)");
}

// The default hopper volume follows the width: a width too narrow for the periodic images is the
// cause named, not the hopper it leaves too small.
TEST(FlumeConfig, ANarrowWidthIsNamedBeforeTheDefaultHopper) {
  const config::RunConfig cfg = config::load_config_string(config::builtin_quick_look_config(),
                                                           "<quick look>", ".", {"flume.width=0.02"});
  try {
    plan_flume(cfg);
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("width = 0.02"), std::string::npos) << msg;
    EXPECT_NE(msg.find("periodic image"), std::string::npos) << msg;
    EXPECT_EQ(msg.find("hopper_volume"), std::string::npos) << msg;
  }
}

TEST(FlumeConfig, RefusesAnUnreadableOrMismatchedSettledState) {
  const fs::path dir = fs::temp_directory_path() / "talus_flume_settled";
  fs::create_directories(dir);
  {
    std::ofstream(dir / "garbage.csv") << "not,a,particle,file\n1,2\n";
    std::ofstream(dir / "three.csv") << "id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s\n"
                                        "1,-0.05,0.01,0.004,0.004,0,0,0\n2,-0.04,0.01,0.004,0.004,0,0,0\n"
                                        "3,0.2,0.01,0.004,0.004,0,0,0\n";
  }
  std::string msg = refusal({"flume.settled_state=\"" + (dir / "garbage.csv").string() + "\""});
  EXPECT_NE(msg.find("cannot be used"), std::string::npos) << msg;
  msg = refusal({"flume.settled_state=\"" + (dir / "three.csv").string() + "\""});
  EXPECT_NE(msg.find("does not match this flume: it holds 3 particles, particles = 300"), std::string::npos)
      << msg;
  msg = refusal({"flume.particles=3", "flume.settled_state=\"" + (dir / "three.csv").string() + "\""});
  EXPECT_NE(msg.find("particle id 3 at (0.2"), std::string::npos) << msg;
  msg = refusal({"flume.settled_state=\"" + (dir / "missing.csv").string() + "\""});
  EXPECT_NE(msg.find("settled_state = "), std::string::npos) << msg;
  EXPECT_NE(msg.find("an existing file"), std::string::npos) << msg;
  fs::remove_all(dir);
}

struct Series {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& name) const {
    for (std::size_t k = 0; k < header.size(); ++k)
      if (header[k] == name) return static_cast<int>(k);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  double at(std::size_t row, const std::string& name) const {
    const std::string& c = rows[row][col(name)];
    return c.empty() ? NAN : std::stod(c);
  }
};

Series read_csv(const fs::path& p) {
  std::ifstream in(p);
  Series s;
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) s.header.push_back(h);
  while (std::getline(in, line)) {
    std::vector<std::string> row;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) row.push_back(c);
    if (line.back() == ',') row.emplace_back();
    s.rows.push_back(row);
  }
  return s;
}

TEST(FlumeRun, ReducedCaseConservesMassDetectsImpactAndReusesTheSettledState) {
  log::set_level(log::Level::warn);
  const fs::path out = fs::temp_directory_path() / "talus_flume_run";
  fs::remove_all(out);
  RunOptions opt;
  opt.out_dir = out / "first";
  opt.progress = false;
  opt.threads = 2;
  const auto s = run_flume(tiny(), opt);
  EXPECT_EQ(s["status"], "completed");
  ASSERT_FALSE(s["impact_time_s"].is_null());
  const double ti = s["impact_time_s"];
  // The front starts at the gate, 0.3 m from the barrier: it cannot arrive before a free slide
  // at g sin(theta) would (sqrt(2 x 0.29 / (9.81 sin 26)) = 0.37 s) and must arrive within 1 s.
  EXPECT_GT(ti, 0.3);
  EXPECT_LT(ti, 1.0);
  EXPECT_GT(s["front_velocity_at_impact_m_s"].get<double>(), 0.1);
  // (The depth counts the 8 mm layers above the base whose solid fraction reaches the threshold:
  // 300 grains in a channel 3.75 diameters wide make a layer at most, which one realisation of
  // this chaotic flow fills enough and another not. That the flow passes U is asserted on its
  // energy below.)
  EXPECT_GE(s["flow_depth_at_U_m"].get<double>(), 0.0);
  EXPECT_GT(s["bulk_density_kg_m3"].get<double>(), 1000.0);
  EXPECT_LT(s["bulk_density_kg_m3"].get<double>(), 2650.0 * 0.74);
  EXPECT_GT(s["peak_barrier_force_N"].get<double>(), 0.0);
  EXPECT_EQ(s["unaccounted_particles"], 0);
  // in = present + removed, in mass and in particles
  const double in = s["mass_in_kg"], present = s["mass_present_kg"], removed = s["removed_mass_kg"];
  EXPECT_NEAR(in, present + removed, 1e-12 * in);
  EXPECT_NEAR(s["retained_mass_kg"].get<double>() + s["overflow_mass_kg"].get<double>(),
              in - s["mass_removed_elsewhere_kg"].get<double>(), 1e-12 * in);
  for (const char* key : {"impact_time_s", "front_velocity_at_impact_m_s", "flow_depth_at_U_m",
                          "froude_number", "bulk_density_kg_m3", "peak_ke_U_J", "peak_overflow_velocity_m_s",
                          "peak_overflow_time_s", "retained_mass_kg", "overflow_mass_kg", "savage_number",
                          "peak_barrier_force_N", "geometry", "particle_steps_per_s", "derived", "timers_s"})
    EXPECT_TRUE(s.contains(key)) << key;
  for (const char* key : {"B_m", "l_m", "L_m", "Rc_m", "alpha_deg", "slope_deg"})
    EXPECT_TRUE(s["geometry"].contains(key)) << key;

  const Series ts = read_csv(opt.out_dir / "timeseries.csv");
  ASSERT_GT(ts.rows.size(), 50u);
  std::size_t last = ts.rows.size() - 1;
  EXPECT_EQ(ts.at(last, "particles") + ts.at(last, "removed"), 300.0);
  for (std::size_t k = 0; k <= last; ++k) {
    const double m_in = ts.at(k, "mass_in_kg");
    EXPECT_NEAR(ts.at(k, "mass_present_kg") + ts.at(k, "mass_removed_kg"), m_in, 1e-12 * m_in) << "row " << k;
  }
  // The energy in U peaks around impact and has dropped once the flow has piled up against the
  // barrier or passed it: over the last 0.05 s of the run (0.25-0.3 s after impact; the tail of
  // 300 grains released at once has arrived by then in any realisation) it is under half the peak.
  double peak = 0, later = 0;
  for (std::size_t k = 0; k <= last; ++k) {
    const double t = ts.at(k, "time_after_release_s");
    if (std::isnan(t)) continue;
    if (t <= ti + 0.05) peak = std::max(peak, ts.at(k, "ke_U_translational_J"));
    if (t >= ti + 0.25) later = std::max(later, ts.at(k, "ke_U_translational_J"));
  }
  EXPECT_GT(peak, 0.0);
  EXPECT_LT(later, 0.5 * peak) << "peak " << peak << " J, 0.25-0.3 s later " << later << " J";
  EXPECT_TRUE(fs::exists(opt.out_dir / "wall_forces.csv"));
  EXPECT_TRUE(fs::exists(opt.out_dir / "deadzone_0.400.csv"));
  EXPECT_TRUE(fs::exists(opt.out_dir / "settled_state.csv"));

  // The second case starts from the first one's settled hopper: no fill, same packing.
  RunOptions again = opt;
  again.out_dir = out / "second";
  const auto s2 =
      run_flume(tiny({"flume.settled_state=\"" + (opt.out_dir / "settled_state.csv").string() + "\"",
                      "flume.barrier_height=0.03"}),
                again);
  EXPECT_EQ(s2["status"], "completed");
  EXPECT_FALSE(s2["stages"].contains("settle_end_s"));
  EXPECT_DOUBLE_EQ(s2["bulk_density_kg_m3"].get<double>(), s["bulk_density_kg_m3"].get<double>());
  EXPECT_FALSE(fs::exists(again.out_dir / "settled_state.csv"));
  fs::remove_all(out);
}

}  // namespace
