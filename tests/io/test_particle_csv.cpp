#include <gtest/gtest.h>
#include <unistd.h>

#include <fmt/format.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/particle_csv.hpp"

namespace fs = std::filesystem;
using talus::ParticleId;
using talus::ParticleInit;
using talus::ParticleStore;
using talus::Vec3;
using talus::io::read_particles_csv;
using talus::io::write_file_atomic;
using talus::io::write_particles_csv;

namespace {

const fs::path kStartCsv = fs::path(TALUS_SOURCE_DIR) / "bench" / "start.csv";
constexpr const char* kHeader = "id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s\n";

class ParticleCsv : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("talus_pcsv_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Writes `content` to a file and returns the message read_particles_csv throws for it.
  std::string error_for(const std::string& content) {
    const fs::path p = dir_ / "bad.csv";
    write_file_atomic(p, content);
    try {
      read_particles_csv(p);
    } catch (const talus::Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(p.string()), std::string::npos) << "message does not name the file: " << msg;
      return msg;
    }
    ADD_FAILURE() << "no error for:\n" << content;
    return {};
  }
  fs::path dir_;
};

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "in: " << (haystack)

}  // namespace

TEST_F(ParticleCsv, ReadsBenchStartFile) {
  ASSERT_TRUE(fs::exists(kStartCsv)) << kStartCsv;
  const auto ps = read_particles_csv(kStartCsv);
  ASSERT_EQ(ps.size(), 7166u);
  EXPECT_EQ(ps[0].id, ParticleId{1});
  EXPECT_EQ(ps[0].position, (Vec3{0.165508, 0.0411859, 0.00399962}));
  EXPECT_EQ(ps[0].velocity, (Vec3{0.109870731, 0, 0}));
  EXPECT_EQ(ps[0].angular_velocity, (Vec3{}));
  for (const auto& p : ps) EXPECT_EQ(p.radius, 0.004);
}

TEST_F(ParticleCsv, WriteReadRoundTripIsExactAndSkipsGhosts) {
  ParticleStore store;
  ParticleInit a;
  a.id = ParticleId{7};
  a.position = {0.1, 1.0 / 3.0, -2.5e-7};
  a.velocity = {1e-300, -0.109870731, 3.0};
  a.angular_velocity = {0.7, -12.25, 1.0 / 7.0};
  a.radius = 0.004;
  a.density = 2500;
  store.add(a);
  ParticleInit b = a;
  b.id = ParticleId{talus::io::kMaxCsvParticleId};  // the largest id a file may give
  b.position = {2, 3, 4};
  b.radius = 0.0031;
  store.add(b);
  store.add_ghost(0, {1, 0, 0});  // ghosts are never written
  const fs::path p = dir_ / "out.csv";
  write_particles_csv(p, store);

  EXPECT_EQ(talus::io::read_file(p).substr(0, 72),
            "id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s\n");
  const auto back = read_particles_csv(p);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].id, a.id);
  EXPECT_EQ(back[0].position, a.position);
  EXPECT_EQ(back[0].velocity, a.velocity);
  EXPECT_EQ(back[0].angular_velocity, a.angular_velocity);
  EXPECT_EQ(back[0].radius, a.radius);
  EXPECT_EQ(back[1].id, b.id);
  EXPECT_EQ(back[1].radius, b.radius);
  EXPECT_FALSE(fs::exists(talus::io::atomic_temp_path(p)));
}

TEST_F(ParticleCsv, AcceptsCrlfBlankLinesAndAngularColumns) {
  const fs::path p = dir_ / "ok.csv";
  write_file_atomic(p,
                    "id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s\r\n"
                    "3,1,2,3,0.5,4,5,6,7,8,9\r\n"
                    "\r\n"
                    "4, 1e-3 ,2,3,0.5,0,0,0,0,0,-1\r\n");
  const auto ps = read_particles_csv(p);
  ASSERT_EQ(ps.size(), 2u);
  EXPECT_EQ(ps[0].angular_velocity, (Vec3{7, 8, 9}));
  EXPECT_EQ(ps[1].position.x, 1e-3);
  EXPECT_EQ(ps[1].angular_velocity.z, -1);
}

TEST_F(ParticleCsv, MissingFile) {
  try {
    read_particles_csv(dir_ / "nope.csv");
    FAIL();
  } catch (const talus::Error& e) {
    EXPECT_CONTAINS(e.what(), "nope.csv");
    EXPECT_CONTAINS(e.what(), "No such file or directory");
  }
}

TEST_F(ParticleCsv, WrongHeaderSaysExpectedAndFound) {
  const std::string msg = error_for("id,x,y,z,r,vx,vy,vz\n1,0,0,0,1,0,0,0\n");
  EXPECT_CONTAINS(msg, "wrong header");
  EXPECT_CONTAINS(msg, "expected 'id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s'");
  EXPECT_CONTAINS(msg, "found 'id,x,y,z,r,vx,vy,vz'");
  EXPECT_CONTAINS(error_for(""), "empty file");
}

TEST_F(ParticleCsv, WrongColumnCountNamesLine) {
  const std::string msg = error_for(std::string(kHeader) + "1,0,0,0,1,0,0,0\n2,0,0,0,1,0,0\n");
  EXPECT_CONTAINS(msg, "line 3");
  EXPECT_CONTAINS(msg, "expected 8 columns, found 7");
}

