#pragma once
/// The particle file format: one particle per line, SI units, the header
///   id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s[,wx_rad_s,wy_rad_s,wz_rad_s]
/// (angular velocity columns optional on read, always written).
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/particle_store.hpp"
#include "core/types.hpp"
#include "core/vec3.hpp"

namespace talus::io {

/// One particle as stored in a particle CSV.
struct CsvParticle {
  ParticleId id;
  Vec3 position;          // m
  Vec3 velocity;          // m/s
  Vec3 angular_velocity;  // rad/s (zero when the file has no angular velocity columns)
  Real radius = 0;        // m
};

/// The eight required columns, joined by commas.
inline constexpr std::string_view kParticleCsvHeader = "id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s";
/// The optional angular velocity columns that may follow them.
inline constexpr std::string_view kParticleCsvAngularColumns = "wx_rad_s,wy_rad_s,wz_rad_s";

/// The largest id a particle file may give: kMaxParticleId (core/particle_store.hpp says why).
inline constexpr std::uint32_t kMaxCsvParticleId = kMaxParticleId;

/// Reads a particle CSV, in file order. Empty lines are skipped; CRLF line ends are accepted.
/// Throws talus::InputError naming the file (and the line, column and text where one is at fault)
/// for: a missing file, a wrong header, a wrong column count, an unparsable number, a non-finite
/// value, radius <= 0, an id above kMaxCsvParticleId, or a duplicate id.
std::vector<CsvParticle> read_particles_csv(const std::filesystem::path& path);
/// The same from the file's bytes; `file` names it in messages.
std::vector<CsvParticle> parse_particles_csv(std::string_view content, const std::string& file);

/// Writes the owned particles of `ps` in id order (ghosts are not written), with angular velocity columns,
/// every number as %.17g so reading it back is exact. Atomic (write_file_atomic).
void write_particles_csv(const std::filesystem::path& path, const ParticleStore& ps);

}  // namespace talus::io
