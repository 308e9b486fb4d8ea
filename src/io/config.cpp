#include "io/config.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "core/error.hpp"
#include "core/input_file.hpp"
#include "io/config_parse.hpp"
#include "io/config_toml_util.hpp"

namespace talus::config {

namespace {

namespace fs = std::filesystem;
using namespace detail;  // Reader, Keys and the typed readers of config_parse.hpp

template <typename E>
using Choices = std::vector<std::pair<std::string_view, E>>;

const Choices<NormalModel> kNormalModels{{"hooke", NormalModel::hooke}, {"hertz", NormalModel::hertz}};
const Choices<TangentialFrame> kFrames{{"project", TangentialFrame::project},
                                       {"rotate", TangentialFrame::rotate}};
const Choices<RollingModel> kRolling{{"none", RollingModel::none},
                                     {"cdt", RollingModel::cdt},
                                     {"epsd", RollingModel::epsd},
                                     {"epsd_projected", RollingModel::epsd_projected}};
const Choices<RollingLever> kLevers{{"effective_radius", RollingLever::effective_radius},
                                    {"particle_radius", RollingLever::particle_radius}};
const Choices<InsertKind> kInsertKinds{
    {"random", InsertKind::random}, {"lattice", InsertKind::lattice}, {"file", InsertKind::file}};
const Choices<WallKind> kWallKinds{{"plane", WallKind::plane},
                                   {"rectangle", WallKind::rectangle},
                                   {"polygon", WallKind::polygon},
                                   {"stl", WallKind::stl}};

const Keys kTopKeys{"simulation", "domain", "gravity",  "material", "contact",
                    "insert",     "wall",   "neighbor", "output",   "flume"};
const Keys kSimulationKeys{
    "time_step", "time_step_fraction", "max_time_step_fraction",  "duration",    "steps",
    "seed",      "max_velocity",       "characteristic_velocity", "warmup_steps"};
const Keys kMaterialKeys{"name", "density", "youngs_modulus", "poisson_ratio"};
const Keys kContactKeys{"materials",        "normal",   "normal_stiffness",   "tangential_stiffness",
                        "restitution",      "friction", "tangential_damping", "tensile_damping",
                        "tangential_frame", "rolling",  "rolling_friction",   "rolling_damping",
                        "rolling_lever"};
const Keys kInsertKeys{"name",   "kind",       "material",   "lo",       "hi",   "count", "solid_fraction",
                       "radius", "radius_min", "radius_max", "velocity", "seed", "path",  "fixed"};
const Keys kInsertFileKeys{"name", "kind", "material", "path", "fixed"};
const Keys kWallCommonKeys{"name", "kind", "material", "add_time", "remove_time"};
const Keys kWallPlaneKeys{"point", "normal"};
const Keys kWallRectangleKeys{"corner", "edge_a", "edge_b"};
const Keys kWallPolygonKeys{"vertices"};
const Keys kWallStlKeys{"path", "scale", "translate"};

// ---- tables -------------------------------------------------------------------------------------

/// With a [flume] the stages decide the run length, so neither duration nor steps is taken.
Simulation parse_simulation(const Reader& top, bool flume) {
  const Reader r(top.table("simulation"), "[simulation]");
  r.check_keys(kSimulationKeys);
  Simulation s;
  s.time_step = optional_positive(r, "time_step", " (s)");
  if (const auto v = r.real("max_time_step_fraction")) {
    expect(r, "max_time_step_fraction", *v > 0 && *v <= 0.5, "0 < max_time_step_fraction <= 0.5");
    s.max_time_step_fraction = *v;
  }
  if (const auto v = r.real("time_step_fraction")) {
    expect(r, "time_step_fraction", *v > 0 && *v <= s.max_time_step_fraction,
           fmt::format("0 < time_step_fraction <= max_time_step_fraction = {}",
                       show_real(s.max_time_step_fraction)));
    s.time_step_fraction = *v;
  } else if (s.time_step_fraction > s.max_time_step_fraction) {
    r.fail("max_time_step_fraction",
           fmt::format("max_time_step_fraction >= time_step_fraction = {} (the default; lower "
                       "time_step_fraction too)",
                       show_real(s.time_step_fraction)));
  }
  s.duration = r.real("duration");
  s.steps = r.integer("steps");
  if (flume) {
    for (const std::string_view key : {"duration", "steps", "warmup_steps"}) {
      if (r.has(key)) {
        r.error(fmt::format(
            "{} is given, but the [flume] stages set the run length (expected no {} with [flume]: "
            "use flume.run_after_impact and flume.max_flow_time)",
            key, key));
      }
    }
    if (const auto seed = optional_seed(r)) s.seed = *seed;
    set_positive(r, "max_velocity", " (m/s)", s.max_velocity);
    set_positive(r, "characteristic_velocity", " (m/s)", s.characteristic_velocity);
    return s;
  }
  if (s.duration && s.steps) {
    r.error(
        fmt::format("duration = {} and steps = {} are both given (expected exactly one of duration / steps)",
                    show_real(*s.duration), *s.steps));
  }
  if (!s.duration && !s.steps) {
    r.error("neither duration nor steps is given (expected exactly one of duration / steps)");
  }
  if (s.duration) expect(r, "duration", *s.duration > 0, "duration > 0 (s)");
  if (s.steps) expect(r, "steps", *s.steps > 0, "steps > 0");
  if (const auto w = r.integer("warmup_steps")) {
    expect(r, "warmup_steps", *w >= 0 && (!s.steps || *w < *s.steps), "0 <= warmup_steps < steps");
    s.warmup_steps = *w;
  }
  if (const auto seed = optional_seed(r)) s.seed = *seed;
  set_positive(r, "max_velocity", " (m/s)", s.max_velocity);
  set_positive(r, "characteristic_velocity", " (m/s)", s.characteristic_velocity);
  return s;
}

Domain parse_domain(const Reader& top) {
  const Reader r(top.table("domain"), "[domain]");
  r.check_keys({"lo", "hi", "periodic"});
  Domain d;
  d.lo = required_vec3(r, "lo", "an array of 3 numbers [x, y, z] in m");
  d.hi = required_vec3(r, "hi", "an array of 3 numbers [x, y, z] in m");
  for (int a = 0; a < 3; ++a) {
    if (!(d.lo[a] < d.hi[a])) {
      r.fail("hi", fmt::format("hi > lo = {} on every axis; {} is not", show_vec3(d.lo), "xyz"[a]));
    }
  }
  if (const auto p = r.bool3("periodic")) d.periodic = *p;
  return d;
}

Gravity parse_gravity(const Reader& top) {
  const Reader r(top.table("gravity"), "[gravity]");
  r.check_keys({"vector", "change"});
  Gravity g;
  if (const auto v = r.vec3("vector")) g.vector = *v;
  const toml::array* changes = r.table_array("change");
  for (std::size_t k = 0; changes && k < changes->size(); ++k) {
    const Reader c(changes->get(k)->as_table(), fmt::format("[gravity.change.{}]", k));
    c.check_keys({"time", "vector", "ramp_duration"});
    GravityChange ch;
    ch.time = required_real(c, "time", "time >= 0 in s");
    expect(c, "time", ch.time >= 0, "time >= 0 (s)");
    ch.vector = required_vec3(c, "vector", "an array of 3 numbers [x, y, z] in m/s^2");
    set_non_negative(c, "ramp_duration", ch.ramp_duration);
    if (k > 0) {
      const GravityChange& prev = g.changes.back();
      expect(c, "time", ch.time > prev.time,
             fmt::format("time > {} of [gravity.change.{}] (changes sorted by time)", show_real(prev.time),
                         k - 1));
      // The tolerance lets a change start exactly where the previous ramp ends although
      // 0.1 + 0.05 > 0.15 in floating point.
      const Real ramp_end = prev.time + prev.ramp_duration;
      expect(c, "time", ch.time >= ramp_end - 1e-12 * std::max(Real{1}, ramp_end),
             fmt::format("time >= {}, the end of the ramp of [gravity.change.{}] (ramps must not "
                         "overlap)",
                         show_real(ramp_end), k - 1));
    }
    g.changes.push_back(ch);
  }
  return g;
}

std::vector<Material> parse_materials(const Reader& top) {
  std::vector<Material> out;
  const toml::array* arr = top.table_array("material");
  for (std::size_t k = 0; arr && k < arr->size(); ++k) {
    const toml::table& t = *arr->get(k)->as_table();
    const Reader r(&t, element_location("material", t, k));
    r.check_keys(kMaterialKeys);
    Material m;
    m.name = required<std::string>(r, "name", "a non-empty string", &Reader::string);
    expect(r, "name", !m.name.empty(), "a non-empty string");
    for (std::size_t j = 0; j < out.size(); ++j) {
      expect(r, "name", out[j].name != m.name, fmt::format("a unique name; material {} already has it", j));
    }
    set_positive(r, "density", " (kg/m^3)", m.density);
    m.youngs_modulus = optional_positive(r, "youngs_modulus", " (Pa)");
    m.poisson_ratio = r.real("poisson_ratio");
    if (m.poisson_ratio) {
      expect(r, "poisson_ratio", *m.poisson_ratio > -1 && *m.poisson_ratio < 0.5, "-1 < poisson_ratio < 0.5");
    }
    out.push_back(m);
  }
  return out;
}

/// Both materials declared, the unordered pair given once.
void check_contact_pair(const Reader& r, const ContactPair& c, const std::vector<ContactPair>& out,
                        const std::vector<Material>& materials) {
  Keys names;
  for (const auto& m : materials) names.push_back(m.name);
  for (const std::string& name : {c.material_a, c.material_b}) {
    if (find_material(materials, name)) continue;
    std::string expected = fmt::format("declared material names; '{}' is not declared", name);
    if (const auto s = detail::closest(name, names)) expected += fmt::format(" (did you mean '{}'?)", *s);
    r.fail("materials", expected);
  }
  for (const auto& prev : out) {
    const bool same = (prev.material_a == c.material_a && prev.material_b == c.material_b) ||
                      (prev.material_a == c.material_b && prev.material_b == c.material_a);
    expect(r, "materials", !same,
           fmt::format("each unordered pair once; [contact.{}-{}] already gives it", prev.material_a,
                       prev.material_b));
  }
}

/// The contact law's keys: normal, tangential and rolling models and their parameters.
void parse_contact_law(const Reader& r, ContactPair& c) {
  if (const auto v = r.choice("normal", kNormalModels)) c.normal = *v;
  c.normal_stiffness = optional_positive(r, "normal_stiffness", " (N/m)");
  c.tangential_stiffness = optional_positive(r, "tangential_stiffness", " (N/m)");
  if (const auto v = r.real("restitution")) {
    expect(r, "restitution", *v > 0 && *v <= 1, "0 < restitution <= 1");
    c.restitution = *v;
  }
  set_non_negative(r, "friction", c.friction);
  if (const auto v = r.boolean("tangential_damping")) c.tangential_damping = *v;
  if (const auto v = r.boolean("tensile_damping")) c.tensile_damping = *v;
  if (const auto v = r.choice("tangential_frame", kFrames)) c.tangential_frame = *v;
  if (const auto v = r.choice("rolling", kRolling)) c.rolling = *v;
  set_non_negative(r, "rolling_friction", c.rolling_friction);
  set_non_negative(r, "rolling_damping", c.rolling_damping);
  if (const auto v = r.choice("rolling_lever", kLevers)) c.rolling_lever = *v;
  // The rolling keys act only through a rolling model: given without one they would be ignored.
  if (c.rolling == RollingModel::none) {
    const auto refuse = [&](const char* key) {
      r.fail(key, fmt::format("rolling = \"cdt\", \"epsd\" or \"epsd_projected\" with {} (rolling = \"none\" "
                              "ignores it; set a "
                              "rolling model or remove {})",
                              key, key));
    };
    if (r.has("rolling_friction") && c.rolling_friction != 0) refuse("rolling_friction");
    if (r.has("rolling_damping") && c.rolling_damping != 0) refuse("rolling_damping");
    if (c.rolling_lever != ContactPair{}.rolling_lever) refuse("rolling_lever");
  }
}

/// Without an explicit stiffness both laws derive it from the elastic moduli of both materials.
void check_contact_moduli(const Reader& r, const ContactPair& c, const std::vector<Material>& materials) {
  if (!c.normal_stiffness) {
    for (const std::string& name : {c.material_a, c.material_b}) {
      const Material& m = *find_material(materials, name);
      const char* absent = !m.youngs_modulus  ? "youngs_modulus"
                           : !m.poisson_ratio ? "poisson_ratio"
                                              : nullptr;
      if (absent) {
        r.error(
            fmt::format("normal = {} without normal_stiffness needs youngs_modulus and poisson_ratio on "
                        "both materials; [material.{}] has no {} (expected normal_stiffness > 0 or both "
                        "moduli)",
                        quote(to_string(c.normal)), name, absent));
      }
    }
  }
}

std::vector<ContactPair> parse_contacts(const Reader& top, const std::vector<Material>& materials) {
  std::vector<ContactPair> out;
  const toml::array* arr = top.table_array("contact");
  for (std::size_t k = 0; arr && k < arr->size(); ++k) {
    const toml::table& t = *arr->get(k)->as_table();
    // The location names the pair when `materials` is readable.
    std::string location = fmt::format("[contact.{}]", k);
    const auto* mats = t["materials"].as_array();
    const bool pair_ok = mats && mats->size() == 2 && mats->get(0)->is_string() && mats->get(1)->is_string();
    if (pair_ok) {
      location = fmt::format("[contact.{}-{}]", *mats->get(0)->value<std::string_view>(),
                             *mats->get(1)->value<std::string_view>());
    }
    const Reader r(&t, location);
    r.check_keys(kContactKeys);
    const std::string_view pair_expected = "an array of 2 material names [\"a\", \"b\"]";
    if (!r.has("materials")) r.missing("materials", pair_expected);
    expect(r, "materials", pair_ok, pair_expected);
    ContactPair c;
    c.material_a = *mats->get(0)->value<std::string>();
    c.material_b = *mats->get(1)->value<std::string>();
    check_contact_pair(r, c, out, materials);
    parse_contact_law(r, c);
    check_contact_moduli(r, c, materials);
    out.push_back(c);
  }
  return out;
}

void parse_radius(const Reader& r, Insert& in) {
  const auto radius = r.real("radius");
  in.radius_min = r.real("radius_min");
  in.radius_max = r.real("radius_max");
  if (radius && (in.radius_min || in.radius_max)) {
    r.error(
        fmt::format("radius = {} and radius_min/radius_max are both given (expected either "
                    "radius, or radius_min and radius_max)",
                    show_real(*radius)));
  }
  if (radius) {
    expect(r, "radius", *radius > 0, "radius > 0 (m)");
    in.radius = *radius;
    return;
  }
  if (!in.radius_min && !in.radius_max) {
    r.missing("radius", "radius > 0 in m, or radius_min and radius_max");
  }
  if (!in.radius_max) r.missing("radius_max", "radius_max >= radius_min when radius_min is given");
  if (!in.radius_min) r.missing("radius_min", "0 < radius_min <= radius_max when radius_max is given");
  expect(r, "radius_min", *in.radius_min > 0, "radius_min > 0 (m)");
  expect(r, "radius_max", *in.radius_max >= *in.radius_min,
         fmt::format("radius_max >= radius_min = {}", show_real(*in.radius_min)));
}

void parse_region(const Reader& r, const Domain& domain, Insert& in) {
  in.lo = required_vec3(r, "lo", "an array of 3 numbers [x, y, z] in m");
  in.hi = required_vec3(r, "hi", "an array of 3 numbers [x, y, z] in m");
  for (int a = 0; a < 3; ++a) {
    if (!(in.lo[a] < in.hi[a])) {
      r.fail("hi", fmt::format("hi > lo = {} on every axis; {} is not", show_vec3(in.lo), "xyz"[a]));
    }
  }
  const std::string box =
      fmt::format("inside the domain {} .. {}", show_vec3(domain.lo), show_vec3(domain.hi));
  for (int a = 0; a < 3; ++a) {
    if (in.lo[a] < domain.lo[a]) r.fail("lo", fmt::format("{}; {} is below", box, "xyz"[a]));
    if (in.hi[a] > domain.hi[a]) r.fail("hi", fmt::format("{}; {} is above", box, "xyz"[a]));
  }
}

std::vector<Insert> parse_inserts(const Reader& top, const std::vector<Material>& materials,
                                  const Domain& domain, const std::string& base_dir) {
  std::vector<Insert> out;
  const toml::array* arr = top.table_array("insert");
  for (std::size_t k = 0; arr && k < arr->size(); ++k) {
    const toml::table& t = *arr->get(k)->as_table();
    Insert in;
    in.name = fmt::format("insert{}", k);
    if (const auto name = t["name"].value<std::string>(); name && !name->empty()) in.name = *name;
    const Reader r(&t, fmt::format("[insert.{}]", in.name));
    r.check_keys(kInsertKeys);
    if (const auto name = r.string("name")) expect(r, "name", !name->empty(), "a non-empty string");
    for (std::size_t j = 0; j < out.size(); ++j) {
      if (out[j].name != in.name) continue;
      if (r.has("name")) r.fail("name", fmt::format("a unique name; insert {} already has it", j));
      r.error(
          fmt::format("default name {} is taken by insert {} (expected unique insert names; "
                      "give this one a name)",
                      quote(in.name), j));
    }
    if (const auto v = r.choice("kind", kInsertKinds)) in.kind = *v;
    const bool from_file = in.kind == InsertKind::file;
    Keys kind_keys = kInsertFileKeys;
    if (!from_file) {
      kind_keys = kInsertKeys;
      kind_keys.erase(std::find(kind_keys.begin(), kind_keys.end(), "path"));
    }
    check_kind_keys(r, t, to_string(in.kind), kind_keys);
    in.material = declared_material(r, materials);
    if (from_file) {
      in.path = existing_path(r, base_dir);
    } else {
      parse_region(r, domain, in);
      in.count = r.integer("count");
      in.solid_fraction = r.real("solid_fraction");
      if (in.count && in.solid_fraction) {
        r.error(
            fmt::format("count = {} and solid_fraction = {} are both given (expected exactly "
                        "one of count / solid_fraction)",
                        *in.count, show_real(*in.solid_fraction)));
      }
      if (!in.count && !in.solid_fraction) {
        r.error(
            "neither count nor solid_fraction is given (expected exactly one of count / "
            "solid_fraction)");
      }
      if (in.count)
        expect(r, "count", *in.count > 0 && *in.count <= kMaxParticles,
               fmt::format("0 < count <= {}", kMaxParticles));
      if (in.solid_fraction) {
        const Real phi_max = in.kind == InsertKind::random ? kRandomFillMax : 0.74;
        expect(r, "solid_fraction", *in.solid_fraction > 0 && *in.solid_fraction <= phi_max,
               fmt::format("0 < solid_fraction <= {} for kind = {}", show_real(phi_max),
                           quote(to_string(in.kind))));
      }
      parse_radius(r, in);
      // A periodic length must hold a particle and its image apart (System::setup checks the
      // whole bound with the skin); said here, it names the cause instead of an empty region.
      const Real rmax = in.radius_max.value_or(in.radius);
      for (int a = 0; a < 3; ++a)
        if (domain.periodic[a] && domain.hi[a] - domain.lo[a] < 4 * rmax)
          r.fail("radius", fmt::format("a radius that fits the [domain]'s periodic length along {} ({} m): "
                                       "a periodic length must be at least 2 * (2 * largest radius + skin), "
                                       "more than {} m for radius {} m",
                                       "xyz"[a], show_real(domain.hi[a] - domain.lo[a]), show_real(4 * rmax),
                                       show_real(rmax)));
      if (const auto v = r.vec3("velocity")) in.velocity = *v;
      in.seed = optional_seed(r);
    }
    if (const auto v = r.boolean("fixed")) in.fixed = *v;
    out.push_back(in);
  }
  return out;
}

void check_polygon(const Reader& r, const std::vector<Vec3>& v) {
  const std::size_t n = v.size();
  expect(r, "vertices", n >= 3, "at least 3 vertices");
  Vec3 lo = v[0], hi = v[0];
  for (const auto& p : v) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
  const Real size = norm(hi - lo);
  Vec3 area;  // Newell's method: twice the vector area, along the normal of the winding
  for (std::size_t i = 0; i < n; ++i) area += cross(v[i], v[(i + 1) % n]);
  for (std::size_t i = 0; i < n; ++i) {
    expect(r, "vertices", norm(v[(i + 1) % n] - v[i]) > 1e-12 * size,
           fmt::format("distinct consecutive vertices; vertices {} and {} coincide", i, (i + 1) % n));
  }
  expect(r, "vertices", norm(area) > 1e-12 * size * size, "a polygon with non-zero area");
  const Vec3 normal = area / norm(area);
  Vec3 centroid;
  for (const auto& p : v) centroid += p / static_cast<Real>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Real off = std::abs(dot(normal, v[i] - centroid));
    expect(r, "vertices", off <= 1e-9 * size,
           fmt::format("planar vertices (within 1e-9 of the polygon size); vertex {} is {} m off "
                       "the plane",
                       i, fmt::format("{:.3g}", off)));
  }
  // Convex: every turn has the sense of the winding, and the turns add up to one revolution.
  Real turning = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 e1 = v[i] - v[(i + n - 1) % n];
    const Vec3 e2 = v[(i + 1) % n] - v[i];
    const Real s = dot(normal, cross(e1, e2));
    expect(r, "vertices", s >= -1e-9 * norm(e1) * norm(e2),
           fmt::format("a convex polygon; the turn at vertex {} goes the other way", i));
    turning += std::atan2(s, dot(e1, e2));
  }
  expect(r, "vertices", std::abs(turning - 2 * std::numbers::pi) < 1e-6,
         "a convex polygon; the outline crosses itself");
}

