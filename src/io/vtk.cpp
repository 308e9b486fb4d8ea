#include "io/vtk.hpp"

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <string_view>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/markup.hpp"

namespace talus::io {

namespace {

constexpr std::string_view byte_order() {
  return std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian";
}

void append_base64(std::string& out, const unsigned char* data, std::size_t n) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  out.reserve(out.size() + (n + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= n; i += 3) {
    const std::uint32_t v =
        (std::uint32_t{data[i]} << 16) | (std::uint32_t{data[i + 1]} << 8) | std::uint32_t{data[i + 2]};
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < n) {
    std::uint32_t v = std::uint32_t{data[i]} << 16;
    if (i + 1 < n) v |= std::uint32_t{data[i + 1]} << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < n ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
}

template <typename T>
constexpr std::string_view vtk_type_name();
template <>
constexpr std::string_view vtk_type_name<double>() {
  return "Float64";
}
template <>
constexpr std::string_view vtk_type_name<std::int64_t>() {
  return "Int64";
}
template <>
constexpr std::string_view vtk_type_name<std::int32_t>() {
  return "Int32";
}

/// One <DataArray format="binary">: base64(UInt64 byte count) followed by base64(raw values),
/// the two encoded separately as VTK's own writer and reader do for uncompressed data.
template <typename T>
void data_array(std::string& out, std::string_view indent, std::string_view name, int components,
                const std::vector<T>& values) {
  fmt::format_to(std::back_inserter(out),
                 "{}<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"binary\">\n"
                 "{}  ",
                 indent, vtk_type_name<T>(), name, components, indent);
  const std::uint64_t nbytes = values.size() * sizeof(T);
  unsigned char header[sizeof nbytes];
  std::memcpy(header, &nbytes, sizeof nbytes);
  append_base64(out, header, sizeof header);
  append_base64(out, reinterpret_cast<const unsigned char*>(values.data()), nbytes);
  fmt::format_to(std::back_inserter(out), "\n{}</DataArray>\n", indent);
}

std::vector<double> flatten(std::span<const Vec3> v) {
  std::vector<double> out;
  out.reserve(v.size() * 3);
  for (const Vec3& a : v) {
    out.push_back(a.x);
    out.push_back(a.y);
    out.push_back(a.z);
  }
  return out;
}

void begin_polydata(std::string& out) {
  fmt::format_to(std::back_inserter(out),
                 "<?xml version=\"1.0\"?>\n"
                 "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"{}\" "
                 "header_type=\"UInt64\">\n"
                 "  <PolyData>\n",
                 byte_order());
}

void end_polydata(std::string& out) { out += "    </Piece>\n  </PolyData>\n</VTKFile>\n"; }

}  // namespace

void write_particles_vtp(const std::filesystem::path& path, const ParticleStore& ps) {
  // In id order: the file does not depend on where the particles are stored.
  const std::vector<std::uint32_t> order = ps.by_id();
  const std::size_t n = order.size();
  std::vector<std::int64_t> ids(n), connectivity(n), offsets(n);
  std::vector<double> speed(n), radius(n);
  std::vector<Vec3> x(n), v(n), omega(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t i = order[k];
    ids[k] = ps.id[i].value;
    connectivity[k] = static_cast<std::int64_t>(k);
    offsets[k] = static_cast<std::int64_t>(k + 1);
    speed[k] = norm(ps.v[i]);
    radius[k] = ps.radius[i];
    x[k] = ps.x[i];
    v[k] = ps.v[i];
    omega[k] = ps.omega[i];
  }

  std::string out;
  out.reserve(1024 + n * 200);
  begin_polydata(out);
  fmt::format_to(std::back_inserter(out),
                 "    <Piece NumberOfPoints=\"{0}\" NumberOfVerts=\"{0}\" NumberOfLines=\"0\" "
                 "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
                 n);
  constexpr std::string_view in = "        ";
  out += "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  data_array(out, in, "id", 1, ids);
  data_array(out, in, "radius", 1, radius);
  data_array(out, in, "velocity", 3, flatten(v));
  data_array(out, in, "speed", 1, speed);
  data_array(out, in, "angular_velocity", 3, flatten(omega));
  out += "      </PointData>\n      <Points>\n";
  data_array(out, in, "Points", 3, flatten(x));
  out += "      </Points>\n      <Verts>\n";
  data_array(out, in, "connectivity", 1, connectivity);
  data_array(out, in, "offsets", 1, offsets);
  out += "      </Verts>\n";
  end_polydata(out);
  write_file_atomic(path, out);
}

void write_walls_vtp(const std::filesystem::path& path, std::span<const WallPolygon> polys) {
  std::vector<Vec3> points;
  std::vector<std::int64_t> connectivity, offsets;
  std::vector<std::int32_t> wall_index;
  for (std::size_t k = 0; k < polys.size(); ++k) {
    const WallPolygon& p = polys[k];
    if (p.vertices.size() < 3) {
      throw Error(fmt::format("wall polygon {} '{}' has {} vertices (a polygon needs at least 3)", k, p.name,
                              p.vertices.size()));
    }
    for (const Vec3& v : p.vertices) {
      connectivity.push_back(static_cast<std::int64_t>(points.size()));
      points.push_back(v);
    }
    offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
    wall_index.push_back(static_cast<std::int32_t>(k));
  }

  std::string out;
  begin_polydata(out);
  fmt::format_to(std::back_inserter(out),
                 "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" "
                 "NumberOfStrips=\"0\" NumberOfPolys=\"{}\">\n",
                 points.size(), polys.size());
  constexpr std::string_view in = "        ";
  out += "      <CellData Scalars=\"wall_index\">\n";
  data_array(out, in, "wall_index", 1, wall_index);
  out += "      </CellData>\n      <Points>\n";
  data_array(out, in, "Points", 3, flatten(points));
  out += "      </Points>\n      <Polys>\n";
  data_array(out, in, "connectivity", 1, connectivity);
  data_array(out, in, "offsets", 1, offsets);
  out += "      </Polys>\n";
  end_polydata(out);
  write_file_atomic(path, out);
}

PvdSeries::PvdSeries(std::filesystem::path pvd_path) : path_(std::move(pvd_path)) { write(); }

PvdSeries::PvdSeries(std::filesystem::path pvd_path, std::vector<std::pair<double, std::string>> entries)
    : path_(std::move(pvd_path)), entries_(std::move(entries)) {
  write();
}

void PvdSeries::add(double time, const std::string& relative_file) {
  if (!std::isfinite(time)) {
    throw Error(fmt::format("PVD '{}': time {} for '{}' is not finite", path_.string(), time, relative_file));
  }
  entries_.emplace_back(time, relative_file);
  write();
}

void PvdSeries::write() const {
  std::string out;
  fmt::format_to(std::back_inserter(out),
                 "<?xml version=\"1.0\"?>\n"
                 "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"{}\">\n"
                 "  <Collection>\n",
                 byte_order());
  for (const auto& [t, file] : entries_) {
    fmt::format_to(std::back_inserter(out),
                   "    <DataSet timestep=\"{:.17g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t,
                   xml_escape(file));
  }
  out += "  </Collection>\n</VTKFile>\n";
  write_file_atomic(path_, out);
}

}  // namespace talus::io
