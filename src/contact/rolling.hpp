#pragma once
/// Rolling-resistance sub-models. Each returns the torque M applied to i (and -M to j).
/// `w` is the relative angular velocity omega_i - omega_j, `n` the contact normal, `lever` the
/// rolling lever arm (lever_factor * R* between particles, the contact radius at a wall).
#include <cmath>

#include "contact/contact_params.hpp"
#include "core/vec3.hpp"

namespace talus {

struct NoRolling {
  static Vec3 eval(const ContactParams&, const Vec3&, const Vec3&, Real, Real, Real, Real, Real,
                   Vec3&) {
    return {};
  }
};

/// Constant directional torque: M = -mu_r (k_n delta) lever w_t/|w| (Ai et al. 2011 model A;
/// seed paper Eq. 3). As LIGGGHTS rolling_friction cdt: the elastic normal force only, the
/// direction normalised by the whole relative spin |w| (twist included), then the torque's normal
/// (twisting) part removed, so a contact that also twists resists rolling less.
struct CdtRolling {
  static Vec3 eval(const ContactParams& p, const Vec3& w, const Vec3& n, Real fn_elastic, Real lever,
                   Real, Real, Real, Vec3&) {
    const Real wmag = norm(w);
    if (wmag <= 0) return {};
    const Vec3 wt = w - n * dot(w, n);
    return wt * (-p.mu_r * fn_elastic * lever / wmag);
  }
};

/// Elastic-plastic spring-dashpot (Ai et al. 2011 model C, LIGGGHTS epsd): a rolling spring
/// k_r = 2.25 k_n mu_r^2 R*^2 on the accumulated relative rotation, capped at M_m = mu_r R* F_n, and
/// a dashpot C_r = eta_r 2 sqrt(I_r k_r) that is switched off at full mobilisation.
/// `spring` (the stored spring torque) is the contact's rolling state.
struct EpsdRolling {
  static Vec3 eval(const ContactParams& p, const Vec3& w, const Vec3& n, Real fn_elastic, Real lever,
                   Real kn, Real inertia_r, Real dt, Vec3& spring) {
    const Vec3 wr = w - n * dot(w, n);  // no twisting resistance
    spring -= n * dot(spring, n);       // keep the spring in the tangent plane as the contact turns
    const Real kr = 2.25 * kn * p.mu_r * p.mu_r * lever * lever;
    spring -= wr * (kr * dt);
    const Real mmax = p.mu_r * lever * fn_elastic;
    const Real m2 = norm2(spring);
    if (m2 > mmax * mmax) {
      spring *= (m2 > 0 ? mmax / std::sqrt(m2) : 0.0);
      return spring;  // fully mobilised: no damping
    }
    const Real cr = p.eta_r * 2.0 * std::sqrt(inertia_r * kr);
    return spring - wr * cr;
  }
};

}  // namespace talus