void parse_wall_shape(const Reader& r, Wall& w, const std::string& base_dir) {
  const std::string_view point = "an array of 3 numbers [x, y, z] in m";
  switch (w.kind) {
    case WallKind::plane:
      w.point = required_vec3(r, "point", point);
      w.normal = required_vec3(r, "normal", "a non-zero vector [x, y, z]");
      expect(r, "normal", norm(w.normal) > 0, "a non-zero vector (|normal| > 0)");
      break;
    case WallKind::rectangle: {
      w.corner = required_vec3(r, "corner", point);
      w.edge_a = required_vec3(r, "edge_a", "a non-zero vector [x, y, z] in m");
      w.edge_b = required_vec3(r, "edge_b", "a non-zero vector [x, y, z] in m");
      const Real a = norm(w.edge_a), b = norm(w.edge_b);
      expect(r, "edge_a", a > 0, "a non-zero vector");
      expect(r, "edge_b", b > 0, "a non-zero vector");
      const Real cosine = dot(w.edge_a, w.edge_b) / (a * b);
      if (std::abs(cosine) > 1e-9) {
        r.error(
            fmt::format("edge_a = {} and edge_b = {} are not perpendicular (expected |cos| <= "
                        "1e-9 between them; it is {})",
                        show_vec3(w.edge_a), show_vec3(w.edge_b), fmt::format("{:.3g}", cosine)));
      }
      break;
    }
    case WallKind::polygon:
      w.vertices =
          required<std::vector<Vec3>>(r, "vertices", "an array of >= 3 [x, y, z] points", &Reader::vec3_list);
      check_polygon(r, w.vertices);
      break;
    case WallKind::stl:
      w.path = existing_path(r, base_dir);
      set_positive(r, "scale", "", w.scale);
      if (const auto v = r.vec3("translate")) w.translate = *v;
      break;
  }
}

