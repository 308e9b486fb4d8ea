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

/// The most particles one insertion, lattice or flume may ask for: some 300 bytes a particle, so
/// 5e7 is 15 GB, beyond what a run on one machine is for; a larger count is a typo.
inline constexpr std::int64_t kMaxParticles = 50'000'000;

/// The densest fill random insertion is asked for: random sequential addition of equal spheres
/// jams at a solid fraction of 0.384 (Torquato, Uche & Stillinger 2006, Phys. Rev. E 74, 061308),
/// a spread of sizes packs a little more. Denser fills are lattices.
inline constexpr double kRandomFillMax = 0.40;

struct Simulation {
  std::optional<Real> time_step;      // s; when absent: time_step_fraction * shortest contact time
  Real time_step_fraction = 0.02;     // of the shortest contact time (0 < f <= max_time_step_fraction)
  Real max_time_step_fraction = 0.1;  // the safe bound: dt above this fraction of t_c is refused
  std::optional<Real> duration;       // s; exactly one of duration / steps
  std::optional<std::int64_t> steps;
  std::uint64_t seed = 12345;          // seeds every random draw of the run
  Real max_velocity = 100.0;           // m/s; any particle faster stops the run (runaway)
  Real characteristic_velocity = 1.0;  // m/s; impact speed for Hertz contact-time estimates and
                                       // for Hooke stiffness derived from elastic moduli
  std::int64_t warmup_steps = 0;       // steps excluded from particle_steps_per_s (benchmarks)

  bool operator==(const Simulation&) const = default;
};

struct Domain {
  Vec3 lo;  // m
  Vec3 hi;  // m
  std::array<bool, 3> periodic{false, false, false};
  // Along non-periodic axes a particle whose centre leaves [lo, hi] is removed and counted.

  bool operator==(const Domain&) const = default;
};

struct GravityChange {
  Real time = 0;           // s, when the change starts
  Vec3 vector;             // m/s^2, the new gravity
  Real ramp_duration = 0;  // s; 0 = instantaneous, else the direction turns (and the magnitude
                           // changes) linearly over this time

  bool operator==(const GravityChange&) const = default;
};

struct Gravity {
  Vec3 vector{0, 0, -9.81};            // m/s^2
  std::vector<GravityChange> changes;  // sorted by time, non-overlapping ramps

  bool operator==(const Gravity&) const = default;
};

struct Material {
  std::string name;
  Real density = 0;                    // kg/m^3 (> 0 for particle materials; walls may omit)
  std::optional<Real> youngs_modulus;  // Pa
  std::optional<Real> poisson_ratio;   // -1 < nu < 0.5

  bool operator==(const Material&) const = default;
};

enum class NormalModel { hooke, hertz };
enum class TangentialFrame { project, rotate };
enum class RollingModel { none, cdt, epsd, epsd_projected };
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
  std::optional<Real> normal_stiffness;      // N/m
  std::optional<Real> tangential_stiffness;  // N/m; default: equal to normal_stiffness (Hooke),
                                             // 8 G* sqrt(R* delta) (Hertz from moduli)
  Real restitution = 0.5;                    // 0 < e <= 1
  Real friction = 0.5;                       // Coulomb mu >= 0
  bool tangential_damping = true;            // gamma_t = gamma_n (LIGGGHTS default on)
  bool tensile_damping = true;               // true: F_n may pull at contact end (LIGGGHTS
                                             // limitForce off); false: F_n clamped at >= 0
  TangentialFrame tangential_frame = TangentialFrame::project;
  RollingModel rolling = RollingModel::none;
  Real rolling_friction = 0;  // mu_r >= 0
  Real rolling_damping = 0;   // EPSD viscous ratio eta_r >= 0
  RollingLever rolling_lever = RollingLever::effective_radius;

  bool operator==(const ContactPair&) const = default;
};

enum class InsertKind { random, lattice, file };

struct Insert {
  std::string name;  // for messages and outputs
  InsertKind kind = InsertKind::random;
  std::string material;
  // random / lattice: a box region
  Vec3 lo;                             // m
  Vec3 hi;                             // m
  std::optional<std::int64_t> count;   // exactly one of count / solid_fraction (random, lattice)
  std::optional<Real> solid_fraction;  // 0 < phi < 0.74 (lattice), < 0.4 (random)
  Real radius = 0;                     // m, monodisperse when radius_min/max absent
  std::optional<Real> radius_min;      // m, uniform in [radius_min, radius_max]
  std::optional<Real> radius_max;      // m
  Vec3 velocity;                       // m/s, initial velocity of every inserted particle
  std::optional<std::uint64_t> seed;   // defaults to simulation.seed
  // file: CSV with header id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s
  std::string path;    // resolved relative to the config file's folder
  bool fixed = false;  // glued: in contacts, never moves

  bool operator==(const Insert&) const = default;
};

enum class WallKind { plane, rectangle, polygon, stl };

struct Wall {
  std::string name;
  WallKind kind = WallKind::plane;
  std::string material;
  // plane: infinite, one-sided; particles live on the side `normal` points to
  Vec3 point;   // m
  Vec3 normal;  // any length > 0
  // rectangle: corner + edge_a + edge_b (edges perpendicular); contact on both faces, edges, corners
  Vec3 corner;  // m
  Vec3 edge_a;  // m
  Vec3 edge_b;  // m
  // polygon: convex planar vertices in order (>= 3)
  std::vector<Vec3> vertices;  // m
  // stl: triangle mesh (ASCII or binary); vertices scaled then translated
  std::string path;  // resolved relative to the config file's folder
  Real scale = 1.0;
  Vec3 translate;                   // m
  std::optional<Real> add_time;     // s; absent: present from the start
  std::optional<Real> remove_time;  // s; absent: never removed

