#pragma once
/// VTK XML output for ParaView: particles and walls as PolyData (.vtp, data inline as base64
/// "binary" with UInt64 headers, so files stay valid XML and about 3/4 of ASCII's size), and a
/// .pvd collection that lists the time series. Every file is written atomically.
#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/particle_store.hpp"
#include "core/vec3.hpp"

namespace talus::io {

/// Writes the owned particles of `ps` in id order (ghosts are not written): Points = positions (m); one Verts
/// cell per particle so ParaView shows them; PointData id (Int64), radius (m), velocity (m/s, 3
/// components), speed (m/s), angular_velocity (rad/s, 3 components), all Float64 but id.
void write_particles_vtp(const std::filesystem::path& path, const ParticleStore& ps);

/// One planar polygon of a wall (triangle, rectangle, ...), vertices in order around it, m.
struct WallPolygon {
  std::string name;
  std::vector<Vec3> vertices;
};

/// Writes one Polys cell per polygon with CellData "wall_index" (Int32: the polygon's index in
/// `polys`). Throws talus::Error when a polygon has fewer than 3 vertices.
void write_walls_vtp(const std::filesystem::path& path, std::span<const WallPolygon> polys);

/// A .pvd collection of (time, file) entries for ParaView. The file is rewritten atomically at
/// construction (empty) and after each add, so it is valid whenever the run stops.
class PvdSeries {
 public:
  explicit PvdSeries(std::filesystem::path pvd_path);
  /// Continues a series with the entries it had (resume), rewriting the file with them.
  PvdSeries(std::filesystem::path pvd_path, std::vector<std::pair<double, std::string>> entries);
  /// Appends an entry: `relative_file` is relative to the .pvd's directory, `time` in s (finite).
  void add(double time, const std::string& relative_file);

  const std::filesystem::path& path() const { return path_; }
  const std::vector<std::pair<double, std::string>>& entries() const { return entries_; }

 private:
  void write() const;
  std::filesystem::path path_;
  std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace talus::io
