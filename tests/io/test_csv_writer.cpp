#include <gtest/gtest.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_writer.hpp"
#include "support/refusal.hpp"

namespace fs = std::filesystem;
using talus::io::CsvWriter;
using talus::io::read_file;

namespace {

class CsvWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("talus_csvw_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos < s.size()) {
    std::size_t e = s.find('\n', pos);
    if (e == std::string::npos) e = s.size();
    out.push_back(s.substr(pos, e - pos));
    pos = e + 1;
  }
  return out;
}

std::string printf17(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

TEST_F(CsvWriterTest, WritesHeaderThenRows) {
  const fs::path p = dir_ / "r.csv";
  {
    CsvWriter w(p, {"time_s", "kinetic_energy_J"});
    const std::vector<double> r1 = {0.0, 1.5};
    const std::vector<double> r2 = {0.25, -2.0};
    w.row(r1);
    w.row(r2);
  }
  const auto l = lines(read_file(p));
  ASSERT_EQ(l.size(), 3u);
  EXPECT_EQ(l[0], "time_s,kinetic_energy_J");
  EXPECT_EQ(l[1], "0,1.5");
  EXPECT_EQ(l[2], "0.25,-2");
}

TEST_F(CsvWriterTest, NumbersArePrintf17gAndRoundTripExactly) {
  const fs::path p = dir_ / "x.csv";
  const std::vector<double> vals = {0.1,
                                    1.0 / 3.0,
                                    -1e-300,
                                    6.02214076e23,
                                    std::numeric_limits<double>::denorm_min(),
                                    std::numeric_limits<double>::max(),
                                    0.165508};
  {
    CsvWriter w(p, std::vector<std::string>(vals.size(), "c"));
    w.row(vals);
  }
  const auto l = lines(read_file(p));
  ASSERT_EQ(l.size(), 2u);
  std::size_t start = 0;
  for (std::size_t i = 0; i < vals.size(); ++i) {
    const std::size_t comma = std::min(l[1].find(',', start), l[1].size());
    const std::string cell = l[1].substr(start, comma - start);
    EXPECT_EQ(cell, printf17(vals[i]));
    double back = 0;
    std::from_chars(cell.data(), cell.data() + cell.size(), back);
    EXPECT_EQ(back, vals[i]) << cell;
    start = comma + 1;
  }
}

TEST_F(CsvWriterTest, RowSizeMismatchThrowsAndWritesNothing) {
  const fs::path p = dir_ / "m.csv";
  CsvWriter w(p, {"a", "b", "c"});
  const std::vector<double> two = {1, 2};
  const std::vector<double> four = {1, 2, 3, 4};
  talus::test_support::expect_refused<talus::Error>([&] { w.row(two); },
                                                    {"2 values", "expected 3", p.string()},
                                                    "row with 2 values for 3 columns did not throw");
  EXPECT_THROW(w.row(four), talus::Error);
  const std::vector<std::string> cells = {"x"};
  EXPECT_THROW(w.row_mixed(cells), talus::Error);
  EXPECT_EQ(read_file(p), "a,b,c\n");
  EXPECT_THROW(CsvWriter(dir_ / "none.csv", {}), talus::Error);
}

TEST_F(CsvWriterTest, EveryRowIsOnDiskWhileWriterIsAlive) {
  const fs::path p = dir_ / "live.csv";
  CsvWriter w(p, {"step", "value"});
  EXPECT_EQ(read_file(p), "step,value\n");
  const std::vector<double> r1 = {1, 0.5};
  w.row(r1);
  EXPECT_EQ(read_file(p), "step,value\n1,0.5\n");
  const std::vector<std::string> r2 = {"2", "settle"};
  w.row_mixed(r2);
  EXPECT_EQ(read_file(p), "step,value\n1,0.5\n2,settle\n");
}

TEST_F(CsvWriterTest, MixedCellsAreQuotedWhenNeeded) {
  const fs::path p = dir_ / "q.csv";
  {
    CsvWriter w(p, {"stage", "note"});
    const std::vector<std::string> r = {"release", "a,b \"c\""};
    w.row_mixed(r);
  }
  EXPECT_EQ(read_file(p), "stage,note\nrelease,\"a,b \"\"c\"\"\"\n");
}

TEST_F(CsvWriterTest, TruncatesExistingFile) {
  const fs::path p = dir_ / "t.csv";
  talus::io::write_file_atomic(p, "old,content\n1,2\n3,4\n");
  CsvWriter w(p, {"new"});
  EXPECT_EQ(read_file(p), "new\n");
}

TEST_F(CsvWriterTest, OpenErrorNamesPath) {
  const fs::path p = dir_ / "missing_dir" / "a.csv";
  talus::test_support::expect_refused<talus::Error>([&] { CsvWriter w(p, {"a"}); },
                                                    {p.string(), "No such file or directory"},
                                                    "opening in a missing directory did not throw");
}
