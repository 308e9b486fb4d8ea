#pragma once
/// Normal contact sub-models. Each is a value type with a const evaluation: given the overlap,
/// the normal approach speed and the pair's effective radius and mass, it returns the normal force
/// (elastic and total) and the tangential stiffness and damping that belong with it.
#include <algorithm>
#include <cmath>

#include "contact/contact_params.hpp"

namespace talus {

struct NormalResult {
  Real fn;          // total normal force (elastic + damping), N; > 0 pushes apart
  Real fn_elastic;  // k_n delta, N (used by CDT rolling resistance)
  Real kt;          // tangential stiffness for this contact state, N/m
  Real gamma_t;     // tangential damping coefficient, N s/m
};

/// Linear spring-dashpot, F_n = k_n delta - gamma_n v_n with gamma_n = 2 zeta sqrt(m* k_n),
/// zeta = -ln e / sqrt(pi^2 + ln^2 e) (LIGGGHTS hooke/stiffness; VALIDATION.md 2.1/2.4).
/// vn is the normal component of v_i - v_j along n (from j to i): negative while approaching.
struct HookeNormal {
  static NormalResult eval(const ContactParams& p, Real delta, Real vn, Real /*rstar*/, Real mstar) {
    const Real critical = std::sqrt(mstar * p.kn);  // gamma_t = gamma_n: one root for both
    const Real fe = p.kn * delta;
    Real fn = fe - p.damp_n * critical * vn;
    if (!p.tensile) fn = std::max(fn, Real(0));
    return {fn, fe, p.kt, p.damp_t * critical};
  }
};

/// Linear spring whose stiffness is the Hertz-equivalent one at the characteristic velocity V:
/// k_n = 16/15 sqrt(R*) Y* (15 m* V^2 / (16 sqrt(R*) Y*))^{1/5} (LIGGGHTS hooke; VALIDATION.md 2.1).
struct HookeModuliNormal {
  static Real stiffness(const ContactParams& p, Real rstar, Real mstar) {
    const Real sr = std::sqrt(rstar);
    return (16.0 / 15.0) * sr * p.youngs_eff *
           std::pow(15.0 * mstar * p.char_velocity * p.char_velocity / (16.0 * sr * p.youngs_eff),
                    0.2);
  }
  static NormalResult eval(const ContactParams& p, Real delta, Real vn, Real rstar, Real mstar) {
    const Real kn = stiffness(p, rstar, mstar);
    const Real critical = std::sqrt(mstar * kn);
    const Real fe = kn * delta;
    Real fn = fe - p.damp_n * critical * vn;
    if (!p.tensile) fn = std::max(fn, Real(0));
    return {fn, fe, p.kt_ratio * kn, p.damp_t * critical};
  }
};

/// Hertz with Tsuji-type damping: k_n = K sqrt(R* delta), S_n = sn_coef sqrt(R* delta),
/// gamma_n = 2 sqrt(5/6) (-beta) sqrt(S_n m*), beta = ln e / sqrt(ln^2 e + pi^2); k_t = kt sqrt(R* delta),
/// gamma_t from S_t = k_t (LIGGGHTS hertz; VALIDATION.md 2.2). Restitution is exact when tensile.
struct HertzNormal {
  static NormalResult eval(const ContactParams& p, Real delta, Real vn, Real rstar, Real mstar) {
    const Real a = std::sqrt(rstar * delta);
    const Real kn = p.kn * a;
    const Real gamma_n = p.damp_n * std::sqrt(p.sn_coef * a * mstar);
    const Real kt = p.kt * a;
    const Real fe = kn * delta;
    Real fn = fe - gamma_n * vn;
    if (!p.tensile) fn = std::max(fn, Real(0));
    return {fn, fe, kt, p.damp_t * std::sqrt(kt * mstar)};
  }
};

}  // namespace talus
