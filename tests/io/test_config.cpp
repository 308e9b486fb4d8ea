#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/builtin_configs.hpp"
#include "io/config.hpp"
#include "io/config_toml_util.hpp"

namespace fs = std::filesystem;
using namespace talus::config;
using talus::ConfigError;
using talus::Vec3;

namespace {

// A small valid configuration, in parts so tests can replace one part.
const std::string kHead = R"(
[simulation]
duration = 1.0

[domain]
lo = [0, 0, 0]
hi = [1, 1, 1]

[[material]]
name = "sand"
density = 2650.0

[[material]]
name = "steel"
youngs_modulus = 2e11
poisson_ratio = 0.3

[[contact]]
materials = ["sand", "sand"]
normal_stiffness = 1e4

[[contact]]
materials = ["sand", "steel"]
normal_stiffness = 1e4
)";
const std::string kBedHead = "\n[[insert]]\nname = \"bed\"\nmaterial = \"sand\"\n";
const std::string kBedBody = "lo = [0.1, 0.1, 0.1]\nhi = [0.9, 0.9, 0.9]\ncount = 10\nradius = 0.01\n";
const std::string kWallHead = "\n[[wall]]\nname = \"gate\"\nmaterial = \"steel\"\n";
const std::string kWallBody = "point = [0, 0, 0]\nnormal = [0, 0, 1]\n";
const std::string kBase = kHead + kBedHead + kBedBody + kWallHead + kWallBody;

std::string source_dir() { return TALUS_SOURCE_DIR; }

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

RunConfig load(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return load_config_string(text, "test.toml", ".", overrides);
}

/// The message of the ConfigError that loading `text` throws ("" and a failure if none).
std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    load(text, overrides);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError for:\n" << text;
  return {};
}

/// `text` with the first `from` replaced by `to` (a failure if `from` is absent).
std::string edit(std::string text, const std::string& from, const std::string& to) {
  const auto p = text.find(from);
  if (p == std::string::npos) {
    ADD_FAILURE() << "'" << from << "' not in the text";
    return text;
  }
  return text.replace(p, from.size(), to);
}

std::string with_insert(const std::string& body) { return kHead + kBedHead + body + kWallHead + kWallBody; }
std::string with_wall(const std::string& body) { return kHead + kBedHead + kBedBody + kWallHead + body; }

