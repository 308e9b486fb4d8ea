// Rolling-resistance sub-models, over a lane type L. Each returns the torque M applied to i (and
// -M to j). `w` is the relative angular velocity omega_i - omega_j, `n` the contact normal,
// `lever` the rolling lever arm (lever_factor * R* between particles, the contact radius at a
// wall). `P` is the sub-model's parameter struct (contact/contact_params.hpp, or its lanes), `of`
// picks it out of a pair's ContactParams, kHistory is the history it keeps.
//
// Included inside a namespace, once per namespace (contact/contact_kernel-inl.hpp).

struct NoRolling {
  static constexpr bool kSpring = false;  // no rolling history
  static constexpr std::size_t kHistory = NoRollingParams::kHistory;
  static NoRollingParams of(const ContactParams&) { return {}; }
  template <class L, class P, class T = typename L::T, class V3 = typename L::V3>
  TALUS_INLINE static V3 eval(const P&, const V3&, const V3&, T, T, T, T, T, T, V3&) {
    const T zero = L::splat(0);
    return {zero, zero, zero};
  }
};

/// Constant directional torque: M = -mu_r (k_n delta) lever w_t/|w| (Ai et al. 2011, Powder
/// Technol. 206:269, model A; Ng et al. 2017, Landslides 14:1375, Eq. 3; docs/physics.md
/// "Rolling resistance"). As LIGGGHTS rolling_friction cdt: the elastic normal force only, the
/// direction normalised by the whole relative spin |w| (twist included), then the torque's normal
/// (twisting) part removed, so a contact that also twists resists rolling less. No torque where
/// |w| = 0.
struct CdtRolling {
  static constexpr bool kSpring = false;
  static constexpr std::size_t kHistory = CdtParams::kHistory;
  static const CdtParams& of(const ContactParams& c) { return c.cdt; }
  template <class L, class P, class T = typename L::T, class V3 = typename L::V3>
  TALUS_INLINE static V3 eval(const P& p, const V3& w, const V3& n, T fn_elastic, T, T lever, T, T, T, V3&) {
    const T zero = L::splat(0);
    const T wmag = L::sqrt(norm2(w));
    const V3 wt = w - n * dot(w, n);
    return L::select(L::le(wmag, zero), V3{zero, zero, zero},
                     wt * (L::neg(p.mu_r) * fn_elastic * lever / wmag));
  }
};

/// Elastic-plastic spring-dashpot (Ai et al. 2011 model C, LIGGGHTS 3.8 rolling_friction epsd;
/// docs/physics.md "Rolling resistance"): a rolling spring k_r = 2.25 k_n mu_r^2 R*^2 on the
/// accumulated relative rotation (its tangential part: no twisting resistance), capped at the full
/// mobilisation torque M_m = mu_r R* |F_n|, and a dashpot C_r = eta_r 2 sqrt(I_r k_r) that is
/// switched off at full mobilisation. As LIGGGHTS: F_n is the total normal force (damping included)
/// and the stored spring is not turned as the contact turns. `projected` (rolling = "epsd_projected")
/// keeps the spring in the current tangent plane and caps it with the elastic force instead.
/// `spring` (the stored spring torque) is the contact's rolling state.
struct EpsdRolling {
  static constexpr bool kSpring = true;  // the spring torque is a history
  static constexpr std::size_t kHistory = EpsdParams::kHistory;
  static const EpsdParams& of(const ContactParams& c) { return c.epsd; }
  template <class L, class P, class T = typename L::T, class V3 = typename L::V3>
  TALUS_INLINE static V3 eval(const P& p, const V3& w, const V3& n, T fn_elastic, T fn, T lever, T kn,
                              T inertia_r, T dt, V3& spring) {
    const T zero = L::splat(0);
    const typename L::M projected = L::gt(p.projected, zero);
    const V3 wr = w - n * dot(w, n);  // no twisting resistance
    V3 s = L::select(projected, spring - n * dot(spring, n), spring);
    const T kr = L::splat(2.25) * kn * p.mu_r * p.mu_r * lever * lever;
    s = s - wr * (kr * dt);
    const T mmax = p.mu_r * lever * L::select(projected, fn_elastic, L::abs(fn));
    const T m2 = norm2(s);
    const typename L::M full = L::gt(m2, mmax * mmax);
    const T cr = p.eta_r * L::splat(2.0) * L::sqrt(inertia_r * kr);
    V3 m = s - wr * cr;
    if (L::any(full)) {  // fully mobilised: no damping
      s = L::select(full, s * L::select(L::gt(m2, zero), mmax / L::sqrt(m2), zero), s);
      m = L::select(full, s, m);
    }
    spring = s;
    return m;
  }
};
