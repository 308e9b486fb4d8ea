#pragma once
/// Gravity as a function of time: a starting vector and timed changes, each instantaneous or
/// ramped (the direction turns at a constant rate about the axis between old and new vector, the
/// magnitude changes linearly), as when a flume is tilted.
#include <vector>

#include "core/vec3.hpp"

namespace talus {

struct GravityChange {
  Real time;           // s
  Vec3 vector;         // m/s^2
  Real ramp_duration;  // s
};

class GravitySchedule {
 public:
  GravitySchedule() = default;
  GravitySchedule(const Vec3& initial, std::vector<GravityChange> changes);
  Vec3 at(Real t) const;
  /// True when gravity is constant on [t0, t1] (no change starts or ramps inside it).
  bool constant_between(Real t0, Real t1) const;
  const Vec3& initial() const { return initial_; }
  const std::vector<GravityChange>& changes() const { return changes_; }

 private:
  Vec3 initial_{0, 0, -9.81};
  std::vector<GravityChange> changes_;
};

}  // namespace talus
