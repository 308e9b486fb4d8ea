// What `talus report` reads of a sweep's folder: a damaged study.json, summary.json or case CSV is
// refused as bad input (InputError, exit code 2) naming the file, the field and what was expected,
// never with a library's own message (nlohmann's "[json.exception.type_error.306]", or
// "cannot create std::vector larger than max_size()" from a final_state.csv without its columns).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/builtin_configs.hpp"
#include "io/config.hpp"
#include "io/particle_csv.hpp"
#include "scenario/flume_geometry.hpp"
#include "study/report.hpp"

namespace talus::study {
namespace {

namespace fs = std::filesystem;

// A sweep folder per test: study.json and cases/<name>/<files>, removed afterwards.
class ReportFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("talus_report_") + info->name() + "_" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  void write(const fs::path& rel, const std::string& bytes) {
    fs::create_directories((dir_ / rel).parent_path());
    std::ofstream(dir_ / rel, std::ios::binary) << bytes;
  }
  // The message write_report refuses the folder with; fails the test unless it is an InputError
  // naming `file` (relative to the folder) and every one of `parts`.
  std::string refusal(const std::string& file, const std::vector<std::string>& parts) {
    try {
      write_report(dir_);
      ADD_FAILURE() << "the report accepted the folder";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find((dir_ / file).string()), std::string::npos) << msg;
      for (const auto& p : parts)
        EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
      return msg;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not an InputError: " << e.what();
    }
    return {};
  }
  fs::path dir_;
};

constexpr const char* kOneCase = R"({"name": "s", "cases": [{"name": "c", "role": "case", "controls": {}}]})";

TEST_F(ReportFiles, GarbageStudyJsonNamesTheFieldAndWhatWasExpected) {
  write("study.json", R"({"name": "s", "cases": [5]})");  // was: [json.exception.type_error.306]
  refusal("study.json", {"\"cases\"[0]", "the number 5", "expected an object"});
  write("study.json", R"({"cases": {"a": 1}})");
  refusal("study.json", {"\"cases\"", "an object of 1 members", "expected an array"});
  write("study.json", R"({"cases": [{"name": "c", "controls": {"highest_point": 7}}]})");
  refusal("study.json", {"\"controls\".\"highest_point\"", "expected the name of a case"});
  write("study.json", std::string("\x00\x01garbage", 9));
  refusal("study.json", {"not valid JSON", "expected the study.json that `talus sweep` writes"});
  write("study.json", "[1, 2]");
  refusal("study.json", {"the whole file", "expected a JSON object"});
}

TEST_F(ReportFiles, ACaseNameMustBeAFolderOfTheSweep) {
  write("study.json", R"({"cases": [{"name": "../../etc"}]})");
  refusal("study.json", {"\"cases\"[0].\"name\"", "\"../../etc\"", "it names the case's folder"});
  write("study.json", R"({"cases": [{"name": "a"}, {"name": "a"}]})");
  refusal("study.json", {"\"cases\"[1].\"name\"", "each case named once"});
}

TEST_F(ReportFiles, TwoColumnFinalStateIsRefusedAsAParticleFile) {
  // was: "cannot create std::vector larger than max_size()" (no z_m column: NaN bins)
  write("study.json", kOneCase);
  write("cases/c/summary.json", R"({"status": "completed"})");
  write("cases/c/final_state.csv", "id,x_m\n1,0.5\n");
  refusal("cases/c/final_state.csv", {"line 1", "wrong header", "expected 'id,x_m,y_m,z_m,radius_m"});
}

TEST_F(ReportFiles, SummaryFieldsOfTheWrongType) {
  write("study.json", kOneCase);
  write("cases/c/summary.json", R"({"status": 3})");
  refusal("cases/c/summary.json", {"\"status\"", "the number 3", "expected a string"});
  write("cases/c/summary.json", R"({"status": "completed", "geometry": {"deflector": "yes"}})");
  refusal("cases/c/summary.json", {"\"geometry\".\"deflector\"", "expected true or false"});
  write("cases/c/summary.json", R"({"status": "completed", "froude_number": "fast"})");
  refusal("cases/c/summary.json", {"\"froude_number\"", "the string \"fast\"", "expected a number, or null"});
  write("cases/c/summary.json", "{\"status\": ");
  refusal("cases/c/summary.json", {"not valid JSON", "unexpected end of input"});
}