/// A fresh empty folder under the test temp dir.
fs::path temp_folder(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("talus_config_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void touch(const fs::path& p) { std::ofstream(p) << "solid x\nendsolid x\n"; }

#define EXPECT_CONFIG_ERROR(text, message) \
  EXPECT_EQ(error_of(text), std::string("config error: ") + (message))

}  // namespace

// ---- examples
// ------------------------------------------------------------------------------------

TEST(ConfigExamples, PileParses) {
  const std::string path = source_dir() + "/examples/pile.toml";
  const RunConfig c = load_config_file(path);
  EXPECT_EQ(c.source, path);
  EXPECT_EQ(c.simulation.duration, 1.0);
  EXPECT_FALSE(c.simulation.steps);
  EXPECT_EQ(c.simulation.time_step_fraction, 0.02);
  EXPECT_EQ(c.domain.periodic, (std::array<bool, 3>{true, true, false}));
  EXPECT_EQ(c.domain.hi, (Vec3{0.1, 0.1, 0.1}));
  ASSERT_EQ(c.materials.size(), 2u);
  EXPECT_EQ(c.materials[0].density, 2650.0);
  EXPECT_EQ(c.materials[1].density, 0.0);
  ASSERT_EQ(c.contacts.size(), 2u);
  for (const auto& k : c.contacts) {
    EXPECT_EQ(k.normal, NormalModel::hooke);
    EXPECT_EQ(k.normal_stiffness, 1e4);
    EXPECT_EQ(k.restitution, 0.5);
    EXPECT_EQ(k.friction, 0.5);
    EXPECT_EQ(k.rolling, RollingModel::cdt);
    EXPECT_EQ(k.rolling_friction, 0.1);
  }
  ASSERT_EQ(c.inserts.size(), 1u);
  EXPECT_EQ(c.inserts[0].kind, InsertKind::random);
  EXPECT_EQ(c.inserts[0].count, 1500);
  EXPECT_EQ(c.inserts[0].radius, 0.002);
  ASSERT_EQ(c.walls.size(), 1u);
  EXPECT_EQ(c.walls[0].kind, WallKind::plane);
  EXPECT_EQ(c.walls[0].normal, (Vec3{0, 0, 1}));
  EXPECT_EQ(c.output.interval, 0.01);
  EXPECT_EQ(c.output.vtk_interval, 0.05);
}

TEST(ConfigExamples, HertzDropParses) {
  const RunConfig c = load_config_file(source_dir() + "/examples/hertz_drop.toml");
  EXPECT_EQ(c.simulation.steps, 400000);
  EXPECT_FALSE(c.simulation.duration);
  ASSERT_EQ(c.contacts.size(), 2u);
  EXPECT_EQ(c.contacts[1].normal, NormalModel::hertz);
  EXPECT_FALSE(c.contacts[1].normal_stiffness);
  EXPECT_EQ(c.materials[0].youngs_modulus, 7e10);
  EXPECT_EQ(c.materials[0].poisson_ratio, 0.3);
  ASSERT_EQ(c.walls.size(), 1u);
  EXPECT_EQ(c.walls[0].kind, WallKind::rectangle);
  EXPECT_EQ(c.walls[0].edge_a, (Vec3{0.1, 0, 0}));
  EXPECT_EQ(c.inserts[0].seed, 7u);
}

TEST(ConfigExamples, ChutePeriodicParses) {
  const RunConfig c = load_config_file(source_dir() + "/examples/chute_periodic.toml");
  ASSERT_EQ(c.gravity.changes.size(), 1u);
  EXPECT_EQ(c.gravity.changes[0].time, 0.1);
  EXPECT_EQ(c.gravity.changes[0].ramp_duration, 0.05);
  EXPECT_EQ(c.gravity.changes[0].vector, (Vec3{4.1459, 0, -8.8909}));
  EXPECT_EQ(c.inserts[0].kind, InsertKind::lattice);
  EXPECT_EQ(c.inserts[0].solid_fraction, 0.45);
  EXPECT_FALSE(c.inserts[0].count);
  EXPECT_EQ(c.domain.periodic, (std::array<bool, 3>{true, true, false}));
}

TEST(ConfigExamples, BuiltinQuickLookIsTheExampleFile) {
  const std::string file = read_text(source_dir() + "/examples/quick_look.toml");
  ASSERT_FALSE(file.empty());
  EXPECT_EQ(std::string(builtin_quick_look_config()), file);
  const RunConfig c = load_config_string(builtin_quick_look_config(), "<built-in>");
  EXPECT_EQ(c.source, "<built-in>");
  ASSERT_TRUE(c.flume);
  EXPECT_EQ(c.flume->particles, 4000);
  EXPECT_EQ(c.flume->deflector_angle_deg, 90.0);
}

TEST(ConfigExamples, RoundTripReproducesEveryExample) {
  for (const char* name : {"pile", "hertz_drop", "chute_periodic", "quick_look"}) {
    SCOPED_TRACE(name);
    const RunConfig c = load_config_file(source_dir() + "/examples/" + name + ".toml");
    const std::string text = to_toml(c);
    const RunConfig again = load_config_string(text, c.source, ".");
    EXPECT_EQ(again, c) << text;
    EXPECT_EQ(to_toml(again), text);
  }
}

TEST(ConfigFlume, RoundTripKeepsEveryFlumeKey) {
  const std::string text = read_text(source_dir() + "/examples/quick_look.toml");
  const RunConfig c = load_config_string(
      text, "quick", ".",
      {"flume.deflector_length=0.07", "flume.hopper_volume=0.02", "flume.barrier_orientation=bed_normal",
       "flume.region_u_length=0.05", "flume.region_d_length=0.06", "flume.region_d_offset=0.01",
       "flume.flow_duration=1.5", "flume.front_fraction=0.01", "flume.plots=false",
       "flume.picture_times=[0.1]"});
  ASSERT_TRUE(c.flume);
  EXPECT_EQ(c.flume->barrier_orientation, BarrierOrientation::bed_normal);
  EXPECT_EQ(c.flume->flow_duration, 1.5);
  const std::string out = to_toml(c);
  EXPECT_EQ(out.find("[domain]"), std::string::npos) << out;
  EXPECT_EQ(out.find("warmup_steps"), std::string::npos) << out;
  const RunConfig again = load_config_string(out, "quick", ".");
  EXPECT_EQ(again, c) << out;
  // A target effective height in place of the plate length.
  std::string rc_text = text;
  const std::string plate = "deflector_length = 0.07";
  rc_text.replace(rc_text.find(plate), plate.size(), "effective_height = 0.08");
  const RunConfig rc = load_config_string(rc_text, "quick", ".");
  EXPECT_EQ(rc.flume->effective_height, 0.08);
  EXPECT_FALSE(rc.flume->deflector_length);
  EXPECT_EQ(load_config_string(to_toml(rc), "quick", "."), rc);
}

// ---- round trip and defaults
// ---------------------------------------------------------------------

TEST(ConfigRoundTrip, FillsDefaultsAndOmitsAbsentOptionals) {
  const RunConfig c = load(kBase);
  const std::string text = to_toml(c);
  for (const char* key :
       {"time_step_fraction = ", "max_time_step_fraction = ", "seed = 12345", "max_velocity = ",
        "characteristic_velocity = ", "restitution = ", "tangential_frame = 'project'", "rolling = 'none'",
        "sort_every = 1", "write_final_state = true", "periodic = [ false, false, false ]", "name = 'bed'",
        "kind = 'random'", "kind = 'plane'", "warmup_steps = 0"}) {
    EXPECT_NE(text.find(key), std::string::npos) << key << " not in\n" << text;
  }
  // (rolling = 'none': its rolling keys are defaults, not written, and the loader refuses them)
  for (const char* key :
       {"time_step =", "\nsteps", "skin", "vtk_interval", "tangential_stiffness", "solid_fraction",
        "radius_min", "add_time", "remove_time", "rolling_lever", "rolling_friction", "rolling_damping"}) {
    EXPECT_EQ(text.find(key), std::string::npos) << key << " in\n" << text;
  }
  EXPECT_EQ(load(text), c);
}

// Found by fuzz_config (its round-trip check) on tests/data/pour.toml: to_toml wrote every
// contact's rolling_lever, rolling_friction and rolling_damping, also for rolling = "none", where
// the loader refuses rolling_lever; the resolved config of such a run did not load again (and
// `talus run --resume`, which reads it, would stop). Written only with a rolling model now, or
// where they differ from their defaults.
TEST(ConfigRoundTrip, RollingKeysOnlyWithARollingModel) {
  const RunConfig c = load_config_file(std::string(TALUS_SOURCE_DIR) + "/tests/data/pour.toml");
  ASSERT_EQ(c.contacts.size(), 2u);
  ASSERT_EQ(c.contacts[1].rolling, RollingModel::none);
  const std::string text = to_toml(c);
  const std::size_t second = text.find("materials = [ 'grain', 'floor' ]");
  ASSERT_NE(second, std::string::npos) << text;
  const std::string first_contact = text.substr(0, second), second_contact = text.substr(second);
  EXPECT_NE(first_contact.find("rolling_lever = 'effective_radius'"), std::string::npos) << text;
  EXPECT_NE(first_contact.find("rolling_friction = 0.1"), std::string::npos) << text;
  EXPECT_EQ(second_contact.find("rolling_lever"), std::string::npos) << text;
  EXPECT_EQ(second_contact.find("rolling_friction"), std::string::npos) << text;
  EXPECT_EQ(load_config_string(text, c.source, "."), c);
}

TEST(ConfigRoundTrip, EveryOptionalAndAwkwardFloats) {
  const fs::path dir = temp_folder("roundtrip");
  touch(dir / "beads.csv");
  touch(dir / "hopper.stl");
  const std::string text = edit(kHead, "duration = 1.0",
                                "duration = 0.30000000000000004\ntime_step = 1e-7\n"
                                "time_step_fraction = 0.05\nmax_time_step_fraction = 0.3\n"
                                "seed = 9007199254740993\nmax_velocity = 12.5\n"
                                "characteristic_velocity = 0.1") +
                           R"(
[[contact]]
materials = ["steel", "steel"]
normal = "hertz"
tangential_stiffness = 3.3333333333333335e3
restitution = 1
friction = 0
tangential_damping = false
tensile_damping = false
tangential_frame = "rotate"
rolling = "epsd"
rolling_friction = 0.1
rolling_damping = 0.3
rolling_lever = "particle_radius"

[gravity]
vector = [0.1, -0.2, -9.81]
[[gravity.change]]
time = 0.1
vector = [1, 0, -9]
ramp_duration = 0.05
[[gravity.change]]
time = 0.15
vector = [2, 0, -9]

[[insert]]
kind = "lattice"
material = "sand"
lo = [0.1, 0.1, 0.1]
hi = [0.7, 0.7, 0.7]
solid_fraction = 0.74
radius_min = 0.001
radius_max = 0.0013
velocity = [0.1, 0, -1]
seed = 3
fixed = true

[[insert]]
name = "beads"
kind = "file"
material = "sand"
path = "beads.csv"

[[wall]]
name = "floor"
material = "steel"
point = [0, 0, 0]
normal = [0, 0, 2]
add_time = 0
remove_time = 0.5

[[wall]]
name = "lid"
kind = "rectangle"
material = "steel"
corner = [0, 0, 1]
edge_a = [1, 0, 0]
edge_b = [0, 1, 0]

[[wall]]
name = "tri"
kind = "polygon"
material = "steel"
vertices = [[0, 0, 0.5], [1, 0, 0.5], [0, 1, 0.5]]

[[wall]]
name = "hopper"
kind = "stl"
material = "steel"
path = "hopper.stl"
scale = 0.001
translate = [0.5, 0.5, 0.1]

[neighbor]
skin = 0.0005
sort_every = 0

[output]
interval = 0.1
vtk_interval = 0.02
write_final_state = false
)";
  const RunConfig c = load_config_string(text, "all.toml", dir.string());
  EXPECT_EQ(c.simulation.duration, 0.30000000000000004);
  EXPECT_EQ(c.simulation.seed, 9007199254740993u);
  EXPECT_EQ(c.inserts[0].name, "insert0");
  EXPECT_EQ(c.inserts[1].path, (dir / "beads.csv").lexically_normal().string());
  EXPECT_EQ(c.walls[3].path, (dir / "hopper.stl").lexically_normal().string());
  const std::string out = to_toml(c);
  // Reloading from another folder still finds the files: the paths are written resolved.
  const RunConfig again = load_config_string(out, "all.toml", "/");
  EXPECT_EQ(again, c) << out;
}

// ---- syntax, types and unknown keys
// --------------------------------------------------------------

TEST(ConfigParse, SyntaxErrorNamesFileLineAndColumn) {
  const std::string msg = error_of("[simulation]\nduration = 1.0\nsteps = = 3\n");
  EXPECT_EQ(msg.rfind("config error: test.toml:3:", 0), 0u) << msg;
  EXPECT_NE(msg.find("TOML syntax error"), std::string::npos) << msg;
}

