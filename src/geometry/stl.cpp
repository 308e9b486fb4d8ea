#include "geometry/stl.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
#include <fstream>
#include <iterator>
#include <string_view>

#include "core/error.hpp"
#include "core/input_file.hpp"

namespace talus::geometry {
namespace {

constexpr std::size_t kBinaryHeader = 84;  // 80-byte header + uint32 triangle count
constexpr std::size_t kBinaryFacet = 50;   // normal, 3 vertices (12 float32), uint16 attribute

std::string read_file(const std::string& path) {
  return read_input_file(path, "STL file", kMaxDataInputBytes);
}

bool is_space(char ch) {
  return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r' || ch == '\f' || ch == '\v';
}

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return (x | 0x20) == (y | 0x20);  // ASCII letters only; keywords are letters
         });
}

// Binary files always contain NUL bytes (byte 83 is the high byte of the triangle count for any
// file under 800 MB), text files never do: that, not the leading "solid", tells them apart.
bool looks_ascii(std::string_view data) {
  std::size_t i = 0;
  while (i < data.size() && is_space(data[i])) ++i;
  return iequals(data.substr(i, 5), "solid") && data.find('\0') == std::string_view::npos;
}

// Rejects what would break the wall-contact geometry: NaN/inf and zero-area facets. Zero area is
// relative to the longest edge so the test does not depend on the mesh's units.
void check_triangle(const Triangle& t, const std::string& where) {
  if (!is_finite(t.a) || !is_finite(t.b) || !is_finite(t.c)) {
    throw InputError(fmt::format(
        "{} has a non-finite (NaN or infinite) vertex coordinate (expected finite numbers)", where));
  }
  const Real longest2 = std::max({norm2(t.b - t.a), norm2(t.c - t.b), norm2(t.a - t.c)});
  const Real twice_area = norm(cross(t.b - t.a, t.c - t.a));
  if (!(twice_area > 1e-12 * longest2)) {
    throw InputError(
        fmt::format("{} is degenerate (zero area): vertices ({}, {}, {}), ({}, {}, {}), ({}, {}, "
                    "{}) (expected three "
                    "vertices that span a triangle)",
                    where, t.a.x, t.a.y, t.a.z, t.b.x, t.b.y, t.b.z, t.c.x, t.c.y, t.c.z));
  }
}

class AsciiParser {
 public:
  AsciiParser(std::string_view text, const std::string& path) : text_(text), path_(path) {}

  std::vector<Triangle> parse() {
    std::vector<Triangle> tris;
    expect("solid");
    skip_line();  // optional solid name
    std::size_t facet = 0;
    while (true) {
      const std::string_view tok = next();
      if (iequals(tok, "endsolid")) {
        skip_line();
        const std::string_view after = next();
        if (after.empty()) break;
        if (!iequals(after, "solid")) fail_expected("'solid' or end of file", after);
        skip_line();  // several solids in one file
        continue;
      }
      if (!iequals(tok, "facet")) fail_expected("'facet' or 'endsolid'", tok);
      const std::size_t facet_line = tok_line_;
      ++facet;
      expect("normal");
      for (int i = 0; i < 3; ++i) number();  // ignored: recomputed from the vertices
      expect("outer");
      expect("loop");
      Triangle t;
      for (Vec3* v : {&t.a, &t.b, &t.c}) {
        expect("vertex");
        v->x = number();
        v->y = number();
        v->z = number();
      }
      expect("endloop");
      expect("endfacet");
      check_triangle(t, fmt::format("STL file '{}', line {}: facet {}", path_, facet_line, facet));
      tris.push_back(t);
    }
    return tris;
  }

 private:
  // Next whitespace-separated token (empty at end of input); sets tok_line_.
  std::string_view next() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    tok_line_ = line_;
    if (pos_ == text_.size()) {
      // End of input belongs to the last line, not to the empty one after its newline.
      if (line_ > 1 && text_.back() == '\n') tok_line_ = line_ - 1;
      return {};
    }
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }

  void skip_line() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  }

  void expect(std::string_view keyword) {
    const std::string_view tok = next();
    if (!iequals(tok, keyword)) fail_expected(fmt::format("'{}'", keyword), tok);
  }

  Real number() {
    std::string_view tok = next();
    std::string_view digits = tok;
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);  // from_chars rejects '+'
    Real value = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (tok.empty() || ec != std::errc{} || end != digits.data() + digits.size()) {
      fail_expected("a number", tok);
    }
    return value;
  }

  [[noreturn]] void fail_expected(std::string_view what, std::string_view found) const {
    // At most 40 bytes of what was found, control and non-ASCII bytes as \xNN: a damaged file can
    // hold a token of any length and any bytes.
    std::string shown = "end of file";
    if (!found.empty())
      shown = fmt::format("'{}'{}", input_excerpt(found.substr(0, 40), 40),
                          found.size() > 40 ? fmt::format("... ({} bytes)", found.size()) : "");
    throw InputError(
        fmt::format("STL file '{}', line {}: expected {}, found {}", path_, tok_line_, what, shown));
  }

  std::string_view text_;
  const std::string& path_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;  // (a file may hold more than 2^31 lines)
  std::size_t tok_line_ = 1;
};

std::uint32_t read_u32_le(const char* p) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(p[i]);
  return v;
}

Real read_f32_le(const char* p) { return std::bit_cast<float>(read_u32_le(p)); }

std::vector<Triangle> parse_binary(std::string_view data, const std::string& path) {
  if (data.size() < kBinaryHeader) {
    throw InputError(
        fmt::format("STL file '{}' is neither ASCII (starting with 'solid', no NUL bytes) nor binary "
                    "({} bytes, shorter than the 84-byte binary header)",
                    path, data.size()));
  }
  const std::uint32_t n = read_u32_le(data.data() + 80);
  const std::uint64_t expected = kBinaryHeader + std::uint64_t{kBinaryFacet} * n;
  if (data.size() != expected) {
    throw InputError(fmt::format(
        "STL file '{}': binary header declares {} triangles, which needs {} bytes (84 + 50 * {}), "
        "but the file has {} bytes (truncated, or not an STL file)",
        path, n, expected, n, data.size()));
  }
  std::vector<Triangle> tris(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const char* f = data.data() + kBinaryHeader + std::size_t{kBinaryFacet} * i + 12;  // skip normal
    Triangle& t = tris[i];
    int k = 0;
    for (Vec3* v : {&t.a, &t.b, &t.c}) {
      v->x = read_f32_le(f + 4 * k++);
      v->y = read_f32_le(f + 4 * k++);
      v->z = read_f32_le(f + 4 * k++);
    }
    check_triangle(t, fmt::format("STL file '{}': triangle {} of {}", path, i + 1, n));
  }
  return tris;
}

}  // namespace

std::vector<Triangle> read_stl(const std::string& path) { return parse_stl(read_file(path), path); }

std::vector<Triangle> parse_stl(std::string_view data, const std::string& path) {
  if (data.empty()) throw InputError(fmt::format("STL file '{}' is empty", path));
  std::vector<Triangle> tris = looks_ascii(data) ? AsciiParser(data, path).parse() : parse_binary(data, path);
  if (tris.empty())
    throw InputError(fmt::format("STL file '{}' contains no triangles (expected at least one facet)", path));
  return tris;
}

}  // namespace talus::geometry
