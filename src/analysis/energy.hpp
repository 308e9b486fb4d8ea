#pragma once
/// Kinetic energy of one particle, translational and rotational (solid sphere, I = 2/5 m R^2).
#include "core/particle_store.hpp"

namespace talus::analysis {

/// 1/2 m |v|^2, J
inline Real translational_ke(const ParticleStore& ps, std::size_t i) {
  return 0.5 * ps.mass[i] * norm2(ps.v[i]);
}
/// 1/2 (2/5 m R^2) |omega|^2, J
inline Real rotational_ke(const ParticleStore& ps, std::size_t i) {
  return 0.5 * (0.4 * ps.mass[i] * ps.radius[i] * ps.radius[i]) * norm2(ps.omega[i]);
}

}  // namespace talus::analysis