TEST(ConfigParse, MissingFileIsAConfigError) {
  try {
    load_config_file("/nonexistent/run.toml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "config error: cannot open config file '/nonexistent/run.toml': No such file or directory");
  }
}

TEST(ConfigParse, UnknownKeySuggestsTheClosest) {
  EXPECT_CONFIG_ERROR(with_wall("point = [0, 0, 0]\nnormall = [0, 0, 1]\n"),
                      "[wall.gate] unknown key 'normall' (did you mean 'normal'?)");
  EXPECT_CONFIG_ERROR(edit(kBase, "density = 2650.0", "densty = 2650.0"),
                      "[material.sand] unknown key 'densty' (did you mean 'density'?)");
  EXPECT_CONFIG_ERROR(edit(kBase, "[simulation]", "[simulaton]"),
                      "unknown top-level key 'simulaton' (did you mean 'simulation'?)");
  EXPECT_CONFIG_ERROR(kBase +
                          "[gravity]\n[[gravity.change]]\ntime = 1\nvector = [0, 0, 1]\n"
                          "ramp_duraton = 1\n",
                      "[gravity.change.0] unknown key 'ramp_duraton' (did you mean "
                      "'ramp_duration'?)");
}

TEST(ConfigParse, UnknownKeyWithoutSuggestionListsAllowedKeys) {
  EXPECT_CONFIG_ERROR(kBase + "[output]\ncolour = 3\n",
                      "[output] unknown key 'colour' (allowed keys: interval, vtk_interval, "
                      "write_final_state)");
  EXPECT_CONFIG_ERROR(
      kBase + "[neighbor]\nlist = \"verlet\"\n",
      "[neighbor] unknown key 'list' (allowed keys: skin, sort_every, balance_every, balance_threshold)");
}

TEST(ConfigParse, IntegerAcceptedAsFloatButNotTheReverse) {
  EXPECT_EQ(load(edit(kBase, "duration = 1.0", "duration = 2")).simulation.duration, 2.0);
  EXPECT_CONFIG_ERROR(edit(kBase, "count = 10", "count = 10.0"),
                      "[insert.bed] count = 10.0 (expected an integer, got a float)");
}

TEST(ConfigParse, WrongTypesAreErrors) {
  EXPECT_CONFIG_ERROR(edit(kBase, "density = 2650.0", "density = \"2650\""),
                      "[material.sand] density = \"2650\" (expected a number, got a string)");
  EXPECT_CONFIG_ERROR(kBase + "[output]\nwrite_final_state = 1\n",
                      "[output] write_final_state = 1 (expected true or false, got an integer)");
  EXPECT_CONFIG_ERROR(edit(kBase, "name = \"bed\"", "name = 5"),
                      "[insert.insert0] name = 5 (expected a string, got an integer)");
  EXPECT_CONFIG_ERROR("simulation = 5\n", "simulation = 5 (expected a table, got an integer)");
  EXPECT_CONFIG_ERROR(
      "[simulation]\nsteps = 1\n[domain]\nlo = [0, 0, 0]\nhi = [1, 1, 1]\n"
      "[material]\nname = \"sand\"\n",
      "material = { name = \"sand\" } (expected an array of tables, written "
      "[[...]], got a table)");
  EXPECT_CONFIG_ERROR(edit(kBase, "duration = 1.0", "duration = inf"),
                      "[simulation] duration = inf (expected a finite number)");
}

TEST(ConfigParse, VectorsAreThreeNumbers) {
  EXPECT_CONFIG_ERROR(edit(kBase, "lo = [0, 0, 0]", "lo = [0, 0]"),
                      "[domain] lo = [0, 0] (expected an array of 3 finite numbers [x, y, z])");
  EXPECT_CONFIG_ERROR(edit(kBase, "lo = [0, 0, 0]", "lo = [0, \"a\", 0]"),
                      "[domain] lo = [0, \"a\", 0] (expected an array of 3 finite numbers [x, y, "
                      "z])");
  EXPECT_CONFIG_ERROR(edit(kBase, "lo = [0, 0, 0]", "lo = [0, 0, 0, 0]"),
                      "[domain] lo = [0, 0, 0, 0] (expected an array of 3 finite numbers [x, y, "
                      "z])");
}

// ---- [simulation]
// --------------------------------------------------------------------------------

TEST(ConfigSimulation, ExactlyOneOfDurationAndSteps) {
  EXPECT_CONFIG_ERROR(edit(kBase, "duration = 1.0", "duration = 1.0\nsteps = 100"),
                      "[simulation] duration = 1.0 and steps = 100 are both given (expected "
                      "exactly one of duration / steps)");
  EXPECT_CONFIG_ERROR(edit(kBase, "duration = 1.0", "seed = 1"),
                      "[simulation] neither duration nor steps is given (expected exactly one of "
                      "duration / steps)");
  EXPECT_CONFIG_ERROR(edit(kBase, "duration = 1.0", "duration = -1.0"),
                      "[simulation] duration = -1.0 (expected duration > 0 (s))");
  EXPECT_CONFIG_ERROR(edit(kBase, "duration = 1.0", "steps = 0"),
                      "[simulation] steps = 0 (expected steps > 0)");
  EXPECT_EQ(load(edit(kBase, "duration = 1.0", "steps = 7")).simulation.steps, 7);
}

TEST(ConfigSimulation, TimeStepRules) {
  EXPECT_CONFIG_ERROR(edit(kBase, "duration = 1.0", "duration = 1.0\ntime_step = 0"),
                      "[simulation] time_step = 0 (expected time_step > 0 (s))");
  EXPECT_CONFIG_ERROR(edit(kBase, "duration = 1.0", "duration = 1.0\ntime_step_fraction = 0.2"),
                      "[simulation] time_step_fraction = 0.2 (expected 0 < time_step_fraction <= "
                      "max_time_step_fraction = 0.1)");
  EXPECT_CONFIG_ERROR(edit(kBase, "duration = 1.0", "duration = 1.0\ntime_step_fraction = 0"),
                      "[simulation] time_step_fraction = 0 (expected 0 < time_step_fraction <= "
                      "max_time_step_fraction = 0.1)");
  EXPECT_CONFIG_ERROR(
      edit(kBase, "duration = 1.0", "duration = 1.0\nmax_time_step_fraction = 0.6"),
      "[simulation] max_time_step_fraction = 0.6 (expected 0 < max_time_step_fraction <= 0.5)");
  EXPECT_CONFIG_ERROR(edit(kBase, "duration = 1.0", "duration = 1.0\nmax_time_step_fraction = 0.01"),
                      "[simulation] max_time_step_fraction = 0.01 (expected max_time_step_fraction >= "
                      "time_step_fraction = 0.02 (the default; lower time_step_fraction too))");
  const RunConfig ok = load(edit(kBase, "duration = 1.0",
                                 "duration = 1.0\ntime_step_fraction = 0.3\n"
                                 "max_time_step_fraction = 0.5"));
  EXPECT_EQ(ok.simulation.time_step_fraction, 0.3);
  EXPECT_EQ(ok.simulation.max_time_step_fraction, 0.5);
}

TEST(ConfigSimulation, VelocitiesAndSeed) {
  EXPECT_CONFIG_ERROR(edit(kBase, "duration = 1.0", "duration = 1.0\nmax_velocity = 0"),
                      "[simulation] max_velocity = 0 (expected max_velocity > 0 (m/s))");
  EXPECT_CONFIG_ERROR(
      edit(kBase, "duration = 1.0", "duration = 1.0\ncharacteristic_velocity = -2.5"),
      "[simulation] characteristic_velocity = -2.5 (expected characteristic_velocity > 0 (m/s))");
  EXPECT_CONFIG_ERROR(edit(kBase, "duration = 1.0", "duration = 1.0\nseed = -1"),
                      "[simulation] seed = -1 (expected seed >= 0)");
}

// ---- [domain], [gravity]
// -------------------------------------------------------------------------

TEST(ConfigDomain, RequiredAndOrdered) {
  EXPECT_CONFIG_ERROR(edit(kBase, "[domain]\nlo = [0, 0, 0]\nhi = [1, 1, 1]", ""),
                      "[domain] missing required key 'lo' (expected an array of 3 numbers [x, y, "
                      "z] in m)");
  EXPECT_CONFIG_ERROR(edit(kBase, "hi = [1, 1, 1]", "hi = [1, 0, 1]"),
                      "[domain] hi = [1, 0, 1] (expected hi > lo = [0.0, 0.0, 0.0] on every "
                      "axis; y is not)");
  EXPECT_CONFIG_ERROR(edit(kBase, "hi = [1, 1, 1]", "hi = [1, 1, 1]\nperiodic = [true, false]"),
                      "[domain] periodic = [true, false] (expected an array of 3 booleans [x, y, "
                      "z])");
  const RunConfig c = load(edit(kBase, "hi = [1, 1, 1]", "hi = [1, 1, 1]\nperiodic = [true, false, true]"));
  EXPECT_EQ(c.domain.periodic, (std::array<bool, 3>{true, false, true}));
}

TEST(ConfigGravity, DefaultsAndChanges) {
  EXPECT_EQ(load(kBase).gravity.vector, (Vec3{0, 0, -9.81}));
  const std::string two =
      "[gravity]\n[[gravity.change]]\ntime = 0.1\nvector = [1, 0, -9]\nramp_duration = 0.05\n"
      "[[gravity.change]]\ntime = TIME\nvector = [2, 0, -9]\n";
  EXPECT_EQ(load(kBase + edit(two, "TIME", "0.15")).gravity.changes.size(), 2u);
  EXPECT_CONFIG_ERROR(kBase + edit(two, "TIME", "0.05"),
                      "[gravity.change.1] time = 0.05 (expected time > 0.1 of [gravity.change.0] "
                      "(changes sorted by time))");
  EXPECT_CONFIG_ERROR(kBase + edit(two, "TIME", "0.12"),
                      "[gravity.change.1] time = 0.12 (expected time >= 0.15000000000000002, the "
                      "end of the ramp of [gravity.change.0] (ramps must not overlap))");
  EXPECT_CONFIG_ERROR(kBase + "[gravity]\n[[gravity.change]]\ntime = -1\nvector = [0, 0, 1]\n",
                      "[gravity.change.0] time = -1 (expected time >= 0 (s))");
  EXPECT_CONFIG_ERROR(kBase +
                          "[gravity]\n[[gravity.change]]\ntime = 1\nvector = [0, 0, 1]\n"
                          "ramp_duration = -0.1\n",
                      "[gravity.change.0] ramp_duration = -0.1 (expected ramp_duration >= 0)");
  EXPECT_CONFIG_ERROR(kBase + "[gravity]\n[[gravity.change]]\ntime = 1\n",
                      "[gravity.change.0] missing required key 'vector' (expected an array of 3 "
                      "numbers [x, y, z] in m/s^2)");
}

// ---- [[material]]
// --------------------------------------------------------------------------------

TEST(ConfigMaterial, NamesAndRanges) {
  EXPECT_CONFIG_ERROR(edit(kBase, "name = \"steel\"", "name = \"\""),
                      "[material.1] name = \"\" (expected a non-empty string)");
  EXPECT_CONFIG_ERROR(edit(kBase, "name = \"steel\"", "name = \"sand\""),
                      "[material.sand] name = \"sand\" (expected a unique name; material 0 "
                      "already has it)");
  EXPECT_CONFIG_ERROR(edit(kBase, "density = 2650.0", "density = 0"),
                      "[material.sand] density = 0 (expected density > 0 (kg/m^3))");
  EXPECT_CONFIG_ERROR(edit(kBase, "youngs_modulus = 2e11", "youngs_modulus = -2e11"),
                      "[material.steel] youngs_modulus = -200000000000.0 (expected "
                      "youngs_modulus > 0 (Pa))");
  EXPECT_CONFIG_ERROR(edit(kBase, "poisson_ratio = 0.3", "poisson_ratio = 0.5"),
                      "[material.steel] poisson_ratio = 0.5 (expected -1 < poisson_ratio < 0.5)");
  EXPECT_CONFIG_ERROR(edit(kBase, "poisson_ratio = 0.3", "poisson_ratio = -1"),
                      "[material.steel] poisson_ratio = -1 (expected -1 < poisson_ratio < 0.5)");
  EXPECT_EQ(load(edit(kBase, "poisson_ratio = 0.3", "poisson_ratio = -0.9")).materials[1].poisson_ratio,
            -0.9);
}

TEST(ConfigMaterial, DensityRequiredOnlyForParticleMaterials) {
  EXPECT_EQ(load(kBase).materials[1].density, 0.0);  // steel: a wall material without density
  EXPECT_CONFIG_ERROR(edit(kBase, "density = 2650.0", ""),
                      "[material.sand] missing required key 'density' (expected density > 0 in "
                      "kg/m^3: insert 'bed' uses this material)");
}

// ---- [[contact]]
// ---------------------------------------------------------------------------------

TEST(ConfigContact, MaterialsMustBeDeclaredPairs) {
  EXPECT_CONFIG_ERROR(edit(kBase, "[\"sand\", \"steel\"]", "[\"sand\", \"stel\"]"),
                      "[contact.sand-stel] materials = [\"sand\", \"stel\"] (expected declared "
                      "material names; 'stel' is not declared (did you mean 'steel'?))");
  EXPECT_CONFIG_ERROR(edit(kBase, "[\"sand\", \"steel\"]", "[\"sand\"]"),
                      "[contact.1] materials = [\"sand\"] (expected an array of 2 material names "
                      "[\"a\", \"b\"])");
  EXPECT_CONFIG_ERROR(edit(kBase, "materials = [\"sand\", \"steel\"]\n", ""),
                      "[contact.1] missing required key 'materials' (expected an array of 2 "
                      "material names [\"a\", \"b\"])");
}

TEST(ConfigContact, UnorderedPairOnlyOnce) {
  EXPECT_CONFIG_ERROR(kBase + "[[contact]]\nmaterials = [\"steel\", \"sand\"]\nnormal_stiffness = 1\n",
                      "[contact.steel-sand] materials = [\"steel\", \"sand\"] (expected each "
                      "unordered pair once; [contact.sand-steel] already gives it)");
}

TEST(ConfigContact, ChoicesAndRanges) {
  const std::string k = "normal_stiffness = 1e4\n";  // first occurrence: the sand-sand contact
  const auto with = [&](const std::string& line) { return edit(kBase, k, k + line + "\n"); };
  EXPECT_CONFIG_ERROR(with("normal = \"hook\""),
                      "[contact.sand-sand] normal = \"hook\" (expected one of \"hooke\", "
                      "\"hertz\"; did you mean \"hooke\"?)");
  EXPECT_CONFIG_ERROR(with("tangential_frame = \"spin\""),
                      "[contact.sand-sand] tangential_frame = \"spin\" (expected one of "
                      "\"project\", \"rotate\")");
  EXPECT_CONFIG_ERROR(with("rolling = \"cdr\""),
                      "[contact.sand-sand] rolling = \"cdr\" (expected one of \"none\", \"cdt\", "
                      "\"epsd\", \"epsd_projected\"; did you mean \"cdt\"?)");
  EXPECT_CONFIG_ERROR(with("rolling_lever = \"radius\""),
                      "[contact.sand-sand] rolling_lever = \"radius\" (expected one of "
                      "\"effective_radius\", \"particle_radius\")");
  EXPECT_CONFIG_ERROR(edit(kBase, k, "normal_stiffness = 0\n"),
                      "[contact.sand-sand] normal_stiffness = 0 (expected normal_stiffness > 0 "
                      "(N/m))");
  EXPECT_CONFIG_ERROR(with("tangential_stiffness = -5"),
                      "[contact.sand-sand] tangential_stiffness = -5 (expected "
                      "tangential_stiffness > 0 (N/m))");
  EXPECT_CONFIG_ERROR(with("restitution = 1.4"),
                      "[contact.sand-sand] restitution = 1.4 (expected 0 < restitution <= 1)");
  EXPECT_CONFIG_ERROR(with("restitution = 0.0"),
                      "[contact.sand-sand] restitution = 0.0 (expected 0 < restitution <= 1)");
  EXPECT_EQ(load(with("restitution = 1")).contacts[0].restitution, 1.0);
  EXPECT_CONFIG_ERROR(with("friction = -0.1"),
                      "[contact.sand-sand] friction = -0.1 (expected friction >= 0)");
  EXPECT_CONFIG_ERROR(with("rolling_friction = -0.1"),
                      "[contact.sand-sand] rolling_friction = -0.1 (expected rolling_friction >= 0)");
  EXPECT_CONFIG_ERROR(with("rolling_damping = -1"),
                      "[contact.sand-sand] rolling_damping = -1 (expected rolling_damping >= 0)");
  EXPECT_CONFIG_ERROR(with("tensile_damping = \"yes\""),
                      "[contact.sand-sand] tensile_damping = \"yes\" (expected true or false, got "
                      "a string)");
  const RunConfig c =
      load(with("tangential_frame = \"rotate\"\nrolling = \"epsd\"\n"
                "rolling_lever = \"particle_radius\"\ntangential_damping = false"));
  EXPECT_EQ(c.contacts[0].tangential_frame, TangentialFrame::rotate);
  EXPECT_EQ(c.contacts[0].rolling, RollingModel::epsd);
  EXPECT_EQ(c.contacts[0].rolling_lever, RollingLever::particle_radius);
  EXPECT_FALSE(c.contacts[0].tangential_damping);
  EXPECT_TRUE(c.contacts[0].tensile_damping);
}

TEST(ConfigContact, StiffnessFromModuliNeedsBothModuliOnBothMaterials) {
  // sand has no moduli; the sand-steel contact without normal_stiffness cannot derive one.
  const std::string hooke = edit(kHead, "materials = [\"sand\", \"steel\"]\nnormal_stiffness = 1e4",
                                 "materials = [\"sand\", \"steel\"]");
  EXPECT_CONFIG_ERROR(hooke,
                      "[contact.sand-steel] normal = \"hooke\" without normal_stiffness "
                      "needs youngs_modulus and poisson_ratio on both materials; "
                      "[material.sand] has no youngs_modulus (expected normal_stiffness > 0 "
                      "or both moduli)");
  const std::string hertz = edit(edit(hooke, "materials = [\"sand\", \"steel\"]",
                                      "materials = [\"sand\", \"steel\"]\nnormal = \"hertz\""),
                                 "density = 2650.0", "density = 2650.0\nyoungs_modulus = 1e9");
  EXPECT_CONFIG_ERROR(hertz,
                      "[contact.sand-steel] normal = \"hertz\" without normal_stiffness "
                      "needs youngs_modulus and poisson_ratio on both materials; "
                      "[material.sand] has no poisson_ratio (expected normal_stiffness > 0 "
                      "or both moduli)");
  const RunConfig ok =
      load(edit(hertz, "youngs_modulus = 1e9", "youngs_modulus = 1e9\npoisson_ratio = 0.25"));
  EXPECT_EQ(ok.contacts[1].normal, NormalModel::hertz);
  EXPECT_FALSE(ok.contacts[1].normal_stiffness);
}

TEST(ConfigContact, EveryUsedPairNeedsAnEntry) {
  const std::string no_wall_pair =
      edit(kBase, "[[contact]]\nmaterials = [\"sand\", \"steel\"]\nnormal_stiffness = 1e4\n", "");
  EXPECT_CONFIG_ERROR(no_wall_pair,
                      "[contact] missing pair sand-steel, needed by insert 'bed' and wall 'gate' "
                      "(expected a [[contact]] with materials = [\"sand\", \"steel\"])");
  const std::string no_self_pair =
      edit(kBase, "[[contact]]\nmaterials = [\"sand\", \"sand\"]\nnormal_stiffness = 1e4\n", "");
  EXPECT_CONFIG_ERROR(no_self_pair,
                      "[contact] missing pair sand-sand, needed by insert 'bed' (expected a "
                      "[[contact]] with materials = [\"sand\", \"sand\"])");
  // Two particle materials: the cross pair is needed too.
  const std::string glass = kBase +
                            "[[material]]\nname = \"glass\"\ndensity = 2500\n"
                            "[[contact]]\nmaterials = [\"glass\", \"glass\"]\nnormal_stiffness = 1\n"
                            "[[contact]]\nmaterials = [\"glass\", \"steel\"]\nnormal_stiffness = 1\n"
                            "[[insert]]\nname = \"beads\"\nmaterial = \"glass\"\n" +
                            kBedBody;
  EXPECT_CONFIG_ERROR(glass,
                      "[contact] missing pair sand-glass, needed by insert 'bed' and insert "
                      "'beads' (expected a [[contact]] with materials = [\"sand\", "
                      "\"glass\"])");
  EXPECT_EQ(
      load(glass + "[[contact]]\nmaterials = [\"glass\", \"sand\"]\nnormal_stiffness = 1\n").contacts.size(),
      5u);
  // A material nobody uses needs no contact.
  EXPECT_NO_THROW(load(kBase + "[[material]]\nname = \"spare\"\n"));
}

// ---- [[insert]]
// ----------------------------------------------------------------------------------

TEST(ConfigInsert, KindMaterialAndName) {
  EXPECT_CONFIG_ERROR(with_insert("kind = \"lattise\"\n" + kBedBody),
                      "[insert.bed] kind = \"lattise\" (expected one of \"random\", \"lattice\", "
                      "\"file\"; did you mean \"lattice\"?)");
  EXPECT_CONFIG_ERROR(edit(kBase, "material = \"sand\"", "material = \"snad\""),
                      "[insert.bed] material = \"snad\" (expected a declared material: sand, "
                      "steel; did you mean 'sand'?)");
  EXPECT_CONFIG_ERROR(edit(kBase, "material = \"sand\"\n", ""),
                      "[insert.bed] missing required key 'material' (expected the name of a "
                      "declared [[material]])");
  EXPECT_EQ(load(edit(kBase, "name = \"bed\"\n", "")).inserts[0].name, "insert0");
  EXPECT_CONFIG_ERROR(kBase + kBedHead + kBedBody,
                      "[insert.bed] name = \"bed\" (expected a unique name; insert 0 already has "
                      "it)");
  EXPECT_CONFIG_ERROR(edit(kBase, "name = \"bed\"", "name = \"insert1\"") + "\n[[insert]]\n" +
                          "material = \"sand\"\n" + kBedBody,
                      "[insert.insert1] default name \"insert1\" is taken by insert 0 (expected "
                      "unique insert names; give this one a name)");
}

TEST(ConfigInsert, RegionInsideDomain) {
  EXPECT_CONFIG_ERROR(edit(kBase, "hi = [0.9, 0.9, 0.9]", "hi = [0.9, 0.9, 1.5]"),
                      "[insert.bed] hi = [0.9, 0.9, 1.5] (expected inside the domain [0.0, 0.0, "
                      "0.0] .. [1.0, 1.0, 1.0]; z is above)");
  EXPECT_CONFIG_ERROR(edit(kBase, "lo = [0.1, 0.1, 0.1]", "lo = [-0.1, 0.1, 0.1]"),
                      "[insert.bed] lo = [-0.1, 0.1, 0.1] (expected inside the domain [0.0, 0.0, "
                      "0.0] .. [1.0, 1.0, 1.0]; x is below)");
  EXPECT_CONFIG_ERROR(edit(kBase, "hi = [0.9, 0.9, 0.9]", "hi = [0.9, 0.1, 0.9]"),
                      "[insert.bed] hi = [0.9, 0.1, 0.9] (expected hi > lo = [0.1, 0.1, 0.1] on "
                      "every axis; y is not)");
  EXPECT_CONFIG_ERROR(edit(kBase, "lo = [0.1, 0.1, 0.1]\n", ""),
                      "[insert.bed] missing required key 'lo' (expected an array of 3 numbers [x, "
                      "y, z] in m)");
}

TEST(ConfigInsert, CountXorSolidFraction) {
  EXPECT_CONFIG_ERROR(edit(kBase, "count = 10", "count = 10\nsolid_fraction = 0.1"),
                      "[insert.bed] count = 10 and solid_fraction = 0.1 are both given (expected "
                      "exactly one of count / solid_fraction)");
  EXPECT_CONFIG_ERROR(edit(kBase, "count = 10\n", ""),
                      "[insert.bed] neither count nor solid_fraction is given (expected exactly "
                      "one of count / solid_fraction)");
  EXPECT_CONFIG_ERROR(edit(kBase, "count = 10", "count = 0"),
                      "[insert.bed] count = 0 (expected 0 < count <= 50000000)");
  EXPECT_CONFIG_ERROR(edit(kBase, "count = 10", "solid_fraction = 0.5"),
                      "[insert.bed] solid_fraction = 0.5 (expected 0 < solid_fraction <= 0.4 for "
                      "kind = \"random\")");
  EXPECT_EQ(load(edit(kBase, "count = 10", "solid_fraction = 0.4")).inserts[0].solid_fraction, 0.4);
  const std::string lattice = edit(kBase, "count = 10", "kind = \"lattice\"\nsolid_fraction = PHI");
  EXPECT_EQ(load(edit(lattice, "PHI", "0.74")).inserts[0].solid_fraction, 0.74);
  EXPECT_CONFIG_ERROR(edit(lattice, "PHI", "0.75"),
                      "[insert.bed] solid_fraction = 0.75 (expected 0 < solid_fraction <= 0.74 "
                      "for kind = \"lattice\")");
  EXPECT_CONFIG_ERROR(edit(lattice, "PHI", "0"),
                      "[insert.bed] solid_fraction = 0 (expected 0 < solid_fraction <= 0.74 for "
                      "kind = \"lattice\")");
}

TEST(ConfigInsert, RadiusOrRange) {
  EXPECT_CONFIG_ERROR(edit(kBase, "radius = 0.01", "radius = 0"),
                      "[insert.bed] radius = 0 (expected radius > 0 (m))");
  EXPECT_CONFIG_ERROR(edit(kBase, "radius = 0.01\n", ""),
                      "[insert.bed] missing required key 'radius' (expected radius > 0 in m, or "
                      "radius_min and radius_max)");
  EXPECT_CONFIG_ERROR(edit(kBase, "radius = 0.01", "radius = 0.01\nradius_max = 0.02"),
                      "[insert.bed] radius = 0.01 and radius_min/radius_max are both given "
                      "(expected either radius, or radius_min and radius_max)");
  EXPECT_CONFIG_ERROR(edit(kBase, "radius = 0.01", "radius_min = 0.01"),
                      "[insert.bed] missing required key 'radius_max' (expected radius_max >= "
                      "radius_min when radius_min is given)");
  EXPECT_CONFIG_ERROR(edit(kBase, "radius = 0.01", "radius_min = 0.02\nradius_max = 0.01"),
                      "[insert.bed] radius_max = 0.01 (expected radius_max >= radius_min = 0.02)");
  EXPECT_CONFIG_ERROR(edit(kBase, "radius = 0.01", "radius_min = 0\nradius_max = 0.01"),
                      "[insert.bed] radius_min = 0 (expected radius_min > 0 (m))");
  const RunConfig c = load(edit(kBase, "radius = 0.01", "radius_min = 0.01\nradius_max = 0.01"));
  EXPECT_EQ(c.inserts[0].radius_min, 0.01);
  EXPECT_EQ(c.inserts[0].radius_max, 0.01);
  EXPECT_EQ(c.inserts[0].radius, 0.0);
}

TEST(ConfigInsert, VelocitySeedAndFixed) {
  const RunConfig c =
      load(edit(kBase, "count = 10", "count = 10\nvelocity = [1, 2, 3]\nseed = 5\nfixed = true"));
  EXPECT_EQ(c.inserts[0].velocity, (Vec3{1, 2, 3}));
  EXPECT_EQ(c.inserts[0].seed, 5u);
  EXPECT_TRUE(c.inserts[0].fixed);
  EXPECT_FALSE(load(kBase).inserts[0].seed);
  EXPECT_CONFIG_ERROR(edit(kBase, "count = 10", "count = 10\nseed = -3"),
                      "[insert.bed] seed = -3 (expected seed >= 0)");
}

TEST(ConfigInsert, FileKindResolvesAnExistingPath) {
  const fs::path dir = temp_folder("insert_file");
  fs::create_directories(dir / "data");
  touch(dir / "data" / "beads.csv");
  const std::string text = with_insert("kind = \"file\"\npath = \"data/beads.csv\"\n");
  const RunConfig c = load_config_string(text, "x.toml", dir.string());
  EXPECT_EQ(c.inserts[0].path, (dir / "data" / "beads.csv").lexically_normal().string());
  EXPECT_TRUE(fs::path(c.inserts[0].path).is_absolute());

  try {
    load_config_string(edit(text, "beads.csv", "missing.csv"), "x.toml", dir.string());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "config error: [insert.bed] path = \"data/missing.csv\" (expected an existing file; "
              "resolved to '" +
                  (dir / "data" / "missing.csv").lexically_normal().string() + "')");
  }
  EXPECT_CONFIG_ERROR(with_insert("kind = \"file\"\n"),
                      "[insert.bed] missing required key 'path' (expected a file path (relative to "
                      "the config file))");
  EXPECT_CONFIG_ERROR(with_insert("kind = \"file\"\npath = \"a.csv\"\ncount = 3\n"),
                      "[insert.bed] key 'count' does not apply to kind = \"file\" (keys for file: "
                      "name, kind, material, path, fixed)");
  EXPECT_CONFIG_ERROR(with_insert(kBedBody + "path = \"a.csv\"\n"),
                      "[insert.bed] key 'path' does not apply to kind = \"random\" (keys for "
                      "random: name, kind, material, lo, hi, count, solid_fraction, radius, "
                      "radius_min, radius_max, velocity, seed, fixed)");
}

