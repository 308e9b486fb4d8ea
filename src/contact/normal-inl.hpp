// Normal contact sub-models, over a lane type L (core/scalar_lanes.hpp, core/simd-inl.hpp). Each
// is a value type with a const evaluation: given the overlap, the normal approach speed and the
// pair's effective radius and mass, it returns the normal force (elastic and total) and the
// tangential stiffness and damping that belong with it. `P` is the sub-model's own parameter
// struct (contact/contact_params.hpp): its Real/bool form, or (in vector lanes) the same fields
// gathered one pair a lane, with the flags as masks. `of` picks that struct out of a pair's
// ContactParams; kHistory is the history the sub-model keeps (none: the normal laws are elastic
// in the overlap).
//
// Included inside a namespace, once per namespace (contact/contact_kernel-inl.hpp): no include
// guard, and nothing included from here.

template <class L>
struct NormalResult {
  typename L::T fn;          // total normal force (elastic + damping), N; > 0 pushes apart
  typename L::T fn_elastic;  // k_n delta, N (used by CDT rolling resistance)
  typename L::T kt;          // tangential stiffness for this contact state, N/m
  typename L::T gamma_t;     // tangential damping coefficient, N s/m
};

/// Linear spring-dashpot, F_n = k_n delta - gamma_n v_n with gamma_n = 2 zeta sqrt(m* k_n),
/// zeta = -ln e / sqrt(pi^2 + ln^2 e), and gamma_t = gamma_n (LIGGGHTS 3.8 gran_model_hooke_stiffness;
/// docs/physics.md "Hooke"). vn is the normal component of v_i - v_j along n (from j to i):
/// negative while approaching. Without tensile damping the force is max(F_n, 0).
struct HookeNormal {
  static constexpr bool kLanes = true;  // square roots only: any lane width
  static constexpr std::size_t kHistory = HookeParams::kHistory;
  static const HookeParams& of(const ContactParams& c) { return c.hooke; }
  template <class L, class P, class T = typename L::T>
  TALUS_INLINE static NormalResult<L> eval(const P& p, T delta, T vn, T /*rstar*/, T mstar) {
    const T critical = L::sqrt(mstar * p.k_n);  // gamma_t = gamma_n: one root for both
    const T fe = p.k_n * delta;
    const T fn = fe - p.damp_n * critical * vn;
    return {L::select(p.tensile, fn, L::max0(fn)), fe, p.k_t, p.damp_t * critical};
  }
};

/// Linear spring whose stiffness is the Hertz-equivalent one at the characteristic velocity V:
/// k_n = 16/15 sqrt(R*) Y* (15 m* V^2 / (16 sqrt(R*) Y*))^{1/5} (LIGGGHTS 3.8 gran_model_hooke;
/// docs/physics.md "Hooke from moduli"). One lane only: the fifth root is std::pow, which no
/// vector target rounds alike.
struct HookeModuliNormal {
  static constexpr bool kLanes = false;
  static constexpr std::size_t kHistory = HookeModuliParams::kHistory;
  static const HookeModuliParams& of(const ContactParams& c) { return c.hooke_moduli; }
  static Real stiffness(const HookeModuliParams& p, Real rstar, Real mstar) {
    const Real sr = std::sqrt(rstar);
    return (16.0 / 15.0) * sr * p.youngs_eff *
           std::pow(15.0 * mstar * p.char_velocity * p.char_velocity / (16.0 * sr * p.youngs_eff), 0.2);
  }
  template <class L, class P, class T = typename L::T>
  TALUS_INLINE static NormalResult<L> eval(const P& p, T delta, T vn, T rstar, T mstar) {
    static_assert(L::kLanes == 1, "HookeModuliNormal has no vector form");
    const Real kn = stiffness(p, rstar, mstar);
    const Real critical = std::sqrt(mstar * kn);
    const Real fe = kn * delta;
    const Real fn = fe - p.damp_n * critical * vn;
    return {p.tensile ? fn : L::max0(fn), fe, p.kt_ratio * kn, p.damp_t * critical};
  }
};

/// Hertz with Tsuji-type damping: k_n = K sqrt(R* delta), S_n = sn_coef sqrt(R* delta),
/// gamma_n = 2 sqrt(5/6) (-beta) sqrt(S_n m*), beta = ln e / sqrt(ln^2 e + pi^2);
/// k_t = kt_coef sqrt(R* delta), gamma_t from S_t = k_t (LIGGGHTS 3.8 gran_model_hertz;
/// docs/physics.md "Hertz"). Restitution is exact when tensile (Antypov & Elliott 2011).
struct HertzNormal {
  static constexpr bool kLanes = true;
  static constexpr std::size_t kHistory = HertzParams::kHistory;
  static const HertzParams& of(const ContactParams& c) { return c.hertz; }
  template <class L, class P, class T = typename L::T>
  TALUS_INLINE static NormalResult<L> eval(const P& p, T delta, T vn, T rstar, T mstar) {
    const T a = L::sqrt(rstar * delta);
    const T kn = p.K * a;
    const T gamma_n = p.damp_n * L::sqrt(p.sn_coef * a * mstar);
    const T kt = p.kt_coef * a;
    const T fe = kn * delta;
    const T fn = fe - gamma_n * vn;
    return {L::select(p.tensile, fn, L::max0(fn)), fe, kt, p.damp_t * L::sqrt(kt * mstar)};
  }
};
