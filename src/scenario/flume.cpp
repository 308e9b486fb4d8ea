#include "scenario/flume.hpp"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/sphere.hpp"
#include "io/particle_csv.hpp"

namespace talus {

namespace {

// The densest random packing of equal spheres (random close packing, Scott & Kilgour 1969): no
// pour fits the particles in less than N V / 0.64.
constexpr Real kRandomClosePacking = 0.64;

/// A plate from a to b (side view), spanning the periodic width with a margin on either side so
/// no particle ever meets its y edges.
config::Wall plate(const std::string& name, const std::string& material, SidePoint a, SidePoint b, Real width,
                   Real margin) {
  config::Wall w;
  w.name = name;
  w.kind = config::WallKind::rectangle;
  w.material = material;
  w.corner = {a.x, -margin, a.z};
  w.edge_a = {b.x - a.x, 0, b.z - a.z};
  w.edge_b = {0, width + 2 * margin, 0};
  return w;
}

void check_structure(const config::Flume& f, const FlumeGeometry& g) {
  for (const auto& [what, p] : {std::pair{"barrier top", g.top}, std::pair{"deflector tip", g.tip}}) {
    if (p.x < 0) {
      throw ConfigError(fmt::format(
          "[flume] the {} lies at x = {:.4g} m, upstream of the gate at x = 0 (barrier_height = {}, "
          "{}deflector_angle_deg = {}, gate_to_barrier = {}: expected the structure between the gate "
          "and the barrier foot; its horizontal reach here is {:.4g} m)",
          what, p.x, f.barrier_height, g.has_deflector ? deflector_keys(f) + ", " : "", g.alpha_deg,
          f.gate_to_barrier, g.foot.x - p.x));
    }
  }
}

void check_regions(const config::Flume& f, const FlumePlan& p) {
  const Real u_start = p.region_u.x_min_on_base();
  if (u_start < 0) {
    throw ConfigError(fmt::format(
        "[flume] region_u_offset + region_u_length = {} m puts region U at x = {:.4g} m on the base, "
        "upstream of the gate (expected region U between the gate and the barrier: offset + length "
        "<= {:.4g} m)",
        -p.region_u.s_min, u_start, f.gate_to_barrier * p.geometry.normal.x));
  }
  const Real d_end = p.region_d.x_max_on_base();
  if (d_end > p.channel_end) {
    throw ConfigError(fmt::format(
        "[flume] region_d_offset + region_d_length = {} m puts region D up to x = {:.4g} m, past the "
        "channel end at {:.4g} m (expected offset + length <= {:.4g} m, or a longer "
        "channel_after_barrier = {})",
        p.region_d.s_max, d_end, p.channel_end, f.channel_after_barrier * p.geometry.normal.x,
        f.channel_after_barrier));
  }
  for (std::size_t k = 0; k < p.stations.size(); ++k) {
    const analysis::Slab& s = p.stations[k];
    if (s.x_min_on_base() < 0 || s.x_max_on_base() > p.geometry.foot.x) {
      throw ConfigError(fmt::format(
          "[flume] stations[{}] = {} m upstream of the barrier foot spans x = {:.4g} .. {:.4g} m on the "
          "base (region U's length, {:.4g} m), outside the channel between the gate (x = 0) and the "
          "foot (x = {:.4g} m): expected {:.4g} <= distance <= {:.4g} m",
          k, f.stations[k], s.x_min_on_base(), s.x_max_on_base(), s.s_max - s.s_min, p.geometry.foot.x,
          (s.s_max - s.s_min) / 2, p.geometry.foot.x - (s.s_max - s.s_min) / 2));
    }
  }
}

}  // namespace

namespace {

/// The hopper and its fill column, the stage times and the channel's end.
void plan_sizes(const config::RunConfig& cfg, FlumePlan& p) {
  const config::Flume& f = *cfg.flume;
  const FlumeGeometry& g = p.geometry;
  const Real n = static_cast<Real>(f.particles);
  const Real v_solid = n * sphere_volume(f.radius);

  // The width first: the default hopper volume follows it, and a width too small for the
  // periodic images is the cause to name, not the hopper it leaves.
  const Real skin = cfg.neighbor.skin.value_or(0.3 * f.radius);
  if (f.width < 2 * (p.delta + skin)) {
    throw ConfigError(fmt::format(
        "[flume] width = {} m (expected width >= 2 (2 radius + skin) = {:.4g} m: a particle may not "
        "meet its own periodic image)",
        f.width, 2 * (p.delta + skin)));
  }
  // Hopper: x in [-hopper_length, 0], the whole width, on the base. Default 0.3 m^2 of side
  // area, i.e. 0.06 m^3 over the flume's 0.2 m, 0.02 m^3 over the simulated third (Ng et al. 2017).
  p.hopper_volume = f.hopper_volume.value_or(0.3 * f.width);
  if (v_solid / kRandomClosePacking > p.hopper_volume) {
    throw ConfigError(
        fmt::format("[flume] hopper_volume = {:.6g} m^3{} is too small for particles = {} of radius = {} m "
                    "(expected hopper_volume >= N (4/3) pi r^3 / 0.64 = {:.6g} m^3, the volume they fill at "
                    "the densest random packing; or fewer particles)",
                    p.hopper_volume,
                    f.hopper_volume ? "" : fmt::format(" (the default, 0.3 m^2 x width = {} m)", f.width),
                    f.particles, f.radius, v_solid / kRandomClosePacking));
  }
  p.hopper_height = p.hopper_volume / (f.hopper_length * f.width);
  if (f.hopper_length < 2 * p.delta) {
    throw ConfigError(
        fmt::format("[flume] hopper_length = {} m (expected hopper_length >= 2 diameters = {} m)",
                    f.hopper_length, 2 * p.delta));
  }
  // Random generation keeps centres a radius inside the box: solve
  // (Lh - 2r)(W - 2r)(H - 2r) phi = N V for the column height H.
  const Real r = f.radius;
  p.column_height = v_solid / (f.fill_solid_fraction * (f.hopper_length - 2 * r) * (f.width - 2 * r)) + 2 * r;
  p.wall_height = std::max(p.hopper_height, p.column_height) + p.delta;
  p.fill_time = std::sqrt(2 * p.column_height / f.gravity);
  p.release_time = f.tilt_duration + f.tilt_hold;
  p.channel_end = g.foot.x + f.channel_after_barrier;
}

/// What the fill and the flow systems share: the walls and the domain around them.
config::RunConfig plan_base(const config::RunConfig& cfg, const FlumePlan& p) {
  const config::Flume& f = *cfg.flume;
  const FlumeGeometry& g = p.geometry;
  // Walls: the base from the hopper's back to the channel end, the hopper's back wall, the gate,
  // the barrier, the deflector.
  const Real margin = p.delta;
  const Real x_back = -f.hopper_length;
  std::vector<config::Wall> walls{
      plate("base", f.wall_material, {x_back, 0}, {p.channel_end, 0}, f.width, margin),
      plate("hopper_back", f.wall_material, {x_back, 0}, {x_back, p.wall_height}, f.width, margin),
      plate("gate", f.wall_material, {0, 0}, {0, p.wall_height}, f.width, margin),
      plate("barrier", f.wall_material, g.foot, g.top, f.width, margin)};
  if (g.has_deflector) walls.push_back(plate("deflector", f.wall_material, g.top, g.tip, f.width, margin));

  config::RunConfig base;
  base.source = cfg.source;
  base.simulation = cfg.simulation;
  base.materials = cfg.materials;
  base.contacts = cfg.contacts;
  base.neighbor = cfg.neighbor;
  base.output = cfg.output;
  // Above the highest wall, room for the splash at the barrier (v^2 / 2g = 0.4 m at 2.8 m/s).
  const Real z_top = std::max(p.wall_height, g.highest) + 0.5;
  base.domain.lo = {x_back - 2 * p.delta, 0, -2 * p.delta};
  base.domain.hi = {p.channel_end, f.width, z_top};
  base.domain.periodic = {false, true, false};
  base.walls = walls;
  return base;
}

/// Random generation in the hopper column under gravity normal to the base, with the fill friction.
void plan_fill(const config::Flume& f, const config::RunConfig& base, FlumePlan& p) {
  const Real x_back = -f.hopper_length;
  p.fill = base;
  p.fill.gravity.vector = {0, 0, -f.gravity};
  p.fill.simulation.duration = p.fill_time + f.settle_max_time;
  for (auto& c : p.fill.contacts) {
    if (c.material_a != f.material && c.material_b != f.material) continue;
    if (f.fill_friction) c.friction = *f.fill_friction;
    if (f.fill_rolling_friction) c.rolling_friction = *f.fill_rolling_friction;
  }
  config::Insert hopper;
  hopper.name = "hopper";
  hopper.kind = config::InsertKind::random;
  hopper.material = f.material;
  hopper.lo = {x_back, 0, 0};
  hopper.hi = {0, f.width, p.column_height};
  hopper.count = f.particles;
  hopper.radius = f.radius;
  p.fill.inserts = {hopper};
}

/// From the settled state: gravity turns to the slope over tilt_duration, the gate goes at release.
void plan_flow(const config::Flume& f, const config::RunConfig& base, FlumePlan& p) {
  const FlumeGeometry& g = p.geometry;
  p.flow = base;
  // Tilting the channel by theta about y is turning gravity from -z to (sin theta, 0, -cos theta).
  p.flow.gravity.vector = {0, 0, -f.gravity};
  p.flow.gravity.changes = {
      {0.0, Vec3{std::sin(g.slope), 0, -std::cos(g.slope)} * f.gravity, f.tilt_duration}};
  p.flow.simulation.duration = p.release_time + f.max_flow_time + f.run_after_impact;
  for (auto& w : p.flow.walls)
    if (w.name == "gate") w.remove_time = p.release_time;
  config::Insert settled;
  settled.name = "settled_state";
  settled.kind = config::InsertKind::file;
  settled.material = f.material;
  settled.path = f.settled_state;
  p.flow.inserts = {settled};
}

}  // namespace

FlumePlan plan_flume(const config::RunConfig& cfg) {
  const config::Flume& f = *cfg.flume;
  FlumePlan p;
  p.geometry = derive_flume_geometry(f);
  check_structure(f, p.geometry);
  p.delta = 2 * f.radius;
  plan_sizes(cfg, p);
  const Vec3 foot{p.geometry.foot.x, 0, 0};
  const Real u_len = f.region_u_length.value_or(5 * p.delta);
  const Real d_len = f.region_d_length.value_or(5 * p.delta);
  p.region_u = {foot, p.geometry.normal, -(f.region_u_offset + u_len), -f.region_u_offset};
  p.region_d = {foot, p.geometry.normal, f.region_d_offset, f.region_d_offset + d_len};
  // A station is a bed-normal slab as long as region U, centred at its distance upstream of the foot.
  for (const Real d : f.stations)
    p.stations.push_back({Vec3{p.geometry.foot.x - d, 0, 0}, Vec3{1, 0, 0}, -u_len / 2, u_len / 2});
  check_regions(f, p);
  const config::RunConfig base = plan_base(cfg, p);
  plan_fill(f, base, p);
  plan_flow(f, base, p);
  return p;
}

void check_settled_state(const FlumePlan& plan, const config::Flume& f, const std::string& path) {
  std::vector<io::CsvParticle> ps;
  try {
    ps = io::read_particles_csv(path);
  } catch (const Error& e) {
    throw ConfigError(fmt::format("[flume] settled_state = '{}' cannot be used: {}", path, e.what()));
  }
  const auto refuse = [&](const std::string& why) {
    throw ConfigError(fmt::format(
        "[flume] settled_state = '{}' does not match this flume: {} (expected the settled_state.csv "
        "of a run with the same particles, radius, width and hopper)",
        path, why));
  };
  if (static_cast<std::int64_t>(ps.size()) != f.particles)
    refuse(fmt::format("it holds {} particles, particles = {}", ps.size(), f.particles));
  const Real x_back = -f.hopper_length;
  for (const auto& c : ps) {
    if (std::abs(c.radius - f.radius) > 1e-9 * f.radius)
      refuse(fmt::format("particle id {} has radius {} m, radius = {} m", c.id.value, c.radius, f.radius));
    const Vec3& x = c.position;
    if (x.x < x_back || x.x > 0 || x.y < 0 || x.y > f.width || x.z < 0 || x.z > plan.wall_height)
      refuse(
          fmt::format("particle id {} at ({:.4g}, {:.4g}, {:.4g}) m is outside the hopper x in [{}, 0], "
                      "y in [0, {}], z in [0, {:.4g}] m",
                      c.id.value, x.x, x.y, x.z, x_back, f.width, plan.wall_height));
  }
}

std::vector<analysis::SideSegment> side_segments(const FlumePlan& plan, bool with_gate) {
  std::vector<analysis::SideSegment> out;
  for (const auto& w : plan.flow.walls) {
    if (w.name == "gate" && !with_gate) continue;
    out.push_back({w.name, w.corner.x, w.corner.z, w.corner.x + w.edge_a.x, w.corner.z + w.edge_a.z});
  }
  return out;
}

}  // namespace talus
