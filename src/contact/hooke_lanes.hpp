#pragma once
/// The particle-particle contact of contact_kernel<HookeNormal, CdtRolling or NoRolling> for
/// eight closed pairs at once, one per AVX-512 lane: the chute's and the flume's model. One pair
/// at a time, its square roots and divisions (the distance, its inverse, R*, m*, the critical
/// damping, the Coulomb cap, CDT's direction) are much of a dense bed's cost; in lanes the
/// micro-benchmarks' packed bed runs its pair pass 1.3-1.8 times as fast (docs/performance.md).
///
/// Each lane performs the scalar kernel's operations in the scalar kernel's order (the same
/// groupings of every sum and product; IEEE operations round alike in a lane and in a scalar
/// register), and each branch of the scalar code becomes a select of the value that branch
/// computes. So a pair's result is the same to the bit here and through contact_kernel
/// (tests/contact/test_hooke_lanes.cpp), whichever lane it lands in, and so for any thread count,
/// provided that neither is built with multiply-add contraction: include this only from a file
/// built with -ffp-contract=off (pair_forces.cpp, CMakeLists.txt).
#if defined(__AVX512F__)
#include <immintrin.h>

#include <cstddef>
#include <cstdint>

#include "contact/contact_params.hpp"
#include "core/vec3.hpp"

