// STL reading: the same unit cube as ASCII and as binary (header starting with "solid"), binary
// round trips, and every rejected input with the message it must give.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "geometry/stl.hpp"
#include "support/refusal.hpp"

namespace talus::geometry {
namespace {

namespace fs = std::filesystem;

std::string data_path(const std::string& name) {
  return std::string(TALUS_SOURCE_DIR) + "/tests/geometry/data/" + name;
}

// A scratch directory per test, removed afterwards.
class StlFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("talus_stl_") + info->name() + "_" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& bytes) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }

  fs::path dir_;
};

void put_u32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void put_f32(std::string& s, float f) { put_u32(s, std::bit_cast<std::uint32_t>(f)); }

// Binary STL bytes: 80-byte header, count, then per facet a zero normal, 9 floats, attribute 0.
std::string binary_stl(const std::string& header, const std::vector<std::array<float, 9>>& facets,
                       std::uint32_t declared) {
  std::string s = header;
  s.resize(80, ' ');
  put_u32(s, declared);
  for (const auto& f : facets) {
    for (int i = 0; i < 3; ++i) put_f32(s, 0.0f);
    for (float x : f) put_f32(s, x);
    s.push_back('\0');
    s.push_back('\0');
  }
  return s;
}

std::string ascii_facet(const std::string& v0, const std::string& v1, const std::string& v2) {
  return "facet normal 0 0 1\n outer loop\n  vertex " + v0 + "\n  vertex " + v1 + "\n  vertex " + v2 +
         "\n endloop\nendfacet\n";
}

// Expects read_stl(path) to throw talus::Error whose message contains every one of `parts`.
void expect_error(const std::string& path, std::initializer_list<std::string_view> parts) {
  talus::test_support::expect_refused<Error>([&] { read_stl(path); }, parts, "no error for " + path);
}

bool same(const Triangle& s, const Triangle& t) { return s.a == t.a && s.b == t.b && s.c == t.c; }

TEST(Stl, AsciiCube) {
  const std::vector<Triangle> tris = read_stl(data_path("cube_ascii.stl"));
  ASSERT_EQ(tris.size(), 12u);
  // First facet exactly as written, every vertex a cube corner, total area 6, enclosed volume 1
  // (divergence theorem over outward facets: V = sum a . (b x c) / 6).
  EXPECT_TRUE(same(tris[0], {{0, 0, 0}, {0, 1, 0}, {1, 1, 0}}));
  Real area = 0, volume = 0;
  for (const Triangle& t : tris) {
    for (const Vec3& v : {t.a, t.b, t.c}) {
      for (int k = 0; k < 3; ++k) EXPECT_TRUE(v[k] == 0 || v[k] == 1);
    }
    area += 0.5 * norm(cross(t.b - t.a, t.c - t.a));
    volume += dot(t.a, cross(t.b, t.c)) / 6;
  }
  EXPECT_DOUBLE_EQ(area, 6);
  EXPECT_DOUBLE_EQ(volume, 1);
}

TEST(Stl, BinaryCubeWithSolidHeaderMatchesAscii) {
  const std::string bin_path = data_path("cube_binary_solid_header.stl");
  {
    std::ifstream in(bin_path, std::ios::binary);
    std::string head(5, ' ');
    in.read(head.data(), 5);
    ASSERT_EQ(head, "solid");  // the trap this file exists for
  }
  const std::vector<Triangle> bin = read_stl(bin_path);
  const std::vector<Triangle> ascii = read_stl(data_path("cube_ascii.stl"));
  ASSERT_EQ(bin.size(), ascii.size());
  for (std::size_t i = 0; i < bin.size(); ++i) EXPECT_TRUE(same(bin[i], ascii[i])) << i;
}

TEST_F(StlFiles, BinaryRoundTripIsExactInFloat) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> coord(-100, 100);
  std::vector<std::array<float, 9>> facets(40);
  for (auto& f : facets) {
    for (float& x : f) x = coord(rng);
  }
  const std::vector<Triangle> tris =
      read_stl(write("random.stl", binary_stl("solid but binary", facets, 40)));
  ASSERT_EQ(tris.size(), 40u);
  for (std::size_t i = 0; i < 40; ++i) {
    const auto& f = facets[i];
    EXPECT_TRUE(same(tris[i], {{f[0], f[1], f[2]}, {f[3], f[4], f[5]}, {f[6], f[7], f[8]}}));
  }
}

