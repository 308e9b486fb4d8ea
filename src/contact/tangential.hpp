#pragma once
/// Tangential spring with history, a dashpot and a Coulomb limit on the spring (LIGGGHTS
/// tangential history; VALIDATION.md 2.5). The stored shear displacement is the contact's state;
/// it is passed in explicitly and updated in place.
#include <cmath>

#include "contact/contact_params.hpp"
#include "core/vec3.hpp"

namespace talus {

struct TangentialHistory {
  /// Returns the tangential force on i. `vt` is the tangential slip velocity of i relative to j at
  /// the contact point, `n` the unit normal, `shear` the accumulated tangential displacement.
  static Vec3 eval(const ContactParams& p, const NormalResult& nr, const Vec3& n, const Vec3& vt,
                   Real dt, Vec3& shear) {
    // 1. Keep the spring in the current tangent plane, then accumulate the slip. LIGGGHTS adds
    //    the slip and projects (the magnitude shrinks as the contact turns); `rotate` turns the
    //    old spring onto the new plane keeping its length. vt lies in the tangent plane already.
    if (p.rotate_history) {
      const Real before2 = norm2(shear);
      shear -= n * dot(shear, n);
      const Real after2 = norm2(shear);
      if (after2 > 0) shear *= std::sqrt(before2 / after2);
      shear += vt * dt;
    } else {
      shear += vt * dt;
      shear -= n * dot(shear, n);
    }
    // 2. Spring force, Coulomb cap on the spring part only; no damping while sliding.
    Vec3 ft = shear * (-nr.kt);
    const Real ft2 = norm2(ft);
    const Real fmax = p.mu * std::abs(nr.fn);
    if (ft2 > fmax * fmax) {
      if (ft2 > 0) {
        ft *= fmax / std::sqrt(ft2);
        shear = nr.kt > 0 ? ft * (-1.0 / nr.kt) : Vec3{};
      }
      return ft;
    }
    return ft - vt * nr.gamma_t;
  }
};

}  // namespace talus
