#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/vtk.hpp"
#include "support/refusal.hpp"

namespace fs = std::filesystem;
using talus::ParticleId;
using talus::ParticleInit;
using talus::ParticleStore;
using talus::Vec3;
using talus::io::PvdSeries;
using talus::io::WallPolygon;

namespace {

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

/// Runs tests/scripts/check_vtk.py on `file` with `args`; returns its exit status (-1 if it did not
/// exit normally). The interpreter is $TALUS_PYTHON or python3 (the script itself falls back to the
/// system python3 when the first has no VTK modules).
int check_vtk(const fs::path& file, const std::vector<std::string>& args) {
  const char* py = std::getenv("TALUS_PYTHON");
  const fs::path script = fs::path(TALUS_SOURCE_DIR) / "tests" / "scripts" / "check_vtk.py";
  // Built with += only: GCC 12 gives a false -Wrestrict for "literal" + std::string&&.
  std::string cmd = shell_quote(py ? py : "python3");
  for (const std::string& a : {script.string(), file.string()}) {
    cmd += ' ';
    cmd += shell_quote(a);
  }
  for (const auto& a : args) {
    cmd += ' ';
    cmd += shell_quote(a);
  }
  const int status = std::system(cmd.c_str());
  if (status == -1 || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

class Vtk : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("talus_vtk_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

ParticleStore three_particles() {
  ParticleStore ps;
  ParticleInit p;
  p.density = 2500;
  p.id = ParticleId{10};
  p.position = {0.1, 0.2, 0.3};
  p.velocity = {3, 0, 0};
  p.angular_velocity = {0.5, -1.5, 2.5};
  p.radius = 0.004;
  ps.add(p);
  p.id = ParticleId{11};
  p.position = {-1, 1.0 / 3.0, 2};
  p.velocity = {1, 2, -2};
  p.angular_velocity = {};
  p.radius = 0.0025;
  ps.add(p);
  p.id = ParticleId{4000000000u};
  p.position = {5, 6, 7};
  p.velocity = {};
  p.radius = 0.001;
  ps.add(p);
  ps.add_ghost(0, {1, 0, 0});  // ghosts are never written
  return ps;
}

std::vector<WallPolygon> two_walls() {
  return {{"gate", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}},
          {"floor", {{0, 0, -1}, {2, 0, -1}, {2, 1, -1}, {0, 1, -1}}}};
}

}  // namespace

TEST_F(Vtk, ParticlesReadBackThroughVtk) {
  const fs::path f = dir_ / "particles_000.vtp";
  talus::io::write_particles_vtp(f, three_particles());
  EXPECT_FALSE(fs::exists(talus::io::atomic_temp_path(f)));
  EXPECT_EQ(check_vtk(f, {"--points",
                          "3",
                          "--verts",
                          "3",
                          "--array",
                          "speed",
                          "--min",
                          "0",
                          "--max",
                          "3.0",
                          "--array",
                          "id",
                          "--array",
                          "radius",
                          "--array",
                          "velocity",
                          "--array",
                          "angular_velocity",
                          "--components",
                          "velocity",
                          "3",
                          "--components",
                          "angular_velocity",
                          "3",
                          "--components",
                          "speed",
                          "1",
                          "--expect-array-value",
                          "speed",
                          "0",
                          "3.0",
                          "--expect-array-value",
                          "speed",
                          "1",
                          "3.0",
                          "--expect-array-value",
                          "speed",
                          "2",
                          "0",
                          "--expect-array-value",
                          "id",
                          "2",
                          "4000000000",
                          "--expect-array-value",
                          "radius",
                          "1",
                          "0.0025",
                          "--expect-array-value",
                          "velocity",
                          "1",
                          "1,2,-2",
                          "--expect-array-value",
                          "angular_velocity",
                          "0",
                          "0.5,-1.5,2.5",
                          "--expect-array-value",
                          "Points",
                          "1",
                          "-1,0.33333333333333331,2"}),
            0);
}

TEST_F(Vtk, CheckerFailsOnWrongExpectations) {
  const fs::path f = dir_ / "p.vtp";
  talus::io::write_particles_vtp(f, three_particles());
  EXPECT_EQ(check_vtk(f, {"--points", "3"}), 0);
  EXPECT_EQ(check_vtk(f, {"--points", "4"}), 1);  // the ghost must not be there
  EXPECT_EQ(check_vtk(f, {"--array", "no_such_array"}), 1);
  EXPECT_EQ(check_vtk(f, {"--array", "speed", "--max", "2.9"}), 1);
  EXPECT_EQ(check_vtk(f, {"--expect-array-value", "speed", "0", "3.0000001"}), 1);
  EXPECT_EQ(check_vtk(f, {"--expect-array-value", "speed", "3", "0"}), 1);  // no such point
  EXPECT_EQ(check_vtk(f, {"--polys", "1"}), 1);

  const fs::path broken = dir_ / "broken.vtp";
  std::string text = talus::io::read_file(f);
  text.resize(text.size() / 2);
  talus::io::write_file_atomic(broken, text);
  EXPECT_EQ(check_vtk(broken, {}), 2);
  EXPECT_EQ(check_vtk(dir_ / "absent.vtp", {}), 2);
}

TEST_F(Vtk, EmptyStoreGivesValidEmptyFile) {
  const fs::path f = dir_ / "empty.vtp";
  talus::io::write_particles_vtp(f, ParticleStore{});
  EXPECT_EQ(check_vtk(f, {"--points", "0", "--verts", "0"}), 0);
}

TEST_F(Vtk, WallsReadBackThroughVtk) {
  const fs::path f = dir_ / "walls.vtp";
  const auto walls = two_walls();
  talus::io::write_walls_vtp(f, walls);
  EXPECT_EQ(check_vtk(f, {"--points",
                          "7",
                          "--polys",
                          "2",
                          "--poly-sizes",
                          "3,4",
                          "--cell-array",
                          "wall_index",
                          "--expect-array-value",
                          "wall_index",
                          "0",
                          "0",
                          "--expect-array-value",
                          "wall_index",
                          "1",
                          "1",
                          "--expect-array-value",
                          "Points",
                          "5",
                          "2,1,-1"}),
            0);
  EXPECT_EQ(check_vtk(f, {"--polys", "3"}), 1);
  EXPECT_EQ(check_vtk(f, {"--poly-sizes", "4,3"}), 1);
}

TEST_F(Vtk, WallPolygonNeedsThreeVertices) {
  const std::vector<WallPolygon> bad = {{"sliver", {{0, 0, 0}, {1, 0, 0}}}};
  talus::test_support::expect_refused<talus::Error>(
      [&] { talus::io::write_walls_vtp(dir_ / "bad.vtp", bad); }, {"'sliver' has 2 vertices"},
      "a 2-vertex polygon was accepted");
  EXPECT_FALSE(fs::exists(dir_ / "bad.vtp"));
}

TEST_F(Vtk, PvdSeriesIsValidAfterEveryAdd) {
  const fs::path pvd = dir_ / "particles.pvd";
  PvdSeries series(pvd);
  EXPECT_EQ(check_vtk(pvd, {"--datasets", "0"}), 0);  // valid before the first frame

  const auto ps = three_particles();
  talus::io::write_particles_vtp(dir_ / "particles_000.vtp", ps);
  series.add(0.0, "particles_000.vtp");
  EXPECT_EQ(check_vtk(pvd, {"--datasets", "1", "--times", "0", "--points", "3"}), 0);

  fs::create_directories(dir_ / "frames");
  talus::io::write_particles_vtp(dir_ / "frames" / "particles_001.vtp", ps);
  series.add(0.5, "frames/particles_001.vtp");
  EXPECT_EQ(check_vtk(pvd, {"--datasets", "2", "--times", "0,0.5", "--points", "3", "--array", "speed"}), 0);
  EXPECT_EQ(check_vtk(pvd, {"--datasets", "3"}), 1);
  EXPECT_EQ(check_vtk(pvd, {"--times", "0,0.25"}), 1);
  ASSERT_EQ(series.entries().size(), 2u);

  series.add(1.0, "particles_002.vtp");  // listed but never written
  EXPECT_EQ(check_vtk(pvd, {}), 1);
  EXPECT_THROW(series.add(std::numeric_limits<double>::quiet_NaN(), "x.vtp"), talus::Error);
}

TEST_F(Vtk, PvdEscapesFileNames) {
  const fs::path pvd = dir_ / "odd.pvd";
  PvdSeries series(pvd);
  const std::string name = "a&b <\"q\">.vtp";
  talus::io::write_particles_vtp(dir_ / name, three_particles());
  series.add(0.25, name);
  EXPECT_EQ(check_vtk(pvd, {"--datasets", "1", "--times", "0.25", "--points", "3"}), 0);
}

TEST_F(Vtk, BinaryOutputIsCompact) {
  // 1000 particles: base64 binary is ~4/3 of 8 bytes per double, well under an ASCII %.17g dump.
  ParticleStore ps;
  for (std::uint32_t i = 0; i < 1000; ++i) {
    ParticleInit p;
    p.id = ParticleId{i};
    p.position = {0.001 * i, 1.0 / (i + 1.0), 0.5};
    p.velocity = {0.1, 0.2, 0.3};
    p.radius = 0.004;
    p.density = 2500;
    ps.add(p);
  }
  const fs::path f = dir_ / "big.vtp";
  talus::io::write_particles_vtp(f, ps);
  // 14 Float64 values + id + connectivity + offsets (Int64) per particle = 17 * 8 bytes raw.
  EXPECT_LT(fs::file_size(f), 1000u * 17u * 8u * 4u / 3u + 4096u);
  EXPECT_EQ(check_vtk(f, {"--points", "1000", "--expect-array-value", "id", "999", "999"}), 0);
}
