// Tangential spring with history, a dashpot and a Coulomb limit on the spring (LIGGGHTS 3.8
// gran_tangential_history; docs/physics.md "Tangential history"), over a lane type L. The stored
// shear displacement is the contact's state (kHistory Reals); it is passed in explicitly and
// updated in place. `P` is its TangentialParams (or their lanes).
//
// Included inside a namespace, once per namespace (contact/contact_kernel-inl.hpp).

struct TangentialHistory {
  static constexpr std::size_t kHistory = TangentialParams::kHistory;  // the shear vector
  /// Returns the tangential force on i. `vt` is the tangential slip velocity of i relative to j at
  /// the contact point, `n` the unit normal, `shear` the accumulated tangential displacement.
  template <class L, class P, class T = typename L::T, class V3 = typename L::V3>
  TALUS_INLINE static V3 eval(const P& p, const NormalResult<L>& nr, const V3& n, const V3& vt, T dt,
                              V3& shear) {
    const T zero = L::splat(0);
    // 1. Keep the spring in the current tangent plane, then accumulate the slip. LIGGGHTS adds
    //    the slip and projects (the magnitude shrinks as the contact turns); `rotate` turns the
    //    old spring onto the new plane keeping its length. vt lies in the tangent plane already.
    const V3 vtdt = vt * dt;
    V3 s = shear + vtdt;
    s = s - n * dot(s, n);
    if (L::any(p.rotate_history)) {
      const T before2 = norm2(shear);
      V3 turned = shear - n * dot(shear, n);
      const T after2 = norm2(turned);
      turned = L::select(L::gt(after2, zero), turned * L::sqrt(before2 / after2), turned);
      s = L::select(p.rotate_history, turned + vtdt, s);
    }
    // 2. Spring force, Coulomb cap on the spring part only; no damping while sliding.
    const V3 spring = s * L::neg(nr.kt);
    const T ft2 = norm2(spring);
    const T fmax = p.mu * L::abs(nr.fn);
    const typename L::M slide = L::gt(ft2, fmax * fmax);
    V3 ft = spring - vt * nr.gamma_t;
    if (L::any(slide)) {
      // |ft| > fmax >= 0: ft2 > 0 unless it is NaN, which keeps the spring (as a comparison fails)
      const typename L::M capped = L::both(slide, L::gt(ft2, zero));
      const V3 cap = spring * (fmax / L::sqrt(ft2));
      const V3 none{zero, zero, zero};
      ft = L::select(slide, L::select(capped, cap, spring), ft);
      s = L::select(capped, L::select(L::gt(nr.kt, zero), cap * (L::splat(-1.0) / nr.kt), none), s);
    }
    shear = s;
    return ft;
  }
};
