#pragma once
/// The deadzone behind the barrier: the static particles (speed below a threshold) between the
/// gate and the barrier foot, and their free surface as a line z(x). Columns of length `column`
/// along x are taken from the barrier foot upstream; a column's surface is the highest top
/// (z + r) of its static particles, and the line stops at the first column without any, so grains
/// at rest far upstream (the tail of the hopper) are not part of it.
#include <vector>

#include "core/particle_store.hpp"

namespace talus::analysis {

struct SurfacePoint {
  Real x = 0;             // m, column centre
  Real z = 0;             // m, surface height
  std::size_t count = 0;  // static particles in the column
};

/// Ordered from the barrier upstream.
std::vector<SurfacePoint> deadzone_surface(const ParticleStore& ps, Real x_gate, Real x_foot, Real column,
                                           Real speed_threshold);

}  // namespace talus::analysis
