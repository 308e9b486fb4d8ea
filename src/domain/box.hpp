#pragma once
/// The simulation box: bounds, and which axes are periodic. Along a non-periodic axis a particle
/// whose centre leaves [lo, hi] is removed (and counted).
#include <array>

#include "core/vec3.hpp"

namespace talus {

struct Box {
  Vec3 lo;  // m
  Vec3 hi;  // m
  std::array<bool, 3> periodic{false, false, false};

  Real length(int axis) const { return hi[axis] - lo[axis]; }
  bool contains(const Vec3& p, int axis) const { return p[axis] >= lo[axis] && p[axis] <= hi[axis]; }
};

}  // namespace talus
