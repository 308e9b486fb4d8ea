#include "core/gravity.hpp"

#include <algorithm>
#include <cmath>

namespace talus {

GravitySchedule::GravitySchedule(const Vec3& initial, std::vector<GravityChange> changes)
    : initial_(initial), changes_(std::move(changes)) {
  std::stable_sort(changes_.begin(), changes_.end(),
                   [](const GravityChange& a, const GravityChange& b) { return a.time < b.time; });
}

namespace {
// Rotates a towards b by fraction s of the angle between them (slerp), magnitude interpolated.
Vec3 turn(const Vec3& a, const Vec3& b, Real s) {
  const Real la = norm(a), lb = norm(b);
  if (la == 0 || lb == 0) return a * (1 - s) + b * s;
  const Vec3 ua = a / la, ub = b / lb;
  const Real c = std::clamp(dot(ua, ub), Real(-1), Real(1));
  const Real angle = std::acos(c);
  Vec3 dir;
  if (angle < 1e-12) {
    dir = ua;
  } else {
    const Real sa = std::sin(angle);
    dir = ua * (std::sin((1 - s) * angle) / sa) + ub * (std::sin(s * angle) / sa);
  }
  return dir * (la + (lb - la) * s);
}
}  // namespace

Vec3 GravitySchedule::at(Real t) const {
  Vec3 g = initial_;
  for (const auto& c : changes_) {
    if (t < c.time) break;
    if (c.ramp_duration > 0 && t < c.time + c.ramp_duration)
      return turn(g, c.vector, (t - c.time) / c.ramp_duration);
    g = c.vector;
  }
  return g;
}

bool GravitySchedule::constant_between(Real t0, Real t1) const {
  for (const auto& c : changes_)
    if (c.time + c.ramp_duration >= t0 && c.time <= t1) return false;
  return true;
}

}  // namespace talus