TEST_F(StlFiles, AsciiVariantsAccepted) {
  // Upper-case keywords, signed exponents, '+' signs, CRLF line ends, no solid name, two solids.
  const std::string text =
      "  SOLID\r\n"
      "FACET NORMAL 0 0 1\r\n OUTER LOOP\r\n VERTEX +0 0 0\r\n VERTEX 1.5E+00 0 0\r\n"
      " VERTEX 0 2e-1 -0.0\r\n ENDLOOP\r\nENDFACET\r\nENDSOLID\r\n"
      "solid second\n" +
      ascii_facet("0 0 1", "1 0 1", "0 1 1") + "endsolid second\n";
  const std::vector<Triangle> tris = read_stl(write("variants.stl", text));
  ASSERT_EQ(tris.size(), 2u);
  EXPECT_TRUE(same(tris[0], {{0, 0, 0}, {1.5, 0, 0}, {0, 0.2, 0}}));
  EXPECT_TRUE(same(tris[1], {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}));
}

TEST_F(StlFiles, MissingFile) { expect_error((dir_ / "nope.stl").string(), {"nope.stl", "cannot open"}); }

TEST_F(StlFiles, EmptyFile) { expect_error(write("empty.stl", ""), {"empty.stl", "empty"}); }

TEST_F(StlFiles, DirectoryIsUnreadable) {
  try {
    read_stl(dir_.string());
    ADD_FAILURE() << "no error for a directory";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir_.string()), std::string::npos) << e.what();
  }
}

TEST_F(StlFiles, TruncatedBinary) {
  std::string bytes = binary_stl("solid cube", {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 0, 1, 1, 0, 1, 0, 1, 1}}, 2);
  bytes.resize(bytes.size() - 7);
  expect_error(write("truncated.stl", bytes),
               {"truncated.stl", "declares 2 triangles", "184 bytes", "177 bytes"});
}

TEST_F(StlFiles, BinaryCountTooLarge) {
  const std::string bytes = binary_stl("model", {{0, 0, 0, 1, 0, 0, 0, 1, 0}}, 1000);
  expect_error(write("count.stl", bytes), {"count.stl", "declares 1000 triangles", "50084 bytes"});
}

TEST_F(StlFiles, TooShortForEither) {
  expect_error(write("short.bin", std::string("\x01\x02\x00\x04", 4)),
               {"short.bin", "neither ASCII", "4 bytes"});
}

TEST_F(StlFiles, NoTriangles) {
  expect_error(write("none_ascii.stl", "solid nothing\nendsolid nothing\n"),
               {"none_ascii.stl", "no triangles"});
  expect_error(write("none_bin.stl", binary_stl("empty", {}, 0)), {"none_bin.stl", "no triangles"});
}

TEST_F(StlFiles, BadAsciiKeywordNamesTheLine) {
  const std::string text = "solid s\n" + ascii_facet("0 0 0", "1 0 0", "0 1 0") +
                           "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertx 1 0 0\n";
  expect_error(write("keyword.stl", text), {"keyword.stl", "line 12", "expected 'vertex'", "found 'vertx'"});
}

TEST_F(StlFiles, BadAsciiNumberNamesTheLine) {
  const std::string text = "solid s\n" + ascii_facet("0 0 0", "1 0 0", "0 1.0.3 0");
  expect_error(write("number.stl", text), {"number.stl", "line 6", "a number", "'1.0.3'"});
  const std::string short_vertex = "solid s\n" + ascii_facet("0 0 0", "1 0", "0 1 0");
  expect_error(write("short_vertex.stl", short_vertex), {"line 6", "expected a number", "found 'vertex'"});
}

TEST_F(StlFiles, AsciiUnexpectedEndOfFile) {
  expect_error(write("eof.stl", "solid s\n" + ascii_facet("0 0 0", "1 0 0", "0 1 0")),
               {"eof.stl", "line 8", "expected 'facet' or 'endsolid', found end of file"});
  expect_error(write("eof2.stl", "solid s\nfacet normal 0 0 1\n outer loop\n"),
               {"eof2.stl", "line 3", "expected 'vertex', found end of file"});
}

TEST_F(StlFiles, ZeroAreaTriangleAscii) {
  const std::string text = "solid s\n" + ascii_facet("0 0 0", "1 0 0", "0 1 0") +
                           ascii_facet("0 0 0", "1 1 1", "2 2 2") + "endsolid s\n";
  expect_error(write("flat.stl", text), {"flat.stl", "line 9", "facet 2", "zero area"});
  // Collinear up to rounding: the cross product is ~1e-17, not 0, and is still rejected.
  const std::string rounded = "solid s\n" + ascii_facet("0 0 0", "0.1 0.2 0.3", "0.3 0.6 0.9");
  expect_error(write("rounded.stl", rounded), {"rounded.stl", "line 2", "zero area"});
  // A thin but genuine sliver (relative thickness 1e-6) is kept.
  const std::string sliver = "solid s\n" + ascii_facet("0 0 0", "1 0 0", "0.5 1e-6 0") + "endsolid s\n";
  EXPECT_EQ(read_stl(write("sliver.stl", sliver)).size(), 1u);
}

