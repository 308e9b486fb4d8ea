// One contact, written once for particle-particle and particle-wall and for any lane width: the
// normal, tangential and rolling sub-models composed over a lane type L (core/scalar_lanes.hpp:
// one contact; core/simd-inl.hpp: one contact a lane of the CPU's vectors). Inlined into the force
// loops, which pick Normal and Rolling once, outside the loop (contact/pair_forces.cpp,
// geometry/wall_contacts.cpp).
//
// Included inside a namespace, once per namespace: contact/contact_kernel.hpp puts it in talus
// for the one-lane callers; the vector loops, compiled once per SIMD target, put it in their
// target's namespace (functions that use a target's vectors must be defined in code compiled for
// that target). No include guard, and nothing included from here: the includer brings
// contact_params.hpp, vec3.hpp, <cmath> and <type_traits>.

#include "contact/normal-inl.hpp"
#include "contact/rolling-inl.hpp"
#include "contact/tangential-inl.hpp"

/// Geometry and kinematics of a closed contact; j is the wall for particle-wall contacts (zero
/// velocity, zero spin, zero lever).
template <class L>
struct BasicContactInput {
  using T = typename L::T;
  using V3 = typename L::V3;
  V3 n;             // unit normal from j to i
  T delta;          // overlap, m (> 0)
  T rstar;          // effective radius, m (R for a wall)
  T mstar;          // effective mass, kg (m for a wall)
  T cri, crj;       // lever arms R - delta/2 (0 for a wall's crj)
  V3 vrel;          // v_i - v_j, m/s
  V3 wi, wj;        // angular velocities, rad/s
  T inertia_r;      // EPSD rolling inertia, kg m^2 (set by the loops only when Rolling is EPSD)
  T rolling_lever;  // m: lever_factor * R* between particles, cr_i at a wall (LIGGGHTS)
};

template <class L>
struct BasicContactOutput {
  typename L::V3 force_i;   // on i; j gets -force_i
  typename L::V3 torque_i;  // N m
  typename L::V3 torque_j;  // N m
};

/// Where a contact's history lies in its slot of Normal::kHistory + ... Reals (the pair list keeps
/// one slot a pair): the normal law's first (none today), then the tangential spring, then the
/// rolling spring.
template <class Normal, class Rolling>
struct HistoryLayout {
  static_assert(Normal::kHistory == 0, "the kernel passes no history to the normal law");
  static constexpr std::size_t kShear = Normal::kHistory;
  static constexpr std::size_t kRolling = kShear + TangentialHistory::kHistory;
  static constexpr std::size_t kSize = kRolling + Rolling::kHistory;
};

/// The contact's force and torques from the three sub-models' parameters (np: Normal's, tp: the
/// tangential law's, rp: Rolling's); updates its tangential spring `shear` and (EPSD) rolling
/// spring `rolling`.
template <class Normal, class Rolling, class L, class NP, class TP, class RP>
TALUS_INLINE BasicContactOutput<L> contact_kernel(const NP& np, const TP& tp, const RP& rp,
                                                  const BasicContactInput<L>& c, typename L::T dt,
                                                  typename L::V3& shear, typename L::V3& rolling) {
  using T = typename L::T;
  using V3 = typename L::V3;
  const T vn = dot(c.vrel, c.n);
  // slip of i's contact point relative to j's: v_i - v_j - (cr_i w_i + cr_j w_j) x n
  const V3 vt = (c.vrel - c.n * vn) - cross(c.wi * c.cri + c.wj * c.crj, c.n);
  const NormalResult<L> nr = Normal::template eval<L>(np, c.delta, vn, c.rstar, c.mstar);
  const V3 ft = TangentialHistory::eval<L>(tp, nr, c.n, vt, dt, shear);
  // torque of ft applied at -cr_i n from i's centre and of -ft at +cr_j n from j's centre
  const V3 nxf = cross(c.n, ft);
  BasicContactOutput<L> out{c.n * nr.fn + ft, nxf * L::neg(c.cri), nxf * L::neg(c.crj)};
  if constexpr (!std::is_same_v<Rolling, NoRolling>) {
    const V3 m = Rolling::template eval<L>(rp, c.wi - c.wj, c.n, nr.fn_elastic, nr.fn, c.rolling_lever,
                                           nr.fn_elastic / c.delta, c.inertia_r, dt, rolling);
    out.torque_i = out.torque_i + m;
    out.torque_j = out.torque_j - m;
  }
  return out;
}

/// Calls fn.template operator()<Normal, Rolling>() for the sub-models named by the enums:
/// the one place where run-time choices become compile-time types.
template <class Fn>
decltype(auto) dispatch_contact_model(NormalKind nk, RollingKind rk, Fn&& fn) {
  auto with_rolling = [&]<class N>() -> decltype(auto) {
    switch (rk) {
      case RollingKind::cdt:
        return fn.template operator()<N, CdtRolling>();
      case RollingKind::epsd:
        return fn.template operator()<N, EpsdRolling>();
      default:
        return fn.template operator()<N, NoRolling>();
    }
  };
  switch (nk) {
    case NormalKind::hooke_moduli:
      return with_rolling.template operator()<HookeModuliNormal>();
    case NormalKind::hertz:
      return with_rolling.template operator()<HertzNormal>();
    default:
      return with_rolling.template operator()<HookeNormal>();
  }
}
