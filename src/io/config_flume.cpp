// Parsing of the [flume] table: types, ranges and the choice among the deflector keys. Checks that
// need the derived geometry (tip upstream of the gate, regions outside the channel, hopper too
// small) run in scenario/flume.cpp when the flume is planned, still before any step.
#include <fmt/format.h>

#include <algorithm>

#include "core/error.hpp"
#include "io/config_parse.hpp"

namespace talus::config::detail {

namespace {

const Keys kFlumeKeys{"material",
                      "wall_material",
                      "particles",
                      "radius",
                      "slope_deg",
                      "gravity",
                      "width",
                      "hopper_length",
                      "hopper_volume",
                      "gate_to_barrier",
                      "channel_after_barrier",
                      "barrier_height",
                      "barrier_orientation",
                      "deflector_angle_deg",
                      "deflector_length",
                      "deflector_horizontal_length",
                      "effective_height",
                      "fill_solid_fraction",
                      "fill_friction",
                      "fill_rolling_friction",
                      "settle_ke_per_particle",
                      "settle_max_time",
                      "tilt_duration",
                      "tilt_hold",
                      "run_after_impact",
                      "max_flow_time",
                      "flow_duration",
                      "settled_state",
                      "region_u_length",
                      "region_u_offset",
                      "region_d_length",
                      "region_d_offset",
                      "front_fraction",
                      "depth_solid_fraction",
                      "deadzone_speed",
                      "deadzone_times",
                      "picture_times",
                      "animation_interval",
                      "stations",
                      "plots"};

const std::vector<std::pair<std::string_view, BarrierOrientation>> kOrientations{
    {"vertical", BarrierOrientation::vertical}, {"bed_normal", BarrierOrientation::bed_normal}};

/// A fraction in (0, hi].
void set_fraction(const Reader& r, std::string_view key, Real hi, Real& out) {
  if (const auto v = r.real(key)) {
    expect(r, key, *v > 0 && *v <= hi, fmt::format("0 < {} <= {}", key, show_real(hi)));
    out = *v;
  }
}

/// Times after gate removal: each >= 0, increasing.
std::vector<Real> times_after_release(const Reader& r, std::string_view key) {
  const auto v = r.real_list(key);
  if (!v) return {};
  for (std::size_t k = 0; k < v->size(); ++k) {
    expect(r, key, (*v)[k] >= 0,
           fmt::format("times >= 0 s after the gate is removed; element {} is negative", k));
    if (k > 0) {
      expect(r, key, (*v)[k] > (*v)[k - 1],
             fmt::format("increasing times; element {} is not after element {}", k, k - 1));
    }
  }
  return *v;
}

/// Distances upstream of the barrier foot, each > 0 and none twice (where each lies on the channel
/// is checked against the geometry when the flume is planned).
std::vector<Real> station_distances(const Reader& r) {
  const auto v = r.real_list("stations");
  if (!v) return {};
  for (std::size_t k = 0; k < v->size(); ++k) {
    expect(r, "stations", (*v)[k] > 0,
           fmt::format("distances > 0 m upstream of the barrier foot; element {} is not", k));
    for (std::size_t j = 0; j < k; ++j)
      expect(r, "stations", (*v)[j] != (*v)[k],
             fmt::format("distinct distances; elements {} and {} are equal", j, k));
  }
  return *v;
}

void parse_deflector(const Reader& r, Flume& f) {
  f.deflector_angle_deg = r.real("deflector_angle_deg");
  f.deflector_length = optional_positive(r, "deflector_length", " (m)");
  f.deflector_horizontal_length = optional_positive(r, "deflector_horizontal_length", " (m)");
  f.effective_height = optional_positive(r, "effective_height", " (m)");
  std::vector<std::string> given;
  if (f.deflector_length)
    given.push_back(fmt::format("deflector_length = {}", show_real(*f.deflector_length)));
  if (f.deflector_horizontal_length)
    given.push_back(
        fmt::format("deflector_horizontal_length = {}", show_real(*f.deflector_horizontal_length)));
  if (f.effective_height)
    given.push_back(fmt::format("effective_height = {}", show_real(*f.effective_height)));
  if (given.size() > 1) {
    std::string both = given[0];
    for (std::size_t k = 1; k < given.size(); ++k)
      both += (k + 1 == given.size() ? " and " : ", ") + given[k];
    r.error(
        fmt::format("{} are given (expected at most one of deflector_length (l), deflector_horizontal_length "
                    "(L) and effective_height (R_c): the others follow from it, docs/flume.md)",
                    both));
  }
  if (f.deflector_angle_deg) {
    const Real a = *f.deflector_angle_deg;
    expect(r, "deflector_angle_deg", a > 0 && a <= 90,
           "0 < deflector_angle_deg <= 90 (degrees from the barrier; 90 = orthogonal plate)");
    if (given.empty()) {
      r.error(
          fmt::format("deflector_angle_deg = {} is given without a deflector size (expected one of "
                      "deflector_length, deflector_horizontal_length or effective_height; no deflector keys "
                      "at all for a control barrier)",
                      show_real(a)));
    }
  } else if (!given.empty()) {
    r.error(
        fmt::format("{} is given without deflector_angle_deg (expected deflector_angle_deg in (0, 90] with "
                    "it, or no deflector keys for a control barrier)",
                    given[0]));
  }
}

}  // namespace

Flume parse_flume(const Reader& top, const std::vector<Material>& materials, const std::string& base_dir) {
  const Reader r(top.table("flume"), "[flume]");
  r.check_keys(kFlumeKeys);
  Flume f;
  f.material = declared_material(r, materials);
  if (!(find_material(materials, f.material)->density > 0)) {
    r.fail("material", fmt::format("a material with density > 0; [material.{}] has no density", f.material));
  }
  f.wall_material =
      required<std::string>(r, "wall_material", "the name of a declared [[material]]", &Reader::string);
  if (!find_material(materials, f.wall_material)) {
    Keys names;
    for (const auto& m : materials) names.push_back(m.name);
    r.fail("wall_material", fmt::format("a declared material: {}", join(names)));
  }
  if (const auto n = r.integer("particles")) {
    expect(r, "particles", *n > 0 && *n <= kMaxParticles, fmt::format("0 < particles <= {}", kMaxParticles));
    f.particles = *n;
  }
  set_positive(r, "radius", " (m)", f.radius);
  if (const auto v = r.real("slope_deg")) {
    expect(r, "slope_deg", *v >= 0 && *v < 90, "0 <= slope_deg < 90 (degrees)");
    f.slope_deg = *v;
  }
  set_positive(r, "gravity", " (m/s^2, the magnitude)", f.gravity);
  set_positive(r, "width", " (m)", f.width);
  set_positive(r, "hopper_length", " (m)", f.hopper_length);
  f.hopper_volume = optional_positive(r, "hopper_volume", " (m^3)");
  set_positive(r, "gate_to_barrier", " (m)", f.gate_to_barrier);
  set_positive(r, "channel_after_barrier", " (m)", f.channel_after_barrier);
  set_positive(r, "barrier_height", " (m, the barrier height B)", f.barrier_height);
  if (const auto v = r.choice("barrier_orientation", kOrientations)) f.barrier_orientation = *v;
  parse_deflector(r, f);

  set_fraction(r, "fill_solid_fraction", 0.4, f.fill_solid_fraction);
  if (const auto v = r.real("fill_friction")) {
    expect(r, "fill_friction", *v >= 0, "fill_friction >= 0 (Coulomb mu while filling)");
    f.fill_friction = v;
  }
  if (const auto v = r.real("fill_rolling_friction")) {
    expect(r, "fill_rolling_friction", *v >= 0, "fill_rolling_friction >= 0");
    f.fill_rolling_friction = v;
  }
  set_positive(r, "settle_ke_per_particle", " (J)", f.settle_ke_per_particle);
  set_positive(r, "settle_max_time", " (s)", f.settle_max_time);
  set_non_negative(r, "tilt_duration", f.tilt_duration);
  set_non_negative(r, "tilt_hold", f.tilt_hold);
  set_positive(r, "run_after_impact", " (s)", f.run_after_impact);
  set_positive(r, "max_flow_time", " (s after the gate is removed)", f.max_flow_time);
  f.flow_duration = optional_positive(r, "flow_duration", " (s after the gate is removed)");
  if (r.has("settled_state")) f.settled_state = existing_path_key(r, "settled_state", base_dir);

  f.region_u_length = optional_positive(r, "region_u_length", " (m)");
  set_non_negative(r, "region_u_offset", f.region_u_offset);
  f.region_d_length = optional_positive(r, "region_d_length", " (m)");
  set_non_negative(r, "region_d_offset", f.region_d_offset);
  set_fraction(r, "front_fraction", 0.5, f.front_fraction);
  set_fraction(r, "depth_solid_fraction", 0.74, f.depth_solid_fraction);
  set_positive(r, "deadzone_speed", " (m/s)", f.deadzone_speed);
  f.deadzone_times = times_after_release(r, "deadzone_times");
  f.picture_times = times_after_release(r, "picture_times");
  set_non_negative(r, "animation_interval", f.animation_interval);
  f.stations = station_distances(r);
  if (const auto v = r.boolean("plots")) f.plots = *v;
  return f;
}

}  // namespace talus::config::detail
