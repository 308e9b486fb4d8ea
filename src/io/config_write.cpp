// Writing a RunConfig back as TOML (config.resolved.toml) and the enums' TOML names.
#include <fmt/format.h>
#include <toml++/toml.h>

#include <climits>
#include <sstream>

#include "core/error.hpp"
#include "io/config.hpp"
#include "io/config_toml_util.hpp"

namespace talus::config {

std::string_view to_string(NormalModel m) {
  switch (m) {
    case NormalModel::hooke:
      return "hooke";
    case NormalModel::hertz:
      return "hertz";
  }
  return "?";
}
std::string_view to_string(TangentialFrame m) {
  switch (m) {
    case TangentialFrame::project:
      return "project";
    case TangentialFrame::rotate:
      return "rotate";
  }
  return "?";
}
std::string_view to_string(RollingModel m) {
  switch (m) {
    case RollingModel::none:
      return "none";
    case RollingModel::cdt:
      return "cdt";
    case RollingModel::epsd:
      return "epsd";
    case RollingModel::epsd_projected:
      return "epsd_projected";
  }
  return "?";
}
std::string_view to_string(RollingLever m) {
  switch (m) {
    case RollingLever::effective_radius:
      return "effective_radius";
    case RollingLever::particle_radius:
      return "particle_radius";
  }
  return "?";
}
std::string_view to_string(InsertKind k) {
  switch (k) {
    case InsertKind::random:
      return "random";
    case InsertKind::lattice:
      return "lattice";
    case InsertKind::file:
      return "file";
  }
  return "?";
}
std::string_view to_string(WallKind k) {
  switch (k) {
    case WallKind::plane:
      return "plane";
    case WallKind::rectangle:
      return "rectangle";
    case WallKind::polygon:
      return "polygon";
    case WallKind::stl:
      return "stl";
  }
  return "?";
}
std::string_view to_string(BarrierOrientation o) {
  switch (o) {
    case BarrierOrientation::vertical:
      return "vertical";
    case BarrierOrientation::bed_normal:
      return "bed_normal";
  }
  return "?";
}

namespace {

toml::array vec(const Vec3& v) { return toml::array{v.x, v.y, v.z}; }

template <typename T>
void put_opt(toml::table& t, std::string_view key, const std::optional<T>& v) {
  if (v) t.insert_or_assign(key, *v);
}

std::int64_t seed_value(std::uint64_t seed) {
  if (seed > static_cast<std::uint64_t>(INT64_MAX)) {
    throw Error(fmt::format("seed {} does not fit a TOML integer (at most 2^63 - 1)", seed));
  }
  return static_cast<std::int64_t>(seed);
}

toml::table domain_table(const Domain& d) {
  toml::table dom;
  dom.insert_or_assign("lo", vec(d.lo));
  dom.insert_or_assign("hi", vec(d.hi));
  const auto& p = d.periodic;
  dom.insert_or_assign("periodic", toml::array{p[0], p[1], p[2]});
  return dom;
}

toml::table gravity_table(const Gravity& g) {
  toml::table grav;
  grav.insert_or_assign("vector", vec(g.vector));
  if (!g.changes.empty()) {
    toml::array changes;
    for (const auto& c : g.changes) {
      changes.push_back(
          toml::table{{"time", c.time}, {"vector", vec(c.vector)}, {"ramp_duration", c.ramp_duration}});
    }
    grav.insert_or_assign("change", std::move(changes));
  }
  return grav;
}

toml::array reals(const std::vector<Real>& v) {
  toml::array a;
  for (const Real x : v) a.push_back(x);
  return a;
}

toml::table flume_table(const Flume& f) {
  toml::table t{{"material", f.material},
                {"wall_material", f.wall_material},
                {"particles", f.particles},
                {"radius", f.radius},
                {"slope_deg", f.slope_deg},
                {"gravity", f.gravity},
                {"width", f.width},
                {"hopper_length", f.hopper_length},
                {"gate_to_barrier", f.gate_to_barrier},
                {"channel_after_barrier", f.channel_after_barrier},
                {"barrier_height", f.barrier_height},
                {"barrier_orientation", to_string(f.barrier_orientation)},
                {"fill_solid_fraction", f.fill_solid_fraction},
                {"settle_ke_per_particle", f.settle_ke_per_particle},
                {"settle_max_time", f.settle_max_time},
                {"tilt_duration", f.tilt_duration},
                {"tilt_hold", f.tilt_hold},
                {"run_after_impact", f.run_after_impact},
                {"max_flow_time", f.max_flow_time},
                {"region_u_offset", f.region_u_offset},
                {"region_d_offset", f.region_d_offset},
                {"front_fraction", f.front_fraction},
                {"depth_solid_fraction", f.depth_solid_fraction},
                {"deadzone_speed", f.deadzone_speed},
                {"deadzone_times", reals(f.deadzone_times)},
                {"picture_times", reals(f.picture_times)},
                {"animation_interval", f.animation_interval},
                {"stations", reals(f.stations)},
                {"plots", f.plots}};
  put_opt(t, "hopper_volume", f.hopper_volume);
  put_opt(t, "deflector_angle_deg", f.deflector_angle_deg);
  put_opt(t, "deflector_length", f.deflector_length);
  put_opt(t, "deflector_horizontal_length", f.deflector_horizontal_length);
  put_opt(t, "effective_height", f.effective_height);
  put_opt(t, "fill_friction", f.fill_friction);
  put_opt(t, "fill_rolling_friction", f.fill_rolling_friction);
  put_opt(t, "flow_duration", f.flow_duration);
  put_opt(t, "region_u_length", f.region_u_length);
  put_opt(t, "region_d_length", f.region_d_length);
  if (!f.settled_state.empty()) t.insert_or_assign("settled_state", f.settled_state);
  return t;
}

toml::table simulation_table(const RunConfig& cfg) {
  toml::table sim;
  const Simulation& s = cfg.simulation;
  put_opt(sim, "time_step", s.time_step);
  sim.insert_or_assign("time_step_fraction", s.time_step_fraction);
  sim.insert_or_assign("max_time_step_fraction", s.max_time_step_fraction);
  put_opt(sim, "duration", s.duration);
  put_opt(sim, "steps", s.steps);
  sim.insert_or_assign("seed", seed_value(s.seed));
  sim.insert_or_assign("max_velocity", s.max_velocity);
  sim.insert_or_assign("characteristic_velocity", s.characteristic_velocity);
  if (!cfg.flume) sim.insert_or_assign("warmup_steps", s.warmup_steps);  // refused with [flume]
  return sim;
}

toml::table material_table(const Material& m) {
  toml::table t{{"name", m.name}};
  if (m.density > 0) t.insert_or_assign("density", m.density);  // 0: not given (wall material)
  put_opt(t, "youngs_modulus", m.youngs_modulus);
  put_opt(t, "poisson_ratio", m.poisson_ratio);
  return t;
}

toml::table contact_table(const ContactPair& c) {
  toml::table t{{"materials", toml::array{c.material_a, c.material_b}},
                {"normal", to_string(c.normal)},
                {"restitution", c.restitution},
                {"friction", c.friction},
                {"tangential_damping", c.tangential_damping},
                {"tensile_damping", c.tensile_damping},
                {"tangential_frame", to_string(c.tangential_frame)},
                {"rolling", to_string(c.rolling)}};
  // The rolling keys only with a rolling model, or where they differ from their defaults: the
  // loader refuses them given with rolling = "none" (they would act on nothing), and the text
  // written here must load again (`talus run --resume` reads it back).
  const ContactPair defaults{};
  const bool rolling = c.rolling != RollingModel::none;
  if (rolling || c.rolling_friction != defaults.rolling_friction)
    t.insert_or_assign("rolling_friction", c.rolling_friction);
  if (rolling || c.rolling_damping != defaults.rolling_damping)
    t.insert_or_assign("rolling_damping", c.rolling_damping);
  if (rolling || c.rolling_lever != defaults.rolling_lever)
    t.insert_or_assign("rolling_lever", to_string(c.rolling_lever));
  put_opt(t, "normal_stiffness", c.normal_stiffness);
  put_opt(t, "tangential_stiffness", c.tangential_stiffness);
  return t;
}

toml::table insert_table(const Insert& in) {
  toml::table t{
      {"name", in.name}, {"kind", to_string(in.kind)}, {"material", in.material}, {"fixed", in.fixed}};
  if (in.kind == InsertKind::file) {
    t.insert_or_assign("path", in.path);
  } else {
    t.insert_or_assign("lo", vec(in.lo));
    t.insert_or_assign("hi", vec(in.hi));
    put_opt(t, "count", in.count);
    put_opt(t, "solid_fraction", in.solid_fraction);
    if (in.radius_min || in.radius_max) {
      put_opt(t, "radius_min", in.radius_min);
      put_opt(t, "radius_max", in.radius_max);
    } else {
      t.insert_or_assign("radius", in.radius);
    }
    t.insert_or_assign("velocity", vec(in.velocity));
    if (in.seed) t.insert_or_assign("seed", seed_value(*in.seed));
  }
  return t;
}

toml::table wall_table(const Wall& w) {
  toml::table t{{"name", w.name}, {"kind", to_string(w.kind)}, {"material", w.material}};
  switch (w.kind) {
    case WallKind::plane:
      t.insert_or_assign("point", vec(w.point));
      t.insert_or_assign("normal", vec(w.normal));
      break;
    case WallKind::rectangle:
      t.insert_or_assign("corner", vec(w.corner));
      t.insert_or_assign("edge_a", vec(w.edge_a));
      t.insert_or_assign("edge_b", vec(w.edge_b));
      break;
    case WallKind::polygon: {
      toml::array verts;
      for (const auto& v : w.vertices) verts.push_back(vec(v));
      t.insert_or_assign("vertices", std::move(verts));
      break;
    }
    case WallKind::stl:
      t.insert_or_assign("path", w.path);
      t.insert_or_assign("scale", w.scale);
      t.insert_or_assign("translate", vec(w.translate));
      break;
  }
  put_opt(t, "add_time", w.add_time);
  put_opt(t, "remove_time", w.remove_time);
  return t;
}

/// [[name]] entries, one table each; none: no key.
template <class Item, class ToTable>
void put_array(toml::table& root, const char* name, const std::vector<Item>& items, ToTable to_table) {
  toml::array a;
  for (const auto& item : items) a.push_back(to_table(item));
  if (!a.empty()) root.insert_or_assign(name, std::move(a));
}

}  // namespace

std::string to_toml(const RunConfig& cfg) {
  toml::table root;
  root.insert_or_assign("simulation", simulation_table(cfg));
  if (cfg.flume) {
    root.insert_or_assign("flume", flume_table(*cfg.flume));
  } else {
    root.insert_or_assign("domain", domain_table(cfg.domain));
    root.insert_or_assign("gravity", gravity_table(cfg.gravity));
  }
  put_array(root, "material", cfg.materials, material_table);
  put_array(root, "contact", cfg.contacts, contact_table);
  put_array(root, "insert", cfg.inserts, insert_table);
  put_array(root, "wall", cfg.walls, wall_table);

  toml::table nb{{"sort_every", cfg.neighbor.sort_every},
                 {"balance_every", cfg.neighbor.balance_every},
                 {"balance_threshold", cfg.neighbor.balance_threshold}};
  put_opt(nb, "skin", cfg.neighbor.skin);
  root.insert_or_assign("neighbor", std::move(nb));

  toml::table out{{"interval", cfg.output.interval}, {"write_final_state", cfg.output.write_final_state}};
  put_opt(out, "vtk_interval", cfg.output.vtk_interval);
  root.insert_or_assign("output", std::move(out));

  std::ostringstream os;
  os << root << '\n';
  return detail::shortest_floats(os.str());
}

}  // namespace talus::config
