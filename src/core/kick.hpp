#pragma once
/// The half-kick pass of velocity Verlet over a range of particles: the previous step's second
/// half-kick (and the instability test), then this step's first half-kick and drift, the skin
/// test and the weight that starts the next force sum. One pass over the particle arrays instead
/// of two (System::advance). A vector of particles at a time, of the CPU's width (core/simd.hpp);
/// the result is the same to the bit as the scalar pass on every target, which the tests check.
#include <cmath>
#include <cstddef>
#include <limits>

#include "core/vec3.hpp"

namespace talus {

/// What a half-kick pass over some particles found: one moved more than half the skin since the
/// last build, one is unstable; and the box that holds the velocities of the drift, m/s (empty:
/// lo > hi).
struct KickFlags {
  int moved = 0, bad = 0;
  Vec3 vlo{kHuge, kHuge, kHuge}, vhi{-kHuge, -kHuge, -kHuge};
  void widen(const KickFlags& o) {
    moved |= o.moved;
    bad |= o.bad;
    vlo = min3(vlo, o.vlo);
    vhi = max3(vhi, o.vhi);
  }
  static constexpr Real kHuge = std::numeric_limits<Real>::max();
};

/// A position in single precision: the positions at the last build, read by every kick for the
/// skin test only (half the bytes of the pass's largest read-only array; the test allows for the
/// rounding, System::set_travel_margins).
struct Vec3f {
  float x = 0, y = 0, z = 0;
};

/// The arrays of the pass, as restrict pointers (held in registers: through the vectors every
/// store might alias a data pointer).
struct KickArrays {
  Vec3* __restrict x;
  Vec3* __restrict v;
  Vec3* __restrict omega;
  Vec3* __restrict f;
  Vec3* __restrict torque;
  const Real* __restrict inv_mass;
  const Real* __restrict inv_inertia;
  const Real* __restrict mass;
  const Vec3f* __restrict x0;  // positions at the last build
};

struct KickParams {
  Real dt;      // s
  Vec3 g;       // gravity for the next force sum, m/s^2
  Real limit2;  // (skin / 2 - the rounding of x0)^2, m^2: moved past it, rebuild
  Real vmax2;   // runaway speed squared, m^2/s^2
};

/// One half-kick, v + a h, as explicit fused multiply-adds: every pass rounds alike (with
/// implicit contraction the compiler may share a product between two kicks and round it alone).
inline Vec3 kick(const Vec3& v, const Vec3& a, Real h) {
  return {std::fma(a.x, h, v.x), std::fma(a.y, h, v.y), std::fma(a.z, h, v.z)};
}

/// |a|^2 as fma(z, z, fma(y, y, x x)), written out so that the scalar and vector passes round
/// alike: the skin test must not depend on which of them a particle fell to.
inline Real norm2_fma(const Vec3& a) { return std::fma(a.z, a.z, std::fma(a.y, a.y, a.x * a.x)); }

/// NaN fails every comparison: !(|v|^2 <= max) catches it with the runaway; positions only ever
/// change by v dt, so a finite v keeps them finite.
inline bool unstable(const Vec3& v, const Vec3& w, Real vmax2) {
  return !(norm2_fma(v) <= vmax2) | !(norm2_fma(w) < std::numeric_limits<Real>::infinity());
}

/// Particles [begin, end). With finish_previous, the previous step's second half-kick first; an
/// unstable particle is then left at the end of the previous step, for the report.
KickFlags kick_drift(bool finish_previous, std::size_t begin, std::size_t end, const KickArrays& a,
                     const KickParams& p);
/// The same pass, one particle at a time (the reference the vector pass is tested against).
KickFlags kick_drift_scalar(bool finish_previous, std::size_t begin, std::size_t end, const KickArrays& a,
                            const KickParams& p);

}  // namespace talus