// ---- [[wall]]
// ------------------------------------------------------------------------------------

TEST(ConfigWall, NameKindAndMaterial) {
  EXPECT_CONFIG_ERROR(edit(kBase, "name = \"gate\"\n", ""),
                      "[wall.0] missing required key 'name' (expected a non-empty string)");
  EXPECT_CONFIG_ERROR(kBase + kWallHead + kWallBody,
                      "[wall.gate] name = \"gate\" (expected a unique name; wall 0 already has it)");
  EXPECT_CONFIG_ERROR(with_wall("kind = \"plain\"\n" + kWallBody),
                      "[wall.gate] kind = \"plain\" (expected one of \"plane\", \"rectangle\", "
                      "\"polygon\", \"stl\"; did you mean \"plane\"?)");
  EXPECT_CONFIG_ERROR(edit(kBase, "material = \"steel\"", "material = \"iron\""),
                      "[wall.gate] material = \"iron\" (expected a declared material: sand, steel)");
  EXPECT_CONFIG_ERROR(with_wall("kind = \"rectangle\"\n" + kWallBody),
                      "[wall.gate] key 'normal' does not apply to kind = \"rectangle\" (keys for "
                      "rectangle: name, kind, material, add_time, remove_time, corner, edge_a, "
                      "edge_b)");
}