  bool operator==(const Wall&) const = default;
};

struct Neighbor {
  std::optional<Real> skin;  // m; default 0.3 * the largest particle radius
  int sort_every = 1;        // re-sort particles in cell order every N neighbour builds (0: never)
  // Over MPI ranks: move the cuts between the ranks' slabs by measured work at the first build
  // balance_every steps after the last check (0: never), when the busiest rank has more than
  // balance_threshold times the mean work.
  std::int64_t balance_every = 1000;
  Real balance_threshold = 1.05;

  bool operator==(const Neighbor&) const = default;
};

struct Output {
  Real interval = 0.01;              // s, timeseries.csv sampling
  std::optional<Real> vtk_interval;  // s; absent: no VTK snapshots
  bool write_final_state = true;     // final particles as CSV (final_state.csv)

  bool operator==(const Output&) const = default;
};

enum class BarrierOrientation { vertical, bed_normal };

/// The flume scenario of Ng et al. (2017): a hopper closed by a gate on a channel tilted by
/// `slope_deg`, a barrier of height B at `gate_to_barrier` from the gate, optionally with a
/// deflector plate on its top. Coordinates (docs/flume.md): x along the channel base, downstream,
/// 0 at the gate; y across, periodic over `width`; z normal to the base, 0 on it. The slope is
/// applied by tilting gravity. When this table is present the scenario builds the domain, the walls,
/// the particles and the gravity schedule; [domain], [gravity], [[insert]] and [[wall]] are refused.
struct Flume {
  std::string material;               // particle material (declared, with density)
  std::string wall_material;          // every wall of the flume
  std::int64_t particles = 45000;     // number of spheres
  Real radius = 0.004;                // m (delta = 2 radius)
  Real slope_deg = 26;                // channel inclination theta, degrees
  Real gravity = 9.81;                // m/s^2, magnitude
  Real width = 0.2 / 3;               // m, periodic transverse length
  Real hopper_length = 0.5;           // m, along x, upstream of the gate
  std::optional<Real> hopper_volume;  // m^3; default 0.3 m^2 x width (0.02 m^3 at 0.2/3 m)
  Real gate_to_barrier = 0.8;         // m, gate to barrier foot along the base
  Real channel_after_barrier = 1.0;   // m, channel base downstream of the barrier foot
  Real barrier_height = 0.1;          // m, B
  BarrierOrientation barrier_orientation = BarrierOrientation::vertical;
  std::optional<Real> deflector_angle_deg;          // alpha from the barrier direction, (0, 90]
  std::optional<Real> deflector_length;             // m, l (plate length)
  std::optional<Real> deflector_horizontal_length;  // m, L = l sin(alpha)
  std::optional<Real> effective_height;             // m, R_c (target; l derived)
  // Stages
  Real fill_solid_fraction = 0.3;             // random generation in the column above the hopper
  std::optional<Real> fill_friction;          // particle friction while filling and settling
  std::optional<Real> fill_rolling_friction;  // rolling friction while filling and settling
  Real settle_ke_per_particle = 1e-8;         // J; settled when mean kinetic energy falls below
  Real settle_max_time = 5.0;                 // s of fill + settle before giving up (warning)
  Real tilt_duration = 0.2;                   // s, gravity ramp from normal to the base to the slope
  Real tilt_hold = 0.1;                       // s at the slope before the gate is removed
  Real run_after_impact = 2.0;                // s of flow after impact
  Real max_flow_time = 5.0;                   // s after gate removal when no impact is detected
  std::optional<Real> flow_duration;          // s after gate removal: when given the run ends then,
                                              // impact or not (run_after_impact, max_flow_time unused)
  std::string settled_state;                  // particle CSV of a settled hopper (resolved), or empty
  // Measurements
  std::optional<Real> region_u_length;  // m, slab along the barrier normal; default 5 delta
  Real region_u_offset = 0;             // m, gap between region U and the barrier
  std::optional<Real> region_d_length;  // m; default 5 delta
  Real region_d_offset = 0;             // m, gap between the barrier and region D
  Real front_fraction = 0.001;          // the front is the mean of this fraction of the particles
                                        // farthest downstream (at least one)
  Real depth_solid_fraction = 0.2;      // flow surface: top of the highest layer this dense
  Real deadzone_speed = 0.01;           // m/s; slower particles behind the barrier are static
  std::vector<Real> deadzone_times;     // s after gate removal
  std::vector<Real> picture_times;      // s after gate removal (side-view PNGs)
  Real animation_interval = 0.02;       // s between the frames of pictures/flow.gif (0: none)
  std::vector<Real> stations;           // m upstream of the barrier foot along the base: depth and
                                        // depth-averaged velocity there at every sample
  bool plots = true;                    // time-series PNG at the end

  bool operator==(const Flume&) const = default;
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
  std::optional<Flume> flume;  // the flume scenario (builds domain, walls, particles, gravity)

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
std::string_view to_string(BarrierOrientation o);

}  // namespace talus::config