std::vector<Wall> parse_walls(const Reader& top, const std::vector<Material>& materials,
                              const std::string& base_dir) {
  std::vector<Wall> out;
  const toml::array* arr = top.table_array("wall");
  Keys all = kWallCommonKeys;
  for (const Keys* ks : {&kWallPlaneKeys, &kWallRectangleKeys, &kWallPolygonKeys, &kWallStlKeys}) {
    all.insert(all.end(), ks->begin(), ks->end());
  }
  for (std::size_t k = 0; arr && k < arr->size(); ++k) {
    const toml::table& t = *arr->get(k)->as_table();
    const Reader r(&t, element_location("wall", t, k));
    r.check_keys(all);
    Wall w;
    w.name = required<std::string>(r, "name", "a non-empty string", &Reader::string);
    expect(r, "name", !w.name.empty(), "a non-empty string");
    for (std::size_t j = 0; j < out.size(); ++j) {
      expect(r, "name", out[j].name != w.name, fmt::format("a unique name; wall {} already has it", j));
    }
    if (const auto v = r.choice("kind", kWallKinds)) w.kind = *v;
    const Keys* shape = w.kind == WallKind::plane       ? &kWallPlaneKeys
                        : w.kind == WallKind::rectangle ? &kWallRectangleKeys
                        : w.kind == WallKind::polygon   ? &kWallPolygonKeys
                                                        : &kWallStlKeys;
    Keys kind_keys = kWallCommonKeys;
    kind_keys.insert(kind_keys.end(), shape->begin(), shape->end());
    check_kind_keys(r, t, to_string(w.kind), kind_keys);
    w.material = declared_material(r, materials);
    parse_wall_shape(r, w, base_dir);
    w.add_time = r.real("add_time");
    if (w.add_time) expect(r, "add_time", *w.add_time >= 0, "add_time >= 0 (s)");
    w.remove_time = r.real("remove_time");
    if (w.remove_time) {
      expect(r, "remove_time", *w.remove_time >= 0, "remove_time >= 0 (s)");
      if (w.add_time) {
        expect(r, "remove_time", *w.remove_time > *w.add_time,
               fmt::format("remove_time > add_time = {}", show_real(*w.add_time)));
      }
    }
    out.push_back(w);
  }
  return out;
}