TEST(ConfigWall, Plane) {
  EXPECT_CONFIG_ERROR(with_wall("point = [0, 0, 0]\nnormal = [0, 0, 0]\n"),
                      "[wall.gate] normal = [0, 0, 0] (expected a non-zero vector (|normal| > 0))");
  EXPECT_CONFIG_ERROR(with_wall("normal = [0, 0, 1]\n"),
                      "[wall.gate] missing required key 'point' (expected an array of 3 numbers "
                      "[x, y, z] in m)");
  EXPECT_EQ(load(with_wall("point = [0, 0, 0.5]\nnormal = [0, 0, -3]\n")).walls[0].normal, (Vec3{0, 0, -3}));
}

TEST(ConfigWall, Rectangle) {
  const std::string rect = "kind = \"rectangle\"\ncorner = [0, 0, 0]\nedge_a = [1, 0, 0]\nedge_b = B\n";
  EXPECT_EQ(load(with_wall(edit(rect, "B", "[0, 0.5, 0]"))).walls[0].edge_b, (Vec3{0, 0.5, 0}));
  EXPECT_CONFIG_ERROR(with_wall(edit(rect, "B", "[0.001, 1, 0]")),
                      "[wall.gate] edge_a = [1.0, 0.0, 0.0] and edge_b = [0.001, 1.0, 0.0] are "
                      "not perpendicular (expected |cos| <= 1e-9 between them; it is "
                      "0.001)");
  EXPECT_CONFIG_ERROR(with_wall(edit(rect, "B", "[0, 0, 0]")),
                      "[wall.gate] edge_b = [0, 0, 0] (expected a non-zero vector)");
  // Perpendicular within 1e-9 relative is accepted.
  EXPECT_NO_THROW(load(with_wall(edit(rect, "B", "[1e-10, 1, 0]"))));
}