TEST_F(StlFiles, ZeroAreaTriangleBinary) {
  // Repeated vertex.
  const std::string bytes = binary_stl("x", {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 0, 0, 1, 0, 0, 1, 0, 0}}, 2);
  expect_error(write("flat.bin", bytes), {"flat.bin", "triangle 2 of 2", "zero area"});
}

TEST_F(StlFiles, NanCoordinates) {
  const std::string text = "solid s\n" + ascii_facet("0 0 0", "1 nan 0", "0 1 0") + "endsolid\n";
  expect_error(write("nan.stl", text), {"nan.stl", "line 2", "facet 1", "non-finite"});
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::string bytes = binary_stl("x", {{0, 0, 0, 1, 0, 0, 0, 1, nan}}, 1);
  expect_error(write("nan.bin", bytes), {"nan.bin", "triangle 1 of 1", "non-finite"});
}

// Every refusal is bad input (talus::InputError: exit code 2 from the CLI), not another error, and
// says what was expected. (They were talus::Error: exit code 1, "error: ...".)
TEST_F(StlFiles, EveryRefusalIsInputErrorSayingWhatWasExpected) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases{
      {"solid s\n" + ascii_facet("0 0 0", "1 nan 0", "0 1 0") + "endsolid\n", {"line 2", "expected finite"}},
      {binary_stl("x", {{0, 0, 0, 1, 0, 0, 0, 1, nan}}, 1), {"triangle 1 of 1", "expected finite"}},
      // A binary header claiming 2^32 - 1 triangles: refused by its size before anything is
      // allocated for them.
      {binary_stl("x", {{0, 0, 0, 1, 0, 0, 0, 1, 0}}, 0xFFFFFFFFu),
       {"declares 4294967295 triangles", "214748364834 bytes", "134 bytes"}},
      {std::string("\x7f\x45\x4c\x46 garbage", 12), {"neither ASCII", "12 bytes"}},
      {"solid s\n" + ascii_facet("0 0 0", "1 0 0", "0 1 0").substr(0, 31),
       {"expected 'vertex'", "end of file"}},
      {"solid s\n" + ascii_facet("0 0 0", "1 1 1", "2 2 2"), {"zero area", "expected three vertices"}},
      {"solid s\nendsolid s\n", {"no triangles", "expected at least one facet"}},
  };
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const std::string path = write("bad" + std::to_string(k) + ".stl", cases[k].first);
    try {
      read_stl(path);
      ADD_FAILURE() << "no error for case " << k;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      for (const std::string& part : cases[k].second)
        EXPECT_NE(msg.find(part), std::string::npos) << "case " << k << ": '" << part << "' not in: " << msg;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "case " << k << ": not an InputError: " << e.what();
    }
  }
}

// The bytes of a damaged file are shown in a message as at most 40 printable characters, so
// that a huge or binary token can neither flood nor garble the terminal.
TEST(Stl, AMessageShowsAtMostAShortPrintableToken) {
  const std::string junk =
      "solid s\nfacet normal 0 0 1\n outer loop\n vertex 0 0 \x1b[31m" + std::string(5000, 'x');
  const std::string msg =
      talus::test_support::refusal_of<InputError>([&] { parse_stl(junk, "junk.stl"); }, "accepted");
  talus::test_support::expect_names(
      msg, {"junk.stl', line 4: expected a number, found '\\x1B[31mxxx", "... (5005 bytes)"});
  EXPECT_LT(msg.size(), 200u) << msg;
}

// parse_stl reads bytes as read_stl reads a file (what the fuzz target calls).
TEST(Stl, ParsesBytesAsTheFileReaderDoes) {
  const std::string path = data_path("cube_ascii.stl");
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto from_bytes = parse_stl(bytes, path);
  const auto from_file = read_stl(path);
  ASSERT_EQ(from_bytes.size(), from_file.size());
  for (std::size_t k = 0; k < from_file.size(); ++k) EXPECT_TRUE(same(from_bytes[k], from_file[k]));
}

}  // namespace
}  // namespace talus::geometry
