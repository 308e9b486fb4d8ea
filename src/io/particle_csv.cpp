#include "io/particle_csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <iterator>
#include <string>
#include <unordered_map>

#include "core/error.hpp"
#include "core/input_file.hpp"
#include "io/atomic_file.hpp"

namespace talus::io {

namespace {

constexpr std::array<std::string_view, 11> kColumns = {"id",       "x_m",      "y_m",     "z_m",
                                                       "radius_m", "vx_m_s",   "vy_m_s",  "vz_m_s",
                                                       "wx_rad_s", "wy_rad_s", "wz_rad_s"};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

/// Splits on commas (the format has no quoted cells) into at most `max_cells` cells: a line with
/// more is refused by its comma count alone, without a vector as long as a damaged line.
std::vector<std::string_view> split(std::string_view line, std::size_t max_cells) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos || cells.size() + 1 == max_cells) {
      cells.push_back(line.substr(start));
      return cells;
    }
    cells.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

/// Text of the file as shown in a message (input_excerpt): at most 60 bytes.
std::string shown(std::string_view text) { return input_excerpt(text, 60); }

/// Parses exactly the whole of `text` into `out`; false when anything is left over.
template <typename T>
bool parse_whole(std::string_view text, T& out) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end;
}

}  // namespace

std::vector<CsvParticle> read_particles_csv(const std::filesystem::path& path) {
  const std::string content = read_input_file(path, "particle file", kMaxDataInputBytes);
  return parse_particles_csv(content, path.string());
}

std::vector<CsvParticle> parse_particles_csv(std::string_view content, const std::string& file) {
  std::vector<CsvParticle> out;
  std::unordered_map<std::uint32_t, std::size_t> first_line;  // id -> line it first appeared on

  std::size_t ncols = 0;  // 0 until the header has been read
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos < content.size() || (ncols == 0 && line_no == 0)) {
    std::size_t eol = content.find('\n', pos);
    if (eol == std::string::npos) eol = content.size();
    std::string_view line(content.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line_no == 1 && line.starts_with("\xEF\xBB\xBF")) line.remove_prefix(3);  // UTF-8 BOM

    if (ncols == 0) {
      const std::string with_w =
          std::string(kParticleCsvHeader) + "," + std::string(kParticleCsvAngularColumns);
      if (line == kParticleCsvHeader) {
        ncols = 8;
      } else if (line == with_w) {
        ncols = 11;
      } else {
        throw InputError(
            fmt::format("particle CSV '{}': line 1: wrong header: expected '{}' (optionally "
                        "followed by ',{}'), "
                        "found '{}'{}",
                        file, kParticleCsvHeader, kParticleCsvAngularColumns, shown(line),
                        content.empty() ? " (empty file)" : ""));
      }
      continue;
    }
    if (trim(line).empty()) continue;

    const std::vector<std::string_view> cells = split(line, ncols + 1);
    if (cells.size() != ncols) {
      throw InputError(fmt::format(
          "particle CSV '{}': line {}: expected {} columns, found {} (the header's: {})", file,
          line_no, ncols, std::count(line.begin(), line.end(), ',') + 1,
          ncols == 8 ? std::string(kParticleCsvHeader)
                     : fmt::format("{},{}", kParticleCsvHeader, kParticleCsvAngularColumns)));
    }
    std::array<double, 11> val{};
    CsvParticle p;
    for (std::size_t c = 0; c < ncols; ++c) {
      const std::string_view text = trim(cells[c]);
      if (c == 0) {
        if (!parse_whole(text, p.id.value) || p.id.value > kMaxCsvParticleId) {
          throw InputError(
              fmt::format("particle CSV '{}': line {}: column 'id': '{}' is not a particle id "
                          "(expected a whole "
                          "number from 0 to {})",
                          file, line_no, shown(text), kMaxCsvParticleId));
        }
        continue;
      }
      if (!parse_whole(text, val[c])) {
        throw InputError(
            fmt::format("particle CSV '{}': line {}: column '{}': cannot parse '{}' as a number "
                        "(expected a decimal number such as 0.25 or -1e-3)",
                        file, line_no, kColumns[c], shown(text)));
      }
      if (!std::isfinite(val[c])) {
        throw InputError(
            fmt::format("particle CSV '{}': line {}: column '{}': value '{}' is not finite "
                        "(expected a finite number)",
                        file, line_no, kColumns[c], shown(text)));
      }
    }
    p.position = {val[1], val[2], val[3]};
    p.radius = val[4];
    p.velocity = {val[5], val[6], val[7]};
    p.angular_velocity = {val[8], val[9], val[10]};
    if (!(p.radius > 0)) {
      throw InputError(fmt::format(
          "particle CSV '{}': line {}: column 'radius_m': radius must be > 0, found {} (id {})",
          file, line_no, shown(trim(cells[4])), p.id.value));
    }
    const auto [it, inserted] = first_line.emplace(p.id.value, line_no);
    if (!inserted) {
      throw InputError(
          fmt::format("particle CSV '{}': line {}: column 'id': duplicate id {} (first on line {}; "
                      "expected each id once)",
                      file, line_no, p.id.value, it->second));
    }
    out.push_back(p);
  }
  return out;
}

void write_particles_csv(const std::filesystem::path& path, const ParticleStore& ps) {
  std::string text;
  const std::size_t n = ps.n_owned();
  text.reserve(64 + n * 11 * 24);
  fmt::format_to(std::back_inserter(text), "{},{}\n", kParticleCsvHeader,
                 kParticleCsvAngularColumns);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = ps.x[i];
    const Vec3& v = ps.v[i];
    const Vec3& w = ps.omega[i];
    fmt::format_to(
        std::back_inserter(text),
        "{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n",
        ps.id[i].value, x.x, x.y, x.z, ps.radius[i], v.x, v.y, v.z, w.x, w.y, w.z);
  }
  write_file_atomic(path, text);
}

}  // namespace talus::io