TEST(ConfigWall, Polygon) {
  const auto poly = [](const std::string& v) {
    return with_wall("kind = \"polygon\"\nvertices = " + v + "\n");
  };
  const RunConfig c = load(poly("[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]"));
  EXPECT_EQ(c.walls[0].vertices.size(), 4u);
  EXPECT_EQ(c.walls[0].vertices[2], (Vec3{1, 1, 0}));
  EXPECT_CONFIG_ERROR(poly("[[0, 0, 0], [1, 0, 0]]"),
                      "[wall.gate] vertices = [[0, 0, 0], [1, 0, 0]] (expected at least 3 "
                      "vertices)");
  EXPECT_CONFIG_ERROR(poly("[[0, 0, 0], [1, 0, 0], [1, 1, 0.01], [0, 1, 0]]"),
                      "[wall.gate] vertices = [[0, 0, 0], [1, 0, 0], [1, 1, 0.01], [0, 1, 0]] "
                      "(expected planar vertices (within 1e-9 of the polygon size); vertex 0 is "
                      "0.0025 m off the plane)");
  EXPECT_CONFIG_ERROR(poly("[[0, 0, 0], [2, 0, 0], [1, 0.5, 0], [2, 2, 0], [0, 2, 0]]"),
                      "[wall.gate] vertices = [[0, 0, 0], [2, 0, 0], [1, 0.5, 0], [2, 2, 0], [0, "
                      "2, 0]] (expected a convex polygon; the turn at vertex 2 goes the other way)");
  // A pentagram turns the same way at every vertex but winds twice.
  const std::string star =
      "[[1, 0, 0], [-0.809017, -0.587785, 0], [0.309017, 0.951057, 0], "
      "[0.309017, -0.951057, 0], [-0.809017, 0.587785, 0]]";
  const std::string msg = error_of(poly(star));
  EXPECT_NE(msg.find("(expected a convex polygon; the outline crosses itself)"), std::string::npos) << msg;
  EXPECT_CONFIG_ERROR(poly("[[0, 0, 0], [1, 0, 0], [2, 0, 0]]"),
                      "[wall.gate] vertices = [[0, 0, 0], [1, 0, 0], [2, 0, 0]] (expected a "
                      "polygon with non-zero area)");
  EXPECT_CONFIG_ERROR(poly("[[0, 0, 0], [1, 0], [0, 1, 0]]"),
                      "[wall.gate] vertices = [[0, 0, 0], [1, 0], [0, 1, 0]] (expected an array "
                      "of [x, y, z] points; element 1 is not 3 finite numbers)");
}