// Found by fuzz_report: a number beyond double made nlohmann throw out_of_range.406, which is not
// a parse_error, so it escaped as "[json.exception.out_of_range.406] ..." (exit code 1).
TEST_F(ReportFiles, ANumberBeyondDoubleIsBadInput) {
  write("study.json", kOneCase);
  write("cases/c/summary.json", R"({"status": "completed", "bulk_density_kg_m3": 5e806})");
  const std::string msg =
      refusal("cases/c/summary.json", {"not valid JSON", "number overflow parsing '5e806'"});
  EXPECT_EQ(msg.find("[json.exception"), std::string::npos) << msg;
  write("study.json", R"({"cases": [], "x": -1e400})");
  refusal("study.json", {"not valid JSON", "number overflow"});
}

TEST_F(ReportFiles, ATimeseriesRowWithoutOneCellAColumn) {
  write("study.json", kOneCase);
  write("cases/c/summary.json", R"({"status": "completed"})");
  write("cases/c/timeseries.csv", "time_s,ke_J\n0,1\n0.1\n");
  refusal("cases/c/timeseries.csv", {"line 3", "1 values where the header has 2 columns"});
}

// A missing file is missing data, not damage: the case is listed, the report still written.
TEST_F(ReportFiles, MissingFilesAreMissingCases) {
  write("study.json", kOneCase);
  const ReportResult r = write_report(dir_);
  ASSERT_EQ(r.missing.size(), 1u);
  EXPECT_EQ(r.missing[0], "c (no results)");
  EXPECT_TRUE(fs::exists(dir_ / "report" / "report.html"));
}

// Text from the files goes into cases.csv quoted and into report.html escaped.
TEST_F(ReportFiles, TextFromTheFilesIsQuotedAndEscaped) {
  write("study.json", R"({"name": "<b>s</b>", "cases": [{"name": "c", "role": "a,\"b\"\n<i>"}]})");
  const ReportResult r = write_report(dir_);
  const std::string text = io::read_file(r.dir / "cases.csv");
  EXPECT_NE(text.find("c,\"a,\"\"b\"\"\n<i>\",\"\",\"missing\""), std::string::npos) << text;
  const std::string page = io::read_file(r.dir / "report.html");
  EXPECT_EQ(page.find("<b>s</b>"), std::string::npos);
  EXPECT_NE(page.find("&lt;b&gt;s&lt;/b&gt;"), std::string::npos);
}

// Fig. 8: a static surface under an inclined (30 deg) deflector is bounded by it when it stays
// under the plate at every x, not merely under the tip, which stands higher than the plate's root.
TEST_F(ReportFiles, DeadzoneBoundedByThePlateAboveEachPointNotByTheTipHeight) {
  const config::RunConfig cfg = config::load_config_string(
      config::builtin_quick_look_config(), "<built-in>", ".",
      {"flume.barrier_height=0.1", "flume.deflector_angle_deg=30", "flume.deflector_length=0.07"});
  const FlumeGeometry g = derive_flume_geometry(*cfg.flume);
  const double D = cfg.flume->gate_to_barrier;
  ASSERT_GT(g.tip.z, g.top.z + 0.03 * D);  // the tip stands well above the plate's root
  write("study.json", kOneCase);
  write("cases/c/case.toml", config::to_toml(cfg));
  // (the structure comes from case.toml; the summary says only that the case has a deflector)
  write("cases/c/summary.json",
        R"({"status": "completed", "geometry": {"deflector": true, "alpha_deg": 30}})");
  // The plate's midpoint, and points 0.01 D below and 0.03 D above it (both under the tip).
  const double xm = 0.5 * (g.tip.x + g.top.x) / D, zm = 0.5 * (g.tip.z + g.top.z) / D;
  const auto surface = [&](double dz) {
    return fmt::format(
        "x_m,z_m,x_from_gate_over_gate_to_barrier,z_over_gate_to_barrier,static_particles\n"
        "0,0,{},{},5\n0,0,{},{},5\n",
        xm - 0.1, 0.05, xm, zm + dz);
  };
  write("cases/c/deadzone_0.500.csv", surface(-0.01));
  write("cases/c/deadzone_1.000.csv", surface(+0.03));
  const ReportResult r = write_report(dir_);
  const std::string text = io::read_file(r.dir / "report.md");
  const auto sentence = [&](const std::string& when) {
    const auto at = text.find("c at t = " + when + " s: under the deflector");
    return at == std::string::npos ? std::string() : text.substr(at, text.find('\n', at) - at);
  };
  EXPECT_NE(sentence("0.500").find("bounded by the deflector: agrees"), std::string::npos) << text;
  EXPECT_NE(sentence("1.000").find("above the deflector: differs"), std::string::npos) << text;
  EXPECT_NE(sentence("1.000").find("0.03 D over the plate"), std::string::npos) << sentence("1.000");
}

