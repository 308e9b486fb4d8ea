#include "core/kick.hpp"

#include <algorithm>

#if defined(__AVX512F__)
#include <immintrin.h>
// GCC 12's permute intrinsics pass _mm512_undefined_pd() as the unused merge source, which its
// own -Wmaybe-uninitialized then reports once the call is inlined.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace talus {

namespace {

template <bool FinishPrevious>
KickFlags scalar_pass(std::size_t begin, std::size_t end, const KickArrays& a, const KickParams& p) {
  KickFlags r;
  const Real h = 0.5 * p.dt;
  for (std::size_t i = begin; i < end; ++i) {
    const Real hm = h * a.inv_mass[i];
    const Real hi = h * a.inv_inertia[i];
    Vec3 vi = a.v[i], wi = a.omega[i];
    int bad_i = 0;
    if constexpr (FinishPrevious) {
      vi = kick(vi, a.f[i], hm);
      wi = kick(wi, a.torque[i], hi);
      bad_i = unstable(vi, wi, p.vmax2);
    }
    const Vec3 v1 = kick(vi, a.f[i], hm);
    const Vec3 x1 = kick(a.x[i], v1, p.dt);
    const Vec3 w1 = kick(wi, a.torque[i], hi);
    a.x[i] = select(bad_i, a.x[i], x1);
    a.v[i] = select(bad_i, vi, v1);
    a.omega[i] = select(bad_i, wi, w1);
    // a glued particle has inv_mass 0 (ParticleStore::add) and carries no weight
    a.f[i] = select(bad_i, a.f[i], select(a.inv_mass[i] == 0, Vec3{}, p.g * a.mass[i]));
    a.torque[i] = select(bad_i, a.torque[i], Vec3{});
    const Vec3 x0{a.x0[i].x, a.x0[i].y, a.x0[i].z};
    r.moved |= (norm2_fma(x1 - x0) > p.limit2) & !bad_i;
    r.bad |= bad_i;
    r.vlo = min3(r.vlo, v1);
    r.vhi = max3(r.vhi, v1);
  }
  return r;
}

#if defined(__AVX512F__)
static_assert(sizeof(Vec3) == 3 * sizeof(Real), "eight Vec3s are three vectors of eight doubles");
static_assert(sizeof(Vec3f) == 3 * sizeof(float), "eight Vec3fs are three vectors of eight floats");

// Eight consecutive Vec3s as three registers: x0 y0 z0 x1 y1 z1 x2 y2 | z2 x3 ... | ... y7 z7.
// The arithmetic of a kick is the same on every lane, so it runs on this layout as it is; only
// the per-particle scalars are spread to their three lanes, and the norms gather components.
struct Lanes {
  __m512d a, b, c;
};

inline Lanes load(const Vec3* p) {
  const double* d = &p->x;
  return {_mm512_loadu_pd(d), _mm512_loadu_pd(d + 8), _mm512_loadu_pd(d + 16)};
}
inline Lanes load(const Vec3f* p) {
  const float* f = &p->x;
  return {_mm512_cvtps_pd(_mm256_loadu_ps(f)), _mm512_cvtps_pd(_mm256_loadu_ps(f + 8)),
          _mm512_cvtps_pd(_mm256_loadu_ps(f + 16))};
}
inline void store(double* d, const Lanes& l) {
  _mm512_storeu_pd(d, l.a);
  _mm512_storeu_pd(d + 8, l.b);
  _mm512_storeu_pd(d + 16, l.c);
}
inline void store(Vec3* p, const Lanes& l) { store(&p->x, l); }
/// s[k] of particle k onto the lanes of its x, y and z.
inline Lanes spread(__m512d s) {
  return {_mm512_permutexvar_pd(_mm512_setr_epi64(0, 0, 0, 1, 1, 1, 2, 2), s),
          _mm512_permutexvar_pd(_mm512_setr_epi64(2, 3, 3, 3, 4, 4, 4, 5), s),
          _mm512_permutexvar_pd(_mm512_setr_epi64(5, 5, 6, 6, 6, 7, 7, 7), s)};
}
/// a h + v lane by lane: kick() on eight Vec3s.
inline Lanes kick8(const Lanes& v, const Lanes& acc, const Lanes& h) {
  return {_mm512_fmadd_pd(acc.a, h.a, v.a), _mm512_fmadd_pd(acc.b, h.b, v.b), _mm512_fmadd_pd(acc.c, h.c, v.c)};
}
inline Lanes sub(const Lanes& x, const Lanes& y) {
  return {_mm512_sub_pd(x.a, y.a), _mm512_sub_pd(x.b, y.b), _mm512_sub_pd(x.c, y.c)};
}
/// norm2_fma of each of the eight Vec3s.
inline __m512d norm2_8(const Lanes& l) {
  // Lanes 0-15 of a:b hold components 0-15, c holds 16-23. Particle k's x is component 3k.
  const __m512d x = _mm512_mask_permutexvar_pd(
      _mm512_permutex2var_pd(l.a, _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0), l.b), 0xC0,
      _mm512_setr_epi64(0, 0, 0, 0, 0, 0, 2, 5), l.c);
  const __m512d y = _mm512_mask_permutexvar_pd(
      _mm512_permutex2var_pd(l.a, _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0), l.b), 0xE0,
      _mm512_setr_epi64(0, 0, 0, 0, 0, 0, 3, 6), l.c);
  const __m512d z = _mm512_mask_permutexvar_pd(
      _mm512_permutex2var_pd(l.a, _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0), l.b), 0xE0,
      _mm512_setr_epi64(0, 0, 0, 0, 0, 1, 4, 7), l.c);
  return _mm512_fmadd_pd(z, z, _mm512_fmadd_pd(y, y, _mm512_mul_pd(x, x)));
}
inline __m512d and_bits(__m512d x, __m512d mask) {
  return _mm512_castsi512_pd(_mm512_and_si512(_mm512_castpd_si512(x), _mm512_castpd_si512(mask)));
}