TEST(ConfigWall, Stl) {
  const fs::path dir = temp_folder("wall_stl");
  touch(dir / "hopper.stl");
  const std::string text = with_wall("kind = \"stl\"\npath = \"hopper.stl\"\nscale = S\n");
  const RunConfig c = load_config_string(edit(text, "S", "0.001"), "x.toml", dir.string());
  EXPECT_EQ(c.walls[0].path, (dir / "hopper.stl").lexically_normal().string());
  EXPECT_EQ(c.walls[0].scale, 0.001);
  EXPECT_EQ(c.walls[0].translate, (Vec3{0, 0, 0}));
  try {
    load_config_string(edit(text, "S", "0"), "x.toml", dir.string());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "config error: [wall.gate] scale = 0 (expected scale > 0)");
  }
  const std::string msg = error_of(edit(text, "S", "1"));  // base dir "." has no hopper.stl
  EXPECT_NE(msg.find("[wall.gate] path = \"hopper.stl\" (expected an existing file; resolved to"),
            std::string::npos)
      << msg;
}

TEST(ConfigWall, AddAndRemoveTimes) {
  const RunConfig c = load(with_wall(kWallBody + "add_time = 0.1\nremove_time = 0.2\n"));
  EXPECT_EQ(c.walls[0].add_time, 0.1);
  EXPECT_EQ(c.walls[0].remove_time, 0.2);
  EXPECT_FALSE(load(kBase).walls[0].remove_time);
  EXPECT_CONFIG_ERROR(with_wall(kWallBody + "add_time = 0.3\nremove_time = 0.2\n"),
                      "[wall.gate] remove_time = 0.2 (expected remove_time > add_time = 0.3)");
  EXPECT_CONFIG_ERROR(with_wall(kWallBody + "remove_time = -1\n"),
                      "[wall.gate] remove_time = -1 (expected remove_time >= 0 (s))");
  EXPECT_CONFIG_ERROR(with_wall(kWallBody + "add_time = -1\n"),
                      "[wall.gate] add_time = -1 (expected add_time >= 0 (s))");
}

// ---- [neighbor], [output]
// ------------------------------------------------------------------------

TEST(ConfigNeighborOutput, Ranges) {
  EXPECT_CONFIG_ERROR(kBase + "[neighbor]\nskin = 0\n", "[neighbor] skin = 0 (expected skin > 0 (m))");
  EXPECT_CONFIG_ERROR(kBase + "[neighbor]\nsort_every = -1\n",
                      "[neighbor] sort_every = -1 (expected 0 <= sort_every <= 2147483647 (0: "
                      "never))");
  EXPECT_CONFIG_ERROR(kBase + "[neighbor]\nsort_every = 2.0\n",
                      "[neighbor] sort_every = 2.0 (expected an integer, got a float)");
  EXPECT_CONFIG_ERROR(kBase + "[output]\ninterval = 0\n",
                      "[output] interval = 0 (expected interval > 0 (s))");
  EXPECT_CONFIG_ERROR(kBase + "[output]\nvtk_interval = -0.01\n",
                      "[output] vtk_interval = -0.01 (expected vtk_interval >= 0 (s; 0: no snapshots))");
  const RunConfig c = load(kBase +
                           "[neighbor]\nskin = 0.001\nsort_every = 0\n[output]\n"
                           "interval = 0.5\nvtk_interval = 1\nwrite_final_state = false\n");
  EXPECT_EQ(c.neighbor.skin, 0.001);
  EXPECT_EQ(c.neighbor.sort_every, 0);
  EXPECT_EQ(c.output.interval, 0.5);
  EXPECT_EQ(c.output.vtk_interval, 1.0);
  EXPECT_FALSE(c.output.write_final_state);
  const RunConfig d = load(kBase);
  EXPECT_FALSE(d.neighbor.skin);
  EXPECT_EQ(d.neighbor.sort_every, 1);
  EXPECT_FALSE(d.output.vtk_interval);
  EXPECT_TRUE(d.output.write_final_state);
}

// ---- overrides
// -----------------------------------------------------------------------------------

TEST(ConfigOverride, DottedKeys) {
  const RunConfig c = load(
      kBase, {"simulation.duration=0.5", "output.vtk_interval=0.01", "domain.periodic=[true,false,false]"});
  EXPECT_EQ(c.simulation.duration, 0.5);
  EXPECT_EQ(c.output.vtk_interval, 0.01);
  EXPECT_EQ(c.domain.periodic, (std::array<bool, 3>{true, false, false}));
  // Later overrides win; spaces around the parts are ignored.
  EXPECT_EQ(load(kBase, {"simulation.duration=0.5", " simulation.duration = 0.25 "}).simulation.duration,
            0.25);
}

TEST(ConfigOverride, ArrayElementsByIndexAndByName) {
  EXPECT_EQ(load(kBase, {"material.0.density=2000"}).materials[0].density, 2000.0);
  EXPECT_EQ(load(kBase, {"material.sand.density=2000"}).materials[0].density, 2000.0);
  EXPECT_EQ(load(kBase, {"wall.gate.normal=[0,0,2]"}).walls[0].normal, (Vec3{0, 0, 2}));
  EXPECT_EQ(load(kBase, {"contact.sand-steel.friction=0.3"}).contacts[1].friction, 0.3);
  EXPECT_EQ(load(kBase, {"contact.steel-sand.friction=0.3"}).contacts[1].friction, 0.3);
  EXPECT_EQ(load(edit(kBase, "name = \"bed\"\n", ""), {"insert.insert0.count=5"}).inserts[0].count, 5);
}

TEST(ConfigOverride, BareWordIsAString) {
  EXPECT_EQ(load(kBase, {"contact.0.tangential_frame=rotate"}).contacts[0].tangential_frame,
            TangentialFrame::rotate);
  EXPECT_EQ(load(kBase, {"contact.0.rolling=\"cdt\""}).contacts[0].rolling, RollingModel::cdt);
}

TEST(ConfigOverride, ValuesAreValidatedLikeTheFile) {
  EXPECT_EQ(error_of(kBase, {"contact.sand-sand.restitution=1.4"}),
            "config error: [contact.sand-sand] restitution = 1.4 (expected 0 < restitution <= 1)");
  EXPECT_EQ(error_of(kBase, {"simulation.duration=abc"}),
            "config error: [simulation] duration = \"abc\" (expected a number, got a string)");
}