// The approach-flow table: cases with the same flow before impact (a shared hopper) share a block.
TEST_F(ReportFiles, ApproachFlowOfCasesWithTheSameFlowIsOneBlock) {
  write("study.json", R"({"name": "s", "cases": [{"name": "a", "role": "case"}, {"name": "b", "role": "case"},
                                                  {"name": "c", "role": "case"}]})");
  const auto summary = [](double h) {
    return fmt::format(
        R"({{"status": "completed", "geometry": {{"deflector": false}}, "flow_depth_at_U_m": {},
        "front_velocity_at_impact_m_s": 3.2, "stations": [{{"distance_upstream_m": 0.1,
        "depth_before_impact_m": 0.05, "velocity_before_impact_m_s": 3}}]}})",
        h);
  };
  write("cases/a/summary.json", summary(0.032));
  write("cases/b/summary.json", summary(0.032));
  write("cases/c/summary.json", summary(0.040));
  const ReportResult r = write_report(dir_);
  const std::string text = io::read_file(r.dir / "report.md");
  EXPECT_NE(text.find("| a, b | region U"), std::string::npos) << text;
  EXPECT_NE(text.find("| a, b | 0.1 m upstream | 50 |"), std::string::npos) << text;
  EXPECT_NE(text.find("| c | region U (u: the front's speed at plane U) |  | 40 | 3.2 |"), std::string::npos)
      << text;
  EXPECT_EQ(text.find("| b | region U"), std::string::npos) << text;
}

TEST(ReportReaders, CaseTableReadsNumbersAndTextAsNone) {
  const CaseTable t = parse_case_table("stage,time_s,x\r\nfill,0,\nflow,0.5,nan\n\nflow,1,2\n", "ts.csv");
  ASSERT_EQ(t.rows.size(), 3u);
  const auto time = t.column("time_s"), x = t.column("x"), none = t.column("absent");
  EXPECT_EQ(time, (std::vector<double>{0, 0.5, 1}));
  EXPECT_TRUE(std::isnan(x[0]) && std::isnan(x[1]));
  EXPECT_EQ(x[2], 2);
  EXPECT_TRUE(std::isnan(t.column("stage")[0]));
  ASSERT_EQ(none.size(), 3u);
  EXPECT_TRUE(std::isnan(none[2]));
  EXPECT_THROW(parse_case_table("a,b\n1,2,3\n", "ts.csv"), InputError);
}

// Fig. 5's bins exist only where particles are: one particle thrown 1 km up over a bed of 2 mm
// spheres makes no array of 500,000 bins (nor of 2^64, as a NaN height did).
TEST(ReportReaders, VelocityProfileBinsFollowTheParticles) {
  std::vector<io::CsvParticle> ps;
  for (int k = 0; k < 6; ++k) {
    io::CsvParticle p;
    p.id.value = static_cast<std::uint32_t>(k + 1);
    p.radius = 0.001;
    p.position = {0, 0, k < 3 ? 0.0005 : 0.0025};
    p.velocity = {k < 3 ? 1.0 : 2.0, 0, 0};
    ps.push_back(p);
  }
  io::CsvParticle far = ps[0];
  far.id.value = 99;
  far.position.z = 1000;
  ps.push_back(far);
  double d = 0;
  const auto points = chute_velocity_profile(ps, d);
  EXPECT_EQ(d, 0.002);
  ASSERT_EQ(points.size(), 2u);  // the far particle's bin has one particle, under the 3 needed
  EXPECT_EQ(points[0].first, 0.5);
  EXPECT_EQ(points[1].first, 1.0);
  EXPECT_DOUBLE_EQ(points[1].second, 1.5 * 0.002 / 1000);
}

}  // namespace
}  // namespace talus::study
