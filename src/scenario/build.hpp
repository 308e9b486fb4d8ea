#pragma once
/// From a validated RunConfig to a ready System: materials and contact laws, walls, particles,
/// the time step (given, or a fraction of the shortest contact time, never above the safe bound).
#include <memory>
#include <string>
#include <vector>

#include "engine/system.hpp"
#include "io/config.hpp"

namespace talus {

/// The quantities `talus check` prints and summary.json records.
struct ContactTimeInfo {
  std::string pair;  // "sand-sand" or "sand-steel (wall)"
  Real duration;     // s, head-on impact at the characteristic velocity
  Real max_overlap;  // m
  Real restitution;  // measured on the estimate (tensile choice included)
};

struct DerivedQuantities {
  std::size_t particles = 0;
  std::size_t fixed_particles = 0;
  Real total_mass = 0;                  // kg
  Real min_radius = 0, max_radius = 0;  // m
  std::vector<ContactTimeInfo> contact_times;
  Real shortest_contact_time = 0;  // s
  Real time_step = 0;              // s
  Real contact_time_over_dt = 0;   // t_c / dt
  Real skin = 0;                   // m
  std::int64_t steps = 0;
  std::size_t walls = 0;
};

struct BuiltSystem {
  std::unique_ptr<System> system;
  DerivedQuantities derived;
};

/// Builds the system (particles inserted, lists not yet built: call setup()). Throws ConfigError.
BuiltSystem build_system(const config::RunConfig& cfg);

/// Walls as configured (materials resolved against `table`).
std::vector<Wall> build_walls(const config::RunConfig& cfg, const ContactTable& table);

}  // namespace talus