TEST(ConfigOverride, UnknownKeysAreCaught) {
  EXPECT_EQ(error_of(kBase, {"simulation.durration=1"}),
            "config error: [simulation] unknown key 'durration' (did you mean 'duration'?)");
  EXPECT_EQ(error_of(kBase, {"simulaton.duration=1"}),
            "config error: unknown top-level key 'simulaton' (did you mean 'simulation'?)");
  EXPECT_EQ(error_of(kBase, {"material.sand.densityy=1"}),
            "config error: [material.sand] unknown key 'densityy' (did you mean 'density'?)");
  EXPECT_EQ(error_of(kBase, {"neighbor.skin.value=1"}),
            "config error: [neighbor] skin = { value = 1 } (expected a number, got a table)");
}

TEST(ConfigOverride, MalformedOrUnresolvable) {
  EXPECT_EQ(error_of(kBase, {"simulation.duration"}),
            "config error: override 'simulation.duration' is malformed (no '='; expected "
            "key=value, e.g. simulation.duration=0.5)");
  EXPECT_EQ(error_of(kBase, {"simulation..duration=1"}),
            "config error: override 'simulation..duration=1' is malformed (empty key segment; "
            "expected key=value, e.g. simulation.duration=0.5)");
  EXPECT_EQ(error_of(kBase, {"=1"}),
            "config error: override '=1' is malformed (empty key segment; expected key=value, "
            "e.g. simulation.duration=0.5)");
  EXPECT_EQ(error_of(kBase, {"material.5.density=1"}),
            "config error: override 'material.5.density=1': [[material]] has no element 5 (it "
            "has 2)");
  EXPECT_EQ(error_of(kBase, {"material.gravel.density=1"}),
            "config error: override 'material.gravel.density=1': no [[material]] element named "
            "'gravel'");
  EXPECT_EQ(error_of(kBase, {"material.0=1"}),
            "config error: override 'material.0=1': 'material' is an array of tables; address a "
            "key of one element, e.g. material.0.<key>=<value> or material.<name>.<key>=<value>");
  EXPECT_EQ(error_of(kBase, {"simulation.duration.x=1"}),
            "config error: override 'simulation.duration.x=1': 'simulation.duration' is a float, "
            "not a table");
}

TEST(ConfigOverride, AppliesToFiles) {
  const RunConfig c = load_config_file(source_dir() + "/examples/pile.toml",
                                       {"simulation.duration=0.2", "insert.pour.count=100"});
  EXPECT_EQ(c.simulation.duration, 0.2);
  EXPECT_EQ(c.inserts[0].count, 100);
}

// ---- helpers
// -------------------------------------------------------------------------------------

TEST(ConfigEnums, NamesMatchTheSchema) {
  EXPECT_EQ(to_string(NormalModel::hooke), "hooke");
  EXPECT_EQ(to_string(NormalModel::hertz), "hertz");
  EXPECT_EQ(to_string(TangentialFrame::project), "project");
  EXPECT_EQ(to_string(TangentialFrame::rotate), "rotate");
  EXPECT_EQ(to_string(RollingModel::none), "none");
  EXPECT_EQ(to_string(RollingModel::cdt), "cdt");
  EXPECT_EQ(to_string(RollingModel::epsd), "epsd");
  EXPECT_EQ(to_string(RollingModel::epsd_projected), "epsd_projected");
  EXPECT_EQ(to_string(RollingLever::effective_radius), "effective_radius");
  EXPECT_EQ(to_string(RollingLever::particle_radius), "particle_radius");
  EXPECT_EQ(to_string(InsertKind::random), "random");
  EXPECT_EQ(to_string(InsertKind::lattice), "lattice");
  EXPECT_EQ(to_string(InsertKind::file), "file");
  EXPECT_EQ(to_string(WallKind::plane), "plane");
  EXPECT_EQ(to_string(WallKind::rectangle), "rectangle");
  EXPECT_EQ(to_string(WallKind::polygon), "polygon");
  EXPECT_EQ(to_string(WallKind::stl), "stl");
}

TEST(ConfigUtil, EditDistanceAndSuggestions) {
  using talus::config::detail::closest;
  using talus::config::detail::edit_distance;
  EXPECT_EQ(edit_distance("normal", "normal"), 0u);
  EXPECT_EQ(edit_distance("normall", "normal"), 1u);
  EXPECT_EQ(edit_distance("nromal", "normal"), 1u);  // a transposition
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(closest("densty", {"name", "density"}), "density");
  EXPECT_FALSE(closest("colour", {"interval", "vtk_interval"}));
}

TEST(ConfigUtil, ShowWritesValuesAsTomlDoes) {
  using talus::config::detail::show_real;
  EXPECT_EQ(show_real(1.4), "1.4");
  EXPECT_EQ(show_real(100), "100.0");
  EXPECT_EQ(show_real(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(talus::config::detail::quote("a\"b"), "\"a\\\"b\"");
}

TEST(ConfigUtil, ShortestFloatsRewritesNumbersNotStrings) {
  using talus::config::detail::shortest_floats;
  const std::string in =
      "a = 0.10000000000000001\n"
      "b = [ 9.8100000000000005, 1, -0.050000000000000003 ]\n"
      "name = '0.10000000000000001'\n"
      "c = \"x \\\" 0.10000000000000001\"\n"
      "d = 12345\n"
      "e = 1.0000000000000001e-05\n"
      "[[gravity.change]]\n"
      "edge_a = 200000000000.0\n";
  const std::string out =
      "a = 0.1\n"
      "b = [ 9.81, 1, -0.05 ]\n"
      "name = '0.10000000000000001'\n"
      "c = \"x \\\" 0.10000000000000001\"\n"
      "d = 12345\n"
      "e = 1e-05\n"
      "[[gravity.change]]\n"
      "edge_a = 200000000000.0\n";
  EXPECT_EQ(shortest_floats(in), out);
}

TEST(ConfigRoundTrip, WritesShortFloats) {
  const std::string text = to_toml(load_config_file(source_dir() + "/examples/pile.toml"));
  EXPECT_NE(text.find("rolling_friction = 0.1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("vector = [ 0.0, 0.0, -9.81 ]"), std::string::npos) << text;
  EXPECT_NE(text.find("normal_stiffness = 10000.0\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("00000000"), std::string::npos) << text;
}

// ---- keys that would be ignored, causes named -----------------------------------------------

TEST(ConfigContact, RollingKeysWithoutARollingModelAreRefused) {
  const std::string with_friction =
      edit(kBase, "materials = [\"sand\", \"sand\"]\nnormal_stiffness = 1e4",
           "materials = [\"sand\", \"sand\"]\nnormal_stiffness = 1e4\nrolling_friction = 0.1");
  const std::string msg = error_of(with_friction);
  EXPECT_NE(msg.find("rolling_friction = 0.1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("rolling = \"none\" ignores it"), std::string::npos) << msg;
  // with a rolling model it is read
  const RunConfig c =
      load(edit(with_friction, "rolling_friction = 0.1", "rolling_friction = 0.1\nrolling = \"cdt\""));
  EXPECT_EQ(c.contacts.at(0).rolling_friction, 0.1);
  // an explicit 0 changes nothing and is accepted
  EXPECT_NO_THROW(load(edit(with_friction, "rolling_friction = 0.1", "rolling_friction = 0.0")));
}

TEST(ConfigInsert, RadiusBeyondAPeriodicLengthNamesThePeriodicLength) {
  const std::string text =
      edit(edit(kBase, "hi = [1, 1, 1]", "hi = [1, 0.03, 1]\nperiodic = [false, true, false]"),
           "lo = [0.1, 0.1, 0.1]\nhi = [0.9, 0.9, 0.9]", "lo = [0.1, 0.0, 0.1]\nhi = [0.9, 0.03, 0.9]");
  const std::string msg = error_of(text);
  EXPECT_NE(msg.find("periodic length along y (0.03 m)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("2 * (2 * largest radius + skin)"), std::string::npos) << msg;
}

TEST(ConfigInsert, CountIsBounded) {
  EXPECT_CONFIG_ERROR(edit(kBase, "count = 10", "count = 1000000000000"),
                      "[insert.bed] count = 1000000000000 (expected 0 < count <= 50000000)");
}
