#pragma once
/// One contact, written once for particle-particle and particle-wall: the normal, tangential and
/// rolling sub-models composed. Inlined into the force loops, which pick Normal and Rolling once,
/// outside the loop (contact/pair_forces.cpp, geometry/wall_forces.cpp).
#include <type_traits>

#include "contact/contact_params.hpp"
#include "contact/normal.hpp"
#include "contact/rolling.hpp"
#include "contact/tangential.hpp"
#include "core/vec3.hpp"

namespace talus {

/// Persistent state of one contact (zero when the contact is open).
struct ContactState {
  Vec3 shear;    // accumulated tangential displacement, m
  Vec3 rolling;  // EPSD rolling spring torque, N m
  bool active() const { return !(shear == Vec3{}) || !(rolling == Vec3{}); }
};

/// Geometry and kinematics of a closed contact; j is the wall for particle-wall contacts (zero
/// velocity, zero spin, zero lever).
struct ContactInput {
  Vec3 n;          // unit normal from j to i
  Real delta;      // overlap, m (> 0)
  Real rstar;      // effective radius, m (R for a wall)
  Real mstar;      // effective mass, kg (m for a wall)
  Real cri, crj;   // lever arms R - delta/2 (0 for a wall's crj)
  Vec3 vrel;       // v_i - v_j, m/s
  Vec3 wi, wj;     // angular velocities, rad/s
  Real inertia_r;  // EPSD rolling inertia, kg m^2 (set by the loops only when Rolling is EPSD)
  Real rolling_lever;  // m: lever_factor * R* between particles, cr_i at a wall (LIGGGHTS)
};

struct ContactOutput {
  Vec3 force_i;   // on i; j gets -force_i
  Vec3 torque_i;  // N m
  Vec3 torque_j;  // N m
};

template <class Normal, class Rolling>
inline ContactOutput contact_kernel(const ContactParams& p, const ContactInput& c, Real dt,
                                    ContactState& s) {
  const Real vn = dot(c.vrel, c.n);
  // slip of i's contact point relative to j's: v_i - v_j - (cr_i w_i + cr_j w_j) x n
  const Vec3 vt = c.vrel - c.n * vn - cross(c.wi * c.cri + c.wj * c.crj, c.n);
  const NormalResult nr = Normal::eval(p, c.delta, vn, c.rstar, c.mstar);
  const Vec3 ft = TangentialHistory::eval(p, nr, c.n, vt, dt, s.shear);
  // torque of ft applied at -cr_i n from i's centre and of -ft at +cr_j n from j's centre
  const Vec3 nxf = cross(c.n, ft);
  ContactOutput out{c.n * nr.fn + ft, nxf * (-c.cri), nxf * (-c.crj)};
  if constexpr (!std::is_same_v<Rolling, NoRolling>) {
    const Vec3 m = Rolling::eval(p, c.wi - c.wj, c.n, nr.fn_elastic, c.rolling_lever,
                                 nr.fn_elastic / c.delta, c.inertia_r, dt, s.rolling);
    out.torque_i += m;
    out.torque_j -= m;
  }
  return out;
}

/// Calls fn.template operator()<Normal, Rolling>() for the sub-models named by the enums:
/// the one place where run-time choices become compile-time types.
template <class Fn>
decltype(auto) dispatch_contact_model(NormalKind nk, RollingKind rk, Fn&& fn) {
  auto with_rolling = [&]<class N>() -> decltype(auto) {
    switch (rk) {
      case RollingKind::cdt: return fn.template operator()<N, CdtRolling>();
      case RollingKind::epsd: return fn.template operator()<N, EpsdRolling>();
      default: return fn.template operator()<N, NoRolling>();
    }
  };
  switch (nk) {
    case NormalKind::hooke_moduli: return with_rolling.template operator()<HookeModuliNormal>();
    case NormalKind::hertz: return with_rolling.template operator()<HertzNormal>();
    default: return with_rolling.template operator()<HookeNormal>();
  }
}

}  // namespace talus
