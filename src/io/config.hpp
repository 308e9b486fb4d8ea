#pragma once
/// Typed run configuration. TOML is parsed and validated only in src/io (config.cpp); every other
/// layer sees these structs. Units are SI and named beside each field; config keys use the same
/// words as the fields (see docs/config.md).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.hpp"
#include "core/vec3.hpp"

namespace talus::config {

struct Simulation {
  std::optional<Real> time_step;         // s; when absent: time_step_fraction * shortest contact time
  Real time_step_fraction = 0.02;        // of the shortest contact time (0 < f <= max_time_step_fraction)
  Real max_time_step_fraction = 0.1;     // the safe bound: dt above this fraction of t_c is refused
  std::optional<Real> duration;          // s; exactly one of duration / steps
  std::optional<std::int64_t> steps;
  std::uint64_t seed = 12345;            // seeds every random draw of the run
  Real max_velocity = 100.0;             // m/s; any particle faster stops the run (runaway)
  Real characteristic_velocity = 1.0;    // m/s; impact speed for Hertz contact-time estimates and
                                         // for Hooke stiffness derived from elastic moduli
  std::int64_t warmup_steps = 0;         // steps excluded from particle_steps_per_s (benchmarks)

  bool operator==(const Simulation&) const = default;
};

struct Domain {
  Vec3 lo;                                  // m
  Vec3 hi;                                  // m
  std::array<bool, 3> periodic{false, false, false};
  // Along non-periodic axes a particle whose centre leaves [lo, hi] is removed and counted.

  bool operator==(const Domain&) const = default;
};

struct GravityChange {
  Real time = 0;            // s, when the change starts
  Vec3 vector;              // m/s^2, the new gravity
  Real ramp_duration = 0;   // s; 0 = instantaneous, else the direction turns (and the magnitude
                            // changes) linearly over this time

  bool operator==(const GravityChange&) const = default;
};

struct Gravity {
  Vec3 vector{0, 0, -9.81};  // m/s^2
  std::vector<GravityChange> changes;  // sorted by time, non-overlapping ramps

  bool operator==(const Gravity&) const = default;
};

struct Material {
  std::string name;
  Real density = 0;                       // kg/m^3 (> 0 for particle materials; walls may omit)
  std::optional<Real> youngs_modulus;     // Pa
  std::optional<Real> poisson_ratio;      // -1 < nu < 0.5

  bool operator==(const Material&) const = default;
};

enum class NormalModel { hooke, hertz };
enum class TangentialFrame { project, rotate };
enum class RollingModel { none, cdt, epsd };
enum class RollingLever { effective_radius, particle_radius };

/// Contact parameters for one unordered pair of materials (particle-particle or particle-wall).
struct ContactPair {
  std::string material_a;
  std::string material_b;
  NormalModel normal = NormalModel::hooke;
  // Stiffness. Hooke: normal_stiffness in N/m, or, when absent, the Hertz-equivalent stiffness at
  // characteristic_velocity from the materials' elastic moduli (LIGGGHTS `hooke`).
  // Hertz: from the elastic moduli, or, when normal_stiffness is given, k_n = normal_stiffness *
  // sqrt(R* delta) (LIGGGHTS `hertz/stiffness`).
  std::optional<Real> normal_stiffness;       // N/m
  std::optional<Real> tangential_stiffness;   // N/m; default: equal to normal_stiffness (Hooke),
                                              // 8 G* sqrt(R* delta) (Hertz from moduli)
  Real restitution = 0.5;                     // 0 < e <= 1
  Real friction = 0.5;                        // Coulomb mu >= 0
  bool tangential_damping = true;             // gamma_t = gamma_n (LIGGGHTS default on)
  bool tensile_damping = true;                // true: F_n may pull at contact end (LIGGGHTS
                                              // limitForce off); false: F_n clamped at >= 0
  TangentialFrame tangential_frame = TangentialFrame::project;
  RollingModel rolling = RollingModel::none;
  Real rolling_friction = 0;                  // mu_r >= 0
  Real rolling_damping = 0;                   // EPSD viscous ratio eta_r >= 0
  RollingLever rolling_lever = RollingLever::effective_radius;