namespace talus::lanes {

using V = __m512d;  // eight doubles; + - * / on it are the lane-wise IEEE operations
using M = __mmask8;

static_assert(sizeof(Vec3) == 3 * sizeof(Real), "Vec3 arrays are read as flat arrays of Real");
static_assert(sizeof(ContactParams) % sizeof(Real) == 0,
              "ContactParams fields are gathered by Real");

struct V3 {
  V x, y, z;
};
inline V3 operator+(const V3& a, const V3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(const V3& a, const V3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(const V3& a, V s) { return {a.x * s, a.y * s, a.z * s}; }
inline V dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }  // as Vec3's
inline V3 cross(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline V splat(Real s) { return _mm512_set1_pd(s); }
// (_mm512_sqrt_pd's undefined pass-through operand trips GCC 12's -Wuninitialized)
inline V root(V a) { return _mm512_maskz_sqrt_pd(0xFF, a); }
/// b where m is set, a elsewhere.
inline V pick(M m, V a, V b) { return _mm512_mask_blend_pd(m, a, b); }
inline V3 pick(M m, const V3& a, const V3& b) {
  return {pick(m, a.x, b.x), pick(m, a.y, b.y), pick(m, a.z, b.z)};
}
inline M less(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }     // a < b
inline M greater(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }  // a > b
inline V gather(M live, __m256i index, const Real* base) {
  return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), live, index, base, 8);
}
/// Vec3 number index[l] of `base` in lane l (index3 = 3 index).
inline V3 gather3(M live, __m256i index3, const Vec3* base) {
  const Real* b = &base->x;
  return {gather(live, index3, b), gather(live, index3, b + 1), gather(live, index3, b + 2)};
}
inline void scatter3(M live, __m256i index3, Vec3* base, const V3& a) {
  Real* b = &base->x;
  _mm512_mask_i32scatter_pd(b, live, index3, a.x, 8);
  _mm512_mask_i32scatter_pd(b + 1, live, index3, a.y, 8);
  _mm512_mask_i32scatter_pd(b + 2, live, index3, a.z, 8);
}
/// params[row[l]] as an index in Reals from params, for param().
inline __m256i param_rows(__m256i row) {
  return _mm256_mullo_epi32(row, _mm256_set1_epi32(sizeof(ContactParams) / sizeof(Real)));
}
/// The field at field_offset of params[row[l]] in lane l (rows = param_rows(row)).
inline V param(M live, __m256i rows, const ContactParams* params, std::size_t field_offset) {
  return gather(
      live, rows,
      reinterpret_cast<const Real*>(reinterpret_cast<const char*>(params) + field_offset));
}

/// The lanes of one batch, set by the caller's scalar pass over its (up to) eight pairs.
struct Batch {
  M live = 0;          // lanes that hold a pair
  M tensile = 0;       // ContactParams::tensile
  M rotate = 0;        // ContactParams::rotate_history
  M only_i_fixed = 0;  // fixed i, free k: m* = m_k
  M only_k_fixed = 0;  // fixed k, free i: m* = m_i
  alignas(32) std::int32_t i[8] = {}, k[8] = {}, pair[8] = {}, param[8] = {};
  // the particle whose velocity and spin are k's: k, or the owner of a local image (pair_i_sides)
  alignas(32) std::int32_t kv[8] = {};
};

/// The three results of contact_kernel per lane, for the caller's scalar sums in pair order.
struct Out {
  alignas(64) Real fx[8], fy[8], fz[8];     // force on i
  alignas(64) Real tix[8], tiy[8], tiz[8];  // torque on i
  alignas(64) Real tjx[8], tjy[8], tjz[8];  // torque on k
};

struct Arrays {
  const Vec3* x;
  const Vec3* v;
  const Vec3* omega;
  const Real* radius;
  const Real* mass;
  const ContactParams* params;
  Vec3* shear;
};

/// The pair kernel of pair_forces.cpp (i_sides) and contact_kernel<HookeNormal, Rolling>, on
/// the lanes of `b`; updates their shear histories and writes their results to `out`.
template <bool kCdt>
inline void hooke_pairs(const Batch& b, const Arrays& a, Real dt, Out& out) {
  const M live = b.live;
  const __m256i three = _mm256_set1_epi32(3);
  const __m256i i = _mm256_load_si256(reinterpret_cast<const __m256i*>(b.i));
  const __m256i k = _mm256_load_si256(reinterpret_cast<const __m256i*>(b.k));
  const __m256i i3 = _mm256_mullo_epi32(i, three), k3 = _mm256_mullo_epi32(k, three);
  const __m256i kv3 = _mm256_mullo_epi32(_mm256_load_si256(reinterpret_cast<const __m256i*>(b.kv)), three);
  const __m256i p3 =
      _mm256_mullo_epi32(_mm256_load_si256(reinterpret_cast<const __m256i*>(b.pair)), three);
  const __m256i q = param_rows(_mm256_load_si256(reinterpret_cast<const __m256i*>(b.param)));
  const V zero = _mm512_setzero_pd();

  // i_sides: the contact's geometry
  const V3 r = gather3(live, i3, a.x) - gather3(live, k3, a.x);
  const V ri = gather(live, i, a.radius), rk = gather(live, k, a.radius);
  const V rsum = ri + rk;
  const V d = root(dot(r, r));
  const V delta = rsum - d;
  const V mi = gather(live, i, a.mass), mk = gather(live, k, a.mass);
  const V3 n = r * (splat(1.0) / d);
  const V rstar = ri * rk / rsum;
  const V mstar = pick(b.only_i_fixed, pick(b.only_k_fixed, mi * mk / (mi + mk), mi), mk);
  const V cri = ri - splat(0.5) * delta, crj = rk - splat(0.5) * delta;
  const V3 vrel = gather3(live, i3, a.v) - gather3(live, kv3, a.v);
  const V3 wi = gather3(live, i3, a.omega), wj = gather3(live, kv3, a.omega);
  const V kn = param(live, q, a.params, offsetof(ContactParams, kn));
  const V kt = param(live, q, a.params, offsetof(ContactParams, kt));
  const V damp_n = param(live, q, a.params, offsetof(ContactParams, damp_n));
  const V damp_t = param(live, q, a.params, offsetof(ContactParams, damp_t));
  const V mu = param(live, q, a.params, offsetof(ContactParams, mu));

  // contact_kernel: relative motion
  const V vn = dot(vrel, n);
  const V3 vt = (vrel - n * vn) - cross(wi * cri + wj * crj, n);
  // HookeNormal
  const V critical = root(mstar * kn);
  const V fe = kn * delta;
  V fn = fe - damp_n * critical * vn;
  fn = pick(static_cast<M>(~b.tensile & less(fn, zero)), fn, zero);  // std::max(fn, 0)
  const V gamma_t = damp_t * critical;
  // TangentialHistory
  const V3 old = gather3(live, p3, a.shear);
  const V3 vtdt = vt * splat(dt);
  V3 shear = old + vtdt;
  shear = shear - n * dot(shear, n);
  if (b.rotate & live) {
    V3 turned = old - n * dot(old, n);
    const V before2 = dot(old, old), after2 = dot(turned, turned);
    turned = pick(greater(after2, zero), turned, turned * root(before2 / after2));
    shear = pick(b.rotate, shear, turned + vtdt);
  }
  const V3 spring = shear * -kt;
  const V ft2 = dot(spring, spring);
  const V fmax = mu * _mm512_abs_pd(fn);
  const M slide = greater(ft2, fmax * fmax);
  V3 ft = spring - vt * gamma_t;
  if (slide & live) {
    const M capped = slide & greater(ft2, zero);
    const V3 cap = spring * (fmax / root(ft2));
    ft = pick(slide, ft, pick(capped, spring, cap));
    shear = pick(capped, shear,
                 pick(greater(kt, zero), V3{zero, zero, zero}, cap * (splat(-1.0) / kt)));
  }
  scatter3(live, p3, a.shear, shear);
  const V3 nxf = cross(n, ft);
  const V3 force = n * fn + ft;
  V3 ti = nxf * -cri, tj = nxf * -crj;
  if constexpr (kCdt) {
    const V mu_r = param(live, q, a.params, offsetof(ContactParams, mu_r));
    const V lever = param(live, q, a.params, offsetof(ContactParams, lever_factor)) * rstar;
    const V3 w = wi - wj;
    const V wmag = root(dot(w, w));
    const V3 wt = w - n * dot(w, n);
    const V3 m = pick(_mm512_cmp_pd_mask(wmag, zero, _CMP_NLE_UQ), V3{zero, zero, zero},
                      wt * (-mu_r * fe * lever / wmag));  // zero where wmag <= 0, as CdtRolling
    ti = ti + m;
    tj = tj - m;
  }
  _mm512_store_pd(out.fx, force.x);
  _mm512_store_pd(out.fy, force.y);
  _mm512_store_pd(out.fz, force.z);
  _mm512_store_pd(out.tix, ti.x);
  _mm512_store_pd(out.tiy, ti.y);
  _mm512_store_pd(out.tiz, ti.z);
  _mm512_store_pd(out.tjx, tj.x);
  _mm512_store_pd(out.tjy, tj.y);
  _mm512_store_pd(out.tjz, tj.z);
}

}  // namespace talus::lanes
#endif