template <bool FinishPrevious>
KickFlags vector_pass(std::size_t begin, std::size_t end, const KickArrays& a, const KickParams& p) {
  KickFlags r;
  const __m512d h = _mm512_set1_pd(0.5 * p.dt), dt = _mm512_set1_pd(p.dt);
  const __m512d limit2 = _mm512_set1_pd(p.limit2), vmax2 = _mm512_set1_pd(p.vmax2);
  const __m512d inf = _mm512_set1_pd(std::numeric_limits<Real>::infinity()), zero = _mm512_setzero_pd();
  // gravity on the lanes: x y z x y z x y | z x y ... (the component of lane l of register q is
  // (8q + l) mod 3)
  const Lanes g{_mm512_setr_pd(p.g.x, p.g.y, p.g.z, p.g.x, p.g.y, p.g.z, p.g.x, p.g.y),
                _mm512_setr_pd(p.g.z, p.g.x, p.g.y, p.g.z, p.g.x, p.g.y, p.g.z, p.g.x),
                _mm512_setr_pd(p.g.y, p.g.z, p.g.x, p.g.y, p.g.z, p.g.x, p.g.y, p.g.z)};
  const __m512d huge = _mm512_set1_pd(KickFlags::kHuge);
  Lanes lo{huge, huge, huge};
  const __m512d neg_huge = _mm512_set1_pd(-KickFlags::kHuge);
  Lanes hi{neg_huge, neg_huge, neg_huge};
  __mmask8 moved = 0;
  std::size_t i = begin;
  for (; i + 8 <= end; i += 8) {
    const __m512d inv_mass = _mm512_loadu_pd(a.inv_mass + i);
    const Lanes hm = spread(_mm512_mul_pd(h, inv_mass));
    const Lanes hi_ = spread(_mm512_mul_pd(h, _mm512_loadu_pd(a.inv_inertia + i)));
    const Lanes f = load(a.f + i), t = load(a.torque + i);
    Lanes v = load(a.v + i), w = load(a.omega + i);
    if constexpr (FinishPrevious) {
      v = kick8(v, f, hm);
      w = kick8(w, t, hi_);
      const __mmask8 ok = _mm512_cmp_pd_mask(norm2_8(v), vmax2, _CMP_LE_OQ) &
                          _mm512_cmp_pd_mask(norm2_8(w), inf, _CMP_LT_OQ);
      if (ok != 0xFF) {  // an unstable particle: the scalar pass leaves it as it was, for the report
        r.widen(scalar_pass<true>(i, i + 8, a, p));
        continue;
      }
    }
    const Lanes v1 = kick8(v, f, hm);
    const Lanes x1 = kick8(load(a.x + i), v1, Lanes{dt, dt, dt});
    const Lanes w1 = kick8(w, t, hi_);
    store(a.x + i, x1);
    store(a.v + i, v1);
    store(a.omega + i, w1);
    // the weight, +0 for a glued particle (inv_mass 0) as in the scalar pass
    const __mmask8 free = _mm512_cmp_pd_mask(inv_mass, zero, _CMP_NEQ_UQ);
    const Lanes keep = spread(_mm512_castsi512_pd(_mm512_maskz_set1_epi64(free, -1)));
    const Lanes m = spread(_mm512_loadu_pd(a.mass + i));
    store(a.f + i, {and_bits(_mm512_mul_pd(g.a, m.a), keep.a), and_bits(_mm512_mul_pd(g.b, m.b), keep.b),
                    and_bits(_mm512_mul_pd(g.c, m.c), keep.c)});
    store(a.torque + i, {zero, zero, zero});
    moved |= _mm512_cmp_pd_mask(norm2_8(sub(x1, load(a.x0 + i))), limit2, _CMP_GT_OQ);
    lo = {_mm512_min_pd(lo.a, v1.a), _mm512_min_pd(lo.b, v1.b), _mm512_min_pd(lo.c, v1.c)};
    hi = {_mm512_max_pd(hi.a, v1.a), _mm512_max_pd(hi.b, v1.b), _mm512_max_pd(hi.c, v1.c)};
  }
  r.moved |= moved != 0;
  alignas(64) double lanes_lo[24], lanes_hi[24];
  store(lanes_lo, lo);
  store(lanes_hi, hi);
  for (int l = 0; l < 24; ++l) {
    r.vlo[l % 3] = std::min(r.vlo[l % 3], lanes_lo[l]);
    r.vhi[l % 3] = std::max(r.vhi[l % 3], lanes_hi[l]);
  }
  r.widen(scalar_pass<FinishPrevious>(i, end, a, p));
  return r;
}
#endif

}  // namespace

KickFlags kick_drift_scalar(bool finish_previous, std::size_t begin, std::size_t end, const KickArrays& a,
                            const KickParams& p) {
  return finish_previous ? scalar_pass<true>(begin, end, a, p) : scalar_pass<false>(begin, end, a, p);
}

KickFlags kick_drift(bool finish_previous, std::size_t begin, std::size_t end, const KickArrays& a,
                     const KickParams& p) {
#if defined(__AVX512F__)
  return finish_previous ? vector_pass<true>(begin, end, a, p) : vector_pass<false>(begin, end, a, p);
#else
  return kick_drift_scalar(finish_previous, begin, end, a, p);
#endif
}

bool kick_is_vectorised() {
#if defined(__AVX512F__)
  return true;
#else
  return false;
#endif
}

}  // namespace talus
