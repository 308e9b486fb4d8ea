#include "io/particle_csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <string>
#include <unordered_map>

#include "core/input_file.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_reader.hpp"

namespace talus::io {

namespace {

constexpr std::array<std::string_view, 11> kColumns = {
    "id", "x_m", "y_m", "z_m", "radius_m", "vx_m_s", "vy_m_s", "vz_m_s", "wx_rad_s", "wy_rad_s", "wz_rad_s"};

/// Text of the file as shown in a message (input_excerpt): at most 60 bytes.
std::string shown(std::string_view text) { return input_excerpt(text, 60); }

}  // namespace

std::vector<CsvParticle> read_particles_csv(const std::filesystem::path& path) {
  const std::string content = read_input_file(path, "particle file", kMaxDataInputBytes);
  return parse_particles_csv(content, path.string());
}

std::vector<CsvParticle> parse_particles_csv(std::string_view content, const std::string& file) {
  std::vector<CsvParticle> out;
  std::unordered_map<std::uint32_t, std::size_t> first_line;  // id -> line it first appeared on
  CsvReader in(content, fmt::format("particle CSV '{}'", file));

  const std::string with_w = fmt::format("{},{}", kParticleCsvHeader, kParticleCsvAngularColumns);
  std::size_t ncols = 0;
  if (in.header() == kParticleCsvHeader) {
    ncols = 8;
  } else if (in.header() == with_w) {
    ncols = 11;
  } else {
    in.fail(fmt::format("wrong header: expected '{}' (optionally followed by ',{}'), found '{}'{}",
                        kParticleCsvHeader, kParticleCsvAngularColumns, shown(in.header()),
                        in.empty() ? " (empty file)" : ""));
  }
  while (in.next_line()) {
    const std::string_view line = in.line();
    const std::vector<std::string_view> cells = split_csv_line(line, ncols + 1);
    if (cells.size() != ncols)
      in.fail(fmt::format("expected {} columns, found {} (the header's: {})", ncols,
                          std::count(line.begin(), line.end(), ',') + 1,
                          ncols == 8 ? std::string(kParticleCsvHeader) : with_w));
    std::array<double, 11> val{};
    CsvParticle p;
    for (std::size_t c = 0; c < ncols; ++c) {
      const std::string_view text = trim_cell(cells[c]);
      if (c == 0) {
        if (!parse_cell(text, p.id.value) || p.id.value > kMaxCsvParticleId)
          in.refuse(fmt::format("column 'id': '{}' is not a particle id", shown(text)),
                    fmt::format("a whole number from 0 to {}", kMaxCsvParticleId));
        continue;
      }
      if (!parse_cell(text, val[c]))
        in.refuse(fmt::format("column '{}': cannot parse '{}' as a number", kColumns[c], shown(text)),
                  "a decimal number such as 0.25 or -1e-3");
      if (!std::isfinite(val[c]))
        in.refuse(fmt::format("column '{}': value '{}' is not finite", kColumns[c], shown(text)),
                  "a finite number");
    }
    p.position = {val[1], val[2], val[3]};
    p.radius = val[4];
    p.velocity = {val[5], val[6], val[7]};
    p.angular_velocity = {val[8], val[9], val[10]};
    if (!(p.radius > 0))
      in.fail(fmt::format("column 'radius_m': radius must be > 0, found {} (id {})",
                          shown(trim_cell(cells[4])), p.id.value));
    const auto [it, inserted] = first_line.emplace(p.id.value, in.line_number());
    if (!inserted)
      in.fail(fmt::format("column 'id': duplicate id {} (first on line {}; expected each id once)",
                          p.id.value, it->second));
    out.push_back(p);
  }
  return out;
}

void write_particles_csv(const std::filesystem::path& path, const ParticleStore& ps) {
  std::string text;
  const std::size_t n = ps.n_owned();
  text.reserve(64 + n * 11 * 24);
  fmt::format_to(std::back_inserter(text), "{},{}\n", kParticleCsvHeader, kParticleCsvAngularColumns);
  for (const std::uint32_t i : ps.by_id()) {  // the file does not depend on the storage order
    const Vec3& x = ps.x[i];
    const Vec3& v = ps.v[i];
    const Vec3& w = ps.omega[i];
    fmt::format_to(std::back_inserter(text),
                   "{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n",
                   ps.id[i].value, x.x, x.y, x.z, ps.radius[i], v.x, v.y, v.z, w.x, w.y, w.z);
  }
  write_file_atomic(path, text);
}

}  // namespace talus::io