  bool operator==(const ContactPair&) const = default;
};

enum class InsertKind { random, lattice, file };

struct Insert {
  std::string name;                       // for messages and outputs
  InsertKind kind = InsertKind::random;
  std::string material;
  // random / lattice: a box region
  Vec3 lo;                                 // m
  Vec3 hi;                                 // m
  std::optional<std::int64_t> count;       // exactly one of count / solid_fraction (random, lattice)
  std::optional<Real> solid_fraction;      // 0 < phi < 0.74 (lattice), < 0.4 (random)
  Real radius = 0;                         // m, monodisperse when radius_min/max absent
  std::optional<Real> radius_min;          // m, uniform in [radius_min, radius_max]
  std::optional<Real> radius_max;          // m
  Vec3 velocity;                           // m/s, initial velocity of every inserted particle
  std::optional<std::uint64_t> seed;       // defaults to simulation.seed
  // file: CSV with header id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s
  std::string path;                        // resolved relative to the config file's folder
  bool fixed = false;                      // glued: in contacts, never moves

  bool operator==(const Insert&) const = default;
};

enum class WallKind { plane, rectangle, polygon, stl };

struct Wall {
  std::string name;
  WallKind kind = WallKind::plane;
  std::string material;
  // plane: infinite, one-sided; particles live on the side `normal` points to
  Vec3 point;                              // m
  Vec3 normal;                             // any length > 0
  // rectangle: corner + edge_a + edge_b (edges perpendicular); contact on both faces, edges, corners
  Vec3 corner;                             // m
  Vec3 edge_a;                             // m
  Vec3 edge_b;                             // m
  // polygon: convex planar vertices in order (>= 3)
  std::vector<Vec3> vertices;              // m
  // stl: triangle mesh (ASCII or binary); vertices scaled then translated
  std::string path;                        // resolved relative to the config file's folder
  Real scale = 1.0;
  Vec3 translate;                          // m
  std::optional<Real> add_time;            // s; absent: present from the start
  std::optional<Real> remove_time;         // s; absent: never removed

  bool operator==(const Wall&) const = default;
};

struct Neighbor {
  std::optional<Real> skin;     // m; default 0.3 * the largest particle radius
  int sort_every = 1;           // re-sort particles in cell order every N neighbour builds (0: never)

  bool operator==(const Neighbor&) const = default;
};

struct Output {
  Real interval = 0.01;                 // s, timeseries.csv sampling
  std::optional<Real> vtk_interval;     // s; absent: no VTK snapshots
  bool write_final_state = true;        // final particles as CSV (final_state.csv)

  bool operator==(const Output&) const = default;
};

struct RunConfig {
  std::string source;  // file path or "<built-in>" for messages
  Simulation simulation;
  Domain domain;
  Gravity gravity;
  std::vector<Material> materials;
  std::vector<ContactPair> contacts;
  std::vector<Insert> inserts;
  std::vector<Wall> walls;
  Neighbor neighbor;
  Output output;

  bool operator==(const RunConfig&) const = default;
};

/// Parses and validates a TOML file, after applying `overrides` ("dotted.key=value", value in
/// TOML syntax; a bare word is taken as a string). Throws ConfigError naming the key, the value
/// and what is allowed.
RunConfig load_config_file(const std::string& path, const std::vector<std::string>& overrides = {});
/// Same, from TOML text; `source_name` appears in messages; relative paths resolve against `base_dir`.
RunConfig load_config_string(std::string_view toml_text, std::string_view source_name,
                             const std::string& base_dir = ".",
                             const std::vector<std::string>& overrides = {});
/// The resolved configuration as TOML with every default filled in; reloading it gives the same
/// RunConfig.
std::string to_toml(const RunConfig& cfg);

/// Names used in TOML for the enums (also used by messages).
std::string_view to_string(NormalModel m);
std::string_view to_string(TangentialFrame m);
std::string_view to_string(RollingModel m);
std::string_view to_string(RollingLever m);
std::string_view to_string(InsertKind k);
std::string_view to_string(WallKind k);

}  // namespace talus::config