Neighbor parse_neighbor(const Reader& top) {
  const Reader r(top.table("neighbor"), "[neighbor]");
  r.check_keys({"skin", "sort_every", "balance_every", "balance_threshold"});
  Neighbor nb;
  nb.skin = optional_positive(r, "skin", " (m)");
  if (const auto v = r.integer("sort_every")) {
    expect(r, "sort_every", *v >= 0 && *v <= INT_MAX, "0 <= sort_every <= 2147483647 (0: never)");
    nb.sort_every = static_cast<int>(*v);
  }
  if (const auto v = r.integer("balance_every")) {
    expect(r, "balance_every", *v >= 0, "balance_every >= 0 (steps; 0: the cuts never move)");
    nb.balance_every = *v;
  }
  if (const auto v = r.real("balance_threshold")) {
    expect(r, "balance_threshold", *v >= 1 && std::isfinite(*v),
           "balance_threshold >= 1 (the busiest rank's work over the mean that moves the cuts)");
    nb.balance_threshold = *v;
  }
  return nb;
}

Output parse_output(const Reader& top) {
  const Reader r(top.table("output"), "[output]");
  r.check_keys({"interval", "vtk_interval", "write_final_state"});
  Output o;
  set_positive(r, "interval", " (s)", o.interval);
  if (const auto v = r.real("vtk_interval")) {
    expect(r, "vtk_interval", *v >= 0, "vtk_interval >= 0 (s; 0: no snapshots)");
    o.vtk_interval = v;
  }
  if (const auto v = r.boolean("write_final_state")) o.write_final_state = *v;
  return o;
}

