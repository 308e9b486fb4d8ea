#include "scenario/build.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/sphere.hpp"
#include "geometry/stl.hpp"
#include "io/contact_description.hpp"
#include "scenario/insertion.hpp"

namespace talus {

std::vector<Wall> build_walls(const config::RunConfig& cfg, const ContactTable& table) {
  std::vector<Wall> walls;
  for (const auto& w : cfg.walls) {
    const MaterialIndex m = table.index_of(w.material);
    Wall wall;
    switch (w.kind) {
      case config::WallKind::plane:
        wall = Wall::plane(w.name, m, w.point, w.normal);
        break;
      case config::WallKind::rectangle:
        wall = Wall::rectangle(w.name, m, w.corner, w.edge_a, w.edge_b);
        break;
      case config::WallKind::polygon:
        wall = Wall::polygon(w.name, m, w.vertices);
        break;
      case config::WallKind::stl: {
        auto tris = geometry::read_stl(w.path);
        for (auto& t : tris)
          for (Vec3* v : {&t.a, &t.b, &t.c}) *v = *v * w.scale + w.translate;
        wall = Wall::mesh(w.name, m, std::move(tris));
        break;
      }
    }
    wall.set_lifetime(w.add_time.value_or(-std::numeric_limits<Real>::infinity()),
                      w.remove_time.value_or(std::numeric_limits<Real>::infinity()));
    walls.push_back(std::move(wall));
  }
  return walls;
}

namespace {

/// Every [[insert]]'s particles, refused where two share an id or one lies outside the domain.
std::vector<ParticleInit> insert_all(const config::RunConfig& cfg, const ContactTable& table,
                                     const std::vector<Wall>& walls) {
  std::vector<ParticleInit> particles;
  for (const auto& ins : cfg.inserts) {
    const MaterialIndex m = table.index_of(ins.material);
    const Real density = cfg.materials[m].density;
    auto made = insert_particles(ins, m, density, particles, walls, cfg.simulation.seed);
    particles.insert(particles.end(), made.begin(), made.end());
  }
  if (particles.empty())
    throw ConfigError("[insert] the configuration creates no particles (expected at least one [[insert]])");
  std::vector<std::uint32_t> ids;
  for (const auto& p : particles) ids.push_back(p.id.value);
  std::sort(ids.begin(), ids.end());
  const auto dup = std::adjacent_find(ids.begin(), ids.end());
  if (dup != ids.end())
    throw ConfigError(fmt::format("[insert] particle id {} is used twice (ids must be unique)", *dup));
  for (const auto& p : particles)
    for (int a = 0; a < 3; ++a)
      if (p.position[a] < cfg.domain.lo[a] || p.position[a] > cfg.domain.hi[a])
        throw ConfigError(
            fmt::format("[domain] particle id {} at ({}, {}, {}) m lies outside the domain [{}, {}] along {} "
                        "(expected every inserted particle inside lo..hi)",
                        p.id.value, p.position.x, p.position.y, p.position.z, cfg.domain.lo[a],
                        cfg.domain.hi[a], "xyz"[a]));
  return particles;
}

/// Contact times: a head-on impact of two of the smallest particles (and of one on each wall
/// material) at the characteristic velocity; the shortest sets the time step. Returns the name
/// of the shortest pair.
std::string estimate_contact_times(const config::RunConfig& cfg, const ContactTable& table,
                                   const std::vector<ParticleInit>& particles, const std::vector<Wall>& walls,
                                   DerivedQuantities& d) {
  std::vector<std::uint8_t> used(table.n_materials(), 0), used_wall(table.n_materials(), 0);
  for (const auto& p : particles) used[p.material] = 1;
  for (const auto& w : walls) used_wall[w.material()] = 1;
  const Real v = cfg.simulation.characteristic_velocity;
  d.shortest_contact_time = std::numeric_limits<Real>::infinity();
  std::string shortest_pair;
  for (std::size_t a = 0; a < used.size(); ++a) {
    if (!used[a]) continue;
    const auto ma = static_cast<MaterialIndex>(a);
    const Real r = d.min_radius;
    const Real m = sphere_mass(r, cfg.materials[a].density);
    auto add = [&](MaterialIndex mb, Real mstar_other, bool wall) {
      if (!table.has(ma, mb))
        throw ConfigError(fmt::format("no [[contact]] for materials '{}' and '{}'{}", table.name_of(ma),
                                      table.name_of(mb), wall ? " (particle-wall)" : ""));
      const Real rstar = wall ? r : r / 2;
      const Real mstar = wall ? m : m * mstar_other / (m + mstar_other);
      const ContactEstimate e = estimate_normal_impact(table(ma, mb), rstar, mstar, v);
      std::string name = fmt::format("{}-{}{}", table.name_of(ma), table.name_of(mb), wall ? " (wall)" : "");
      if (e.duration < d.shortest_contact_time) {
        d.shortest_contact_time = e.duration;
        shortest_pair = name;
      }
      d.contact_times.push_back({name, e.duration, e.max_overlap, e.restitution});
    };
    for (std::size_t b = a; b < used.size(); ++b)
      if (used[b]) {
        const Real mb = sphere_mass(r, cfg.materials[b].density);
        add(static_cast<MaterialIndex>(b), mb, false);
      }
    for (std::size_t b = 0; b < used_wall.size(); ++b)
      if (used_wall[b]) add(static_cast<MaterialIndex>(b), 0, true);
  }
  return shortest_pair;
}

/// The time step (given, and checked against max_time_step_fraction * t_c, or that fraction of
/// t_c), the skin and the step count.
void choose_time_step(const config::RunConfig& cfg, const std::string& shortest_pair, DerivedQuantities& d) {
  const Real v = cfg.simulation.characteristic_velocity;
  const Real bound = cfg.simulation.max_time_step_fraction * d.shortest_contact_time;
  if (cfg.simulation.time_step) {
    d.time_step = *cfg.simulation.time_step;
    if (d.time_step > bound)
      throw ConfigError(fmt::format(
          "[simulation] time_step = {} (expected time_step <= max_time_step_fraction * t_c = {} * {:.6g} "
          "= {:.6g} s, the shortest contact time being that of {} at {} m/s)",
          d.time_step, cfg.simulation.max_time_step_fraction, d.shortest_contact_time, bound, shortest_pair,
          v));
  } else {
    d.time_step = cfg.simulation.time_step_fraction * d.shortest_contact_time;
  }
  d.contact_time_over_dt = d.shortest_contact_time / d.time_step;
  d.skin = cfg.neighbor.skin.value_or(0.3 * d.max_radius);
  d.steps = cfg.simulation.steps
                ? *cfg.simulation.steps
                : static_cast<std::int64_t>(std::llround(*cfg.simulation.duration / d.time_step));
}

}  // namespace

BuiltSystem build_system(const config::RunConfig& cfg) {
  ContactTable table =
      make_contact_table(cfg.materials, cfg.contacts, cfg.simulation.characteristic_velocity);
  std::vector<Wall> walls = build_walls(cfg, table);

  const std::vector<ParticleInit> particles = insert_all(cfg, table, walls);
  DerivedQuantities d;
  d.particles = particles.size();
  d.walls = walls.size();
  d.min_radius = std::numeric_limits<Real>::max();
  for (const auto& p : particles) {
    d.total_mass += sphere_mass(p.radius, p.density);
    d.min_radius = std::min(d.min_radius, p.radius);
    d.max_radius = std::max(d.max_radius, p.radius);
    d.fixed_particles += p.fixed ? 1 : 0;
  }

  choose_time_step(cfg, estimate_contact_times(cfg, table, particles, walls, d), d);

  std::vector<GravityChange> changes;
  for (const auto& c : cfg.gravity.changes) changes.push_back({c.time, c.vector, c.ramp_duration});
  Box box{cfg.domain.lo, cfg.domain.hi, cfg.domain.periodic};
  SystemSettings s;
  s.dt = d.time_step;
  s.skin = d.skin;
  s.sort_every = cfg.neighbor.sort_every;
  s.balance_every = cfg.neighbor.balance_every;
  s.balance_threshold = cfg.neighbor.balance_threshold;
  s.max_velocity = cfg.simulation.max_velocity;
  auto sys =
      std::make_unique<System>(box, std::move(table), std::move(walls),
                               GravitySchedule(cfg.gravity.vector, std::move(changes)), s, make_comm(box));
  for (const auto& p : particles) sys->particles().add(p);
  return {std::move(sys), d};
}

}  // namespace talus
