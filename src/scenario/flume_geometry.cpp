#include "scenario/flume_geometry.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "core/error.hpp"

namespace talus {

namespace {
constexpr Real kDeg = std::numbers::pi / 180.0;
}

std::string deflector_keys(const config::Flume& f) {
  if (f.deflector_length) return fmt::format("deflector_length = {}", *f.deflector_length);
  if (f.deflector_horizontal_length)
    return fmt::format("deflector_horizontal_length = {}", *f.deflector_horizontal_length);
  return fmt::format("effective_height = {}", f.effective_height.value_or(0));
}

Real height_above_base(const FlumeGeometry& g, const SidePoint& p) {
  // Walking down along -up from p reaches z = 0 after p.z / up.z.
  return p.z / g.up.z;
}

FlumeGeometry derive_flume_geometry(const config::Flume& f) {
  FlumeGeometry g;
  g.slope = f.slope_deg * kDeg;
  const bool vertical = f.barrier_orientation == config::BarrierOrientation::vertical;
  // Gravity on the tilted channel is g (sin theta, 0, -cos theta) in bed coordinates, so "up"
  // (against gravity) is (-sin theta, 0, cos theta) and the horizontal pointing upstream is
  // (-cos theta, 0, -sin theta). A bed-normal barrier uses the bed axes instead.
  const Real s = std::sin(g.slope), c = std::cos(g.slope);
  g.up = vertical ? Vec3{-s, 0, c} : Vec3{0, 0, 1};
  g.upstream = vertical ? Vec3{-c, 0, -s} : Vec3{-1, 0, 0};
  g.normal = -g.upstream;
  // R_c = B + l cos(alpha) - L tan(theta) for a vertical barrier (docs/ng2017.md); along the bed
  // normal the base does not rise under the tip, so the last term drops out.
  const Real tan_theta = vertical ? std::tan(g.slope) : 0.0;
  g.B = f.barrier_height;
  g.has_deflector = f.deflector_angle_deg.has_value();
  if (g.has_deflector) {
    g.alpha_deg = *f.deflector_angle_deg;
    const Real a = g.alpha_deg * kDeg;
    // At alpha = 90 deg, cos is 6e-17, not 0: keep the exact zero so R_c of an orthogonal plate
    // is B - L tan(theta) to the last bit.
    const Real ca = g.alpha_deg == 90 ? 0.0 : std::cos(a), sa = std::sin(a);
    if (f.deflector_length) {
      g.l = *f.deflector_length;
    } else if (f.deflector_horizontal_length) {
      g.l = *f.deflector_horizontal_length / sa;
    } else {
      // R_c = B + l (cos alpha - sin alpha tan theta)  =>  l = (R_c - B) / (cos alpha - sin alpha tan theta)
      const Real per_length = ca - sa * tan_theta;
      const Real rc = *f.effective_height;
      const Real l = std::abs(per_length) > 1e-9 ? (rc - g.B) / per_length : -1.0;
      if (!(l > 0)) {
        throw ConfigError(fmt::format(
            "[flume] effective_height = {} with barrier_height = {} and deflector_angle_deg = {} "
            "(expected a reachable effective height: R_c = B + l (cos alpha - sin alpha tan theta) "
            "with l > 0; here cos alpha - sin alpha tan theta = {:.4g}, so R_c must be {} B)",
            rc, g.B, g.alpha_deg, per_length, per_length > 0 ? "above" : "below"));
      }
      g.l = l;
    }
    g.L = g.l * sa;
    g.Rc = g.B + g.l * ca - g.L * tan_theta;
    g.highest = g.B + g.l * ca;
  } else {
    g.Rc = g.B;
    g.highest = g.B;
  }
  g.foot = {f.gate_to_barrier, 0};
  g.top = {g.foot.x + g.B * g.up.x, g.B * g.up.z};
  const Real a = g.alpha_deg * kDeg;
  const Vec3 along = g.alpha_deg == 90 ? g.upstream : g.up * std::cos(a) + g.upstream * std::sin(a);
  g.tip = {g.top.x + g.l * along.x, g.top.z + g.l * along.z};
  if (g.has_deflector && !(g.Rc > 0)) {
    throw ConfigError(fmt::format(
        "[flume] the deflector tip ends {:.4g} m below the channel base ({}, deflector_angle_deg = "
        "{}, barrier_height = {}: R_c = B + l cos alpha - L tan theta = {:.4g} m with l = {:.4g} m; "
        "expected R_c > 0: a shorter or steeper deflector, or a taller barrier)",
        -g.Rc, deflector_keys(f), g.alpha_deg, g.B, g.Rc, g.l));
  }
  return g;
}

}  // namespace talus