TEST_F(ParticleCsv, UnparsableNumberNamesLineColumnAndText) {
  const std::string msg = error_for(std::string(kHeader) + "1,0,0,0,1,0,0,0\n2,0,0.1x,0,1,0,0,0\n");
  EXPECT_CONTAINS(msg, "line 3");
  EXPECT_CONTAINS(msg, "'y_m'");
  EXPECT_CONTAINS(msg, "'0.1x'");
  const std::string empty_cell = error_for(std::string(kHeader) + "1,0,0,0,1,,0,0\n");
  EXPECT_CONTAINS(empty_cell, "'vx_m_s'");
  const std::string bad_id = error_for(std::string(kHeader) + "-1,0,0,0,1,0,0,0\n");
  EXPECT_CONTAINS(bad_id, "column 'id'");
  EXPECT_CONTAINS(bad_id, "'-1'");
}

TEST_F(ParticleCsv, NonPositiveRadius) {
  const std::string zero = error_for(std::string(kHeader) + "5,0,0,0,0,0,0,0\n");
  EXPECT_CONTAINS(zero, "line 2");
  EXPECT_CONTAINS(zero, "radius must be > 0");
  EXPECT_CONTAINS(zero, "id 5");
  EXPECT_CONTAINS(error_for(std::string(kHeader) + "5,0,0,0,-0.1,0,0,0\n"), "found -0.1");
}

TEST_F(ParticleCsv, DuplicateIdNamesBothLines) {
  const std::string msg =
      error_for(std::string(kHeader) + "1,0,0,0,1,0,0,0\n9,0,0,0,1,0,0,0\n9,1,0,0,1,0,0,0\n");
  EXPECT_CONTAINS(msg, "line 4");
  EXPECT_CONTAINS(msg, "duplicate id 9");
  EXPECT_CONTAINS(msg, "first on line 3");
}

TEST_F(ParticleCsv, NonFiniteValues) {
  const std::string nan = error_for(std::string(kHeader) + "1,0,nan,0,1,0,0,0\n");
  EXPECT_CONTAINS(nan, "line 2");
  EXPECT_CONTAINS(nan, "'y_m'");
  EXPECT_CONTAINS(nan, "not finite");
  EXPECT_CONTAINS(error_for(std::string(kHeader) + "1,0,0,0,inf,0,0,0\n"), "not finite");
  EXPECT_CONTAINS(error_for(std::string(kHeader) + "1,0,0,0,1,0,0,-INF\n"), "'vz_m_s'");
}

// Every refusal is bad input (talus::InputError: exit code 2 from the CLI), naming the file, the
// line and column, and what was expected. (They were talus::Error: exit code 1.)
TEST_F(ParticleCsv, EveryRefusalIsInputErrorSayingWhatWasExpected) {
  const std::string h = kHeader;
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases{
      {h + "1,0,nan,0,1,0,0,0\n", {"line 2", "column 'y_m'", "expected a finite number"}},
      {h + "1,0,0,0,1,0,0,0\n1,0,0,0,1,0,0,0\n", {"line 3", "duplicate id 1", "expected each id once"}},
      {"id;x;y;z\n1;0;0;0\n", {"line 1", "wrong header", "expected 'id,x_m,"}},
      {h + "1,0,0,0,-0.5,0,0,0\n", {"line 2", "radius_m", "radius must be > 0, found -0.5"}},
      {h + "1,0,0,0,1,0,0,zzz\n", {"line 2", "'vz_m_s'", "'zzz'", "expected a decimal number"}},
      {h + "1,0,0,0,1,0,0,0\n2,0,0,", {"line 3", "expected 8 columns, found 4"}},  // truncated
      {std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16), {"line 1", "wrong header", "\\x89PNG"}},
  };
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const fs::path p = dir_ / ("bad" + std::to_string(k) + ".csv");
    write_file_atomic(p, cases[k].first);
    try {
      read_particles_csv(p);
      ADD_FAILURE() << "no error for case " << k;
    } catch (const talus::InputError& e) {
      EXPECT_CONTAINS(e.what(), p.string());
      for (const std::string& part : cases[k].second) EXPECT_CONTAINS(e.what(), part);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "case " << k << ": not an InputError: " << e.what();
    }
  }
}

// Ids index arrays downstream (the contact histories saved at each list rebuild, the flume's mass
// ledger), so an id far above the particle count is refused here instead of costing gigabytes
// there: 4294967295 would have made PairList::save_history allocate 2 x 16 GiB.
TEST_F(ParticleCsv, RefusesIdsAboveTheLimit) {
  const std::string msg = error_for(std::string(kHeader) + "4294967295,0,0,0,1,0,0,0\n");
  EXPECT_CONTAINS(msg, "column 'id'");
  EXPECT_CONTAINS(msg, "'4294967295'");
  EXPECT_CONTAINS(msg, fmt::format("from 0 to {}", talus::io::kMaxCsvParticleId));
  const auto ok = talus::io::parse_particles_csv(
      std::string(kHeader) + fmt::format("{},0,0,0,1,0,0,0\n", talus::io::kMaxCsvParticleId), "max.csv");
  ASSERT_EQ(ok.size(), 1u);
  EXPECT_EQ(ok[0].id.value, talus::io::kMaxCsvParticleId);
}

// A damaged line is neither split into millions of cells nor shown whole in the message.
TEST_F(ParticleCsv, ALongDamagedLineIsCountedNotSplitOrEchoed) {
  const std::string msg = error_for(std::string(kHeader) + std::string(100000, ',') + "\n");
  EXPECT_CONTAINS(msg, "expected 8 columns, found 100001");
  const std::string long_cell =
      error_for(std::string(kHeader) + "1,0,0,0,1,0,0," + std::string(5000, '7') + "x\n");
  EXPECT_CONTAINS(long_cell, "... (5001 bytes)");
  EXPECT_LT(long_cell.size(), 400u) << long_cell;
}