/// Every pair of particle materials, and every particle-wall pair, needs a [[contact]].
void check_contact_coverage(const RunConfig& cfg) {
  struct User {
    std::string material, who;
  };
  std::vector<User> particles, walls;
  for (const auto& in : cfg.inserts) {
    if (std::none_of(particles.begin(), particles.end(),
                     [&](const User& u) { return u.material == in.material; })) {
      particles.push_back({in.material, fmt::format("insert '{}'", in.name)});
    }
  }
  for (const auto& w : cfg.walls) {
    if (std::none_of(walls.begin(), walls.end(), [&](const User& u) { return u.material == w.material; })) {
      walls.push_back({w.material, fmt::format("wall '{}'", w.name)});
    }
  }
  const auto need = [&](const User& a, const User& b) {
    for (const auto& c : cfg.contacts) {
      if ((c.material_a == a.material && c.material_b == b.material) ||
          (c.material_a == b.material && c.material_b == a.material)) {
        return;
      }
    }
    const std::string users = &a == &b ? a.who : fmt::format("{} and {}", a.who, b.who);
    throw ConfigError(
        fmt::format("[contact] missing pair {}-{}, needed by {} (expected a [[contact]] with materials = "
                    "[{}, {}])",
                    a.material, b.material, users, quote(a.material), quote(b.material)));
  };
  for (std::size_t i = 0; i < particles.size(); ++i) {
    for (std::size_t j = i; j < particles.size(); ++j) need(particles[i], particles[j]);
  }
  for (const auto& p : particles) {
    for (const auto& w : walls) need(p, w);
  }
}

RunConfig parse_root(const toml::table& root, const std::string& base_dir) {
  const Reader top(&root, "");
  top.check_keys(kTopKeys);
  RunConfig cfg;
  const bool flume = top.has("flume");
  cfg.simulation = parse_simulation(top, flume);
  cfg.materials = parse_materials(top);
  cfg.contacts = parse_contacts(top, cfg.materials);
  if (flume) {
    for (const std::string_view key : {"domain", "gravity", "insert", "wall"}) {
      if (top.has(key)) {
        throw ConfigError(
            fmt::format("[{}] is given together with [flume] (expected no [{}]: the flume builds its domain, "
                        "gravity, particles and walls from the [flume] keys, see docs/flume.md)",
                        key, key));
      }
    }
    cfg.flume = parse_flume(top, cfg.materials, base_dir);
    // The contact coverage check below sees the flume's one particle and one wall material.
    Insert bed;
    bed.name = "flume";
    bed.material = cfg.flume->material;
    Wall walls;
    walls.name = "flume";
    walls.material = cfg.flume->wall_material;
    RunConfig coverage = cfg;
    coverage.inserts = {bed};
    coverage.walls = {walls};
    check_contact_coverage(coverage);
    cfg.neighbor = parse_neighbor(top);
    cfg.output = parse_output(top);
    return cfg;
  }
  cfg.domain = parse_domain(top);
  cfg.gravity = parse_gravity(top);
  cfg.inserts = parse_inserts(top, cfg.materials, cfg.domain, base_dir);
  cfg.walls = parse_walls(top, cfg.materials, base_dir);
  cfg.neighbor = parse_neighbor(top);
  cfg.output = parse_output(top);
  for (const auto& in : cfg.inserts) {
    const Material& m = *find_material(cfg.materials, in.material);
    if (!(m.density > 0)) {
      Reader(nullptr, fmt::format("[material.{}]", m.name))
          .missing("density", fmt::format("density > 0 in kg/m^3: insert '{}' uses this material", in.name));
    }
  }
  check_contact_coverage(cfg);
  return cfg;
}

}  // namespace

RunConfig load_config_string(std::string_view toml_text, std::string_view source_name,
                             const std::string& base_dir, const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(toml_text, std::string(source_name));
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}:{}: TOML syntax error: {}", source_name, e.source().begin.line,
                                  e.source().begin.column, e.description()));
  }
  for (const auto& ov : overrides) detail::apply_override(root, ov);
  RunConfig cfg = parse_root(root, base_dir);
  cfg.source = std::string(source_name);
  return cfg;
}

RunConfig load_config_file(const std::string& path, const std::vector<std::string>& overrides) {
  std::string text;
  try {
    text = read_input_file(path, "config file", kMaxTextInputBytes);
  } catch (const InputError& e) {
    throw ConfigError(e.what());
  }
  const fs::path dir = fs::path(path).parent_path();
  return load_config_string(text, path, dir.empty() ? fs::path(".").string() : dir.string(), overrides);
}

}  // namespace talus::config
