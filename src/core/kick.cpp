// The half-kick pass, compiled once per SIMD target (Google Highway, core/simd-inl.hpp) and run
// on the best one the CPU has.
#include "core/kick.hpp"

#include <algorithm>

#include "core/simd.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "core/kick.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>

#include "core/simd-inl.hpp"

HWY_BEFORE_NAMESPACE();
namespace talus {
namespace HWY_NAMESPACE {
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

using V = hn::Vec<DReal>;
using DFloat = hn::Rebind<float, DReal>;  // as many floats as the doubles of a vector

/// n particles' Vec3s as they lie in memory: 3n Reals, three vectors (lane l of vector q holds
/// component (q n + l) mod 3 of particle (q n + l) / 3). A kick is the same operation on every
/// component, so it runs on this layout as it is; only the per-particle scalars are spread onto
/// their particle's three lanes, and the norms gather each particle's components.
struct Flat {
  V a, b, c;
};
inline Flat load(const Vec3* p, std::size_t n) {
  const DReal d;
  const Real* r = &p->x;
  return {hn::LoadU(d, r), hn::LoadU(d, r + n), hn::LoadU(d, r + 2 * n)};
}
inline void store(const Flat& f, Vec3* p, std::size_t n) {
  const DReal d;
  Real* r = &p->x;
  hn::StoreU(f.a, d, r);
  hn::StoreU(f.b, d, r + n);
  hn::StoreU(f.c, d, r + 2 * n);
}
/// kick() on every component: a h + v, fused.
inline Flat kick(const Flat& v, const Flat& a, const Flat& h) {
  const DReal d;
  return {fma(d, a.a, h.a, v.a), fma(d, a.b, h.b, v.b), fma(d, a.c, h.c, v.c)};
}
/// norm2_fma() of each particle.
inline V norm2_fma(V x, V y, V z) {
  const DReal d;
  return fma(d, z, z, fma(d, y, y, x * x));
}

/// r's velocity box widened to the lanes' boxes lo and hi (flat blocks, taken apart by particle
/// with by_particle).
template <class ByParticle>
HWY_INLINE void widen_box(KickFlags& r, const Flat& lo, const Flat& hi, ByParticle& by_particle) {
  const DReal d;
  V lx, ly, lz, hx, hy, hz;
  by_particle(lo, lx, ly, lz);
  by_particle(hi, hx, hy, hz);
  r.vlo = min3(r.vlo, {hn::GetLane(hn::MinOfLanes(d, lx)), hn::GetLane(hn::MinOfLanes(d, ly)),
                       hn::GetLane(hn::MinOfLanes(d, lz))});
  r.vhi = max3(r.vhi, {hn::GetLane(hn::MaxOfLanes(d, hx)), hn::GetLane(hn::MaxOfLanes(d, hy)),
                       hn::GetLane(hn::MaxOfLanes(d, hz))});
}

/// The scalar pass on a vector of particles at a time (the arithmetic of each particle is the
/// same in a lane as one at a time), the rest and any vector with an unstable particle one at a
/// time.
template <bool FinishPrevious>
KickFlags vector_pass(std::size_t begin, std::size_t end, const KickArrays& a, const KickParams& p) {
  const DReal d;
  const std::size_t n = hn::Lanes(d);
  if (n == 1) return scalar_pass<FinishPrevious>(begin, end, a, p);
  KickFlags r;
  // Which particle and component each lane of a flat block holds.
  HWY_ALIGN std::int64_t of[3][kMaxRealLanes];
  HWY_ALIGN Real g_lanes[3][kMaxRealLanes];
  for (std::size_t q = 0; q < 3; ++q)
    for (std::size_t l = 0; l < n; ++l) {
      of[q][l] = static_cast<std::int64_t>((q * n + l) / 3);
      g_lanes[q][l] = p.g[static_cast<int>((q * n + l) % 3)];
    }
  const auto to0 = hn::SetTableIndices(d, of[0]), to1 = hn::SetTableIndices(d, of[1]),
             to2 = hn::SetTableIndices(d, of[2]);
  auto spread = [&](V s) -> Flat {
    return {hn::TableLookupLanes(s, to0), hn::TableLookupLanes(s, to1), hn::TableLookupLanes(s, to2)};
  };
  const Flat g{hn::Load(d, g_lanes[0]), hn::Load(d, g_lanes[1]), hn::Load(d, g_lanes[2])};
  // A flat block's components by particle, through memory (a store forwards to the loads).
  HWY_ALIGN Real scratch[3 * kMaxRealLanes];
  auto by_particle = [&](const Flat& f, V& x, V& y, V& z) {
    hn::Store(f.a, d, scratch);
    hn::Store(f.b, d, scratch + n);
    hn::Store(f.c, d, scratch + 2 * n);
    hn::LoadInterleaved3(d, scratch, x, y, z);
  };
  const V h = hn::Set(d, 0.5 * p.dt);
  const Flat dt{hn::Set(d, p.dt), hn::Set(d, p.dt), hn::Set(d, p.dt)};
  const V limit2 = hn::Set(d, p.limit2), vmax2 = hn::Set(d, p.vmax2);
  const V inf = hn::Set(d, std::numeric_limits<Real>::infinity()), zero = hn::Zero(d);
  const V huge = hn::Set(d, KickFlags::kHuge), neg_huge = hn::Set(d, -KickFlags::kHuge);
  Flat lo{huge, huge, huge}, hi{neg_huge, neg_huge, neg_huge};
  auto moved = hn::Lt(zero, zero);  // none
  std::size_t i = begin;
  for (; i + n <= end; i += n) {
    const V inv_mass = hn::LoadU(d, a.inv_mass + i);
    const Flat hm = spread(h * inv_mass), hi_ = spread(h * hn::LoadU(d, a.inv_inertia + i));
    const Flat f = load(a.f + i, n), t = load(a.torque + i, n);
    Flat v = load(a.v + i, n), w = load(a.omega + i, n);
    if constexpr (FinishPrevious) {
      v = kick(v, f, hm);
      w = kick(w, t, hi_);
      V vx, vy, vz, wx, wy, wz;
      by_particle(v, vx, vy, vz);
      by_particle(w, wx, wy, wz);
      if (!hn::AllTrue(d, hn::And(norm2_fma(vx, vy, vz) <= vmax2, norm2_fma(wx, wy, wz) < inf))) {
        // an unstable particle: the scalar pass leaves it as it was, for the report
        r.widen(scalar_pass<true>(i, i + n, a, p));
        continue;
      }
    }
    const Flat v1 = kick(v, f, hm);
    const Flat x1 = kick(load(a.x + i, n), v1, dt);
    store(x1, a.x + i, n);
    store(v1, a.v + i, n);
    store(kick(w, t, hi_), a.omega + i, n);
    // the weight, +0 for a glued particle (inv_mass 0) as in the scalar pass
    const Flat m = spread(hn::LoadU(d, a.mass + i));
    const Flat keep = spread(hn::VecFromMask(d, inv_mass != zero));
    store({hn::And(g.a * m.a, keep.a), hn::And(g.b * m.b, keep.b), hn::And(g.c * m.c, keep.c)}, a.f + i, n);
    store({zero, zero, zero}, a.torque + i, n);
    V x, y, z;
    by_particle(x1, x, y, z);
    hn::Vec<DFloat> fx, fy, fz;
    hn::LoadInterleaved3(DFloat(), &a.x0[i].x, fx, fy, fz);
    moved = hn::Or(moved, norm2_fma(x - hn::PromoteTo(d, fx), y - hn::PromoteTo(d, fy),
                                    z - hn::PromoteTo(d, fz)) > limit2);
    lo = {hn::Min(lo.a, v1.a), hn::Min(lo.b, v1.b), hn::Min(lo.c, v1.c)};
    hi = {hn::Max(hi.a, v1.a), hn::Max(hi.b, v1.b), hn::Max(hi.c, v1.c)};
  }
  r.moved |= !hn::AllFalse(d, moved);
  widen_box(r, lo, hi, by_particle);
  r.widen(scalar_pass<FinishPrevious>(i, end, a, p));
  return r;
}

}  // namespace

KickFlags KickDrift(bool finish_previous, std::size_t begin, std::size_t end, const KickArrays& a,
                    const KickParams& p) {
  return finish_previous ? vector_pass<true>(begin, end, a, p) : vector_pass<false>(begin, end, a, p);
}
KickFlags KickDriftScalar(bool finish_previous, std::size_t begin, std::size_t end, const KickArrays& a,
                          const KickParams& p) {
  return finish_previous ? scalar_pass<true>(begin, end, a, p) : scalar_pass<false>(begin, end, a, p);
}

}  // namespace HWY_NAMESPACE
}  // namespace talus
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace talus {

HWY_EXPORT(KickDrift);

KickFlags kick_drift(bool finish_previous, std::size_t begin, std::size_t end, const KickArrays& a,
                     const KickParams& p) {
  return HWY_DYNAMIC_DISPATCH(KickDrift)(finish_previous, begin, end, a, p);
}

// The baseline target's copy: compiled for every x86-64 (or ARMv8) CPU, one particle at a time.
KickFlags kick_drift_scalar(bool finish_previous, std::size_t begin, std::size_t end, const KickArrays& a,
                            const KickParams& p) {
  return HWY_NAMESPACE::KickDriftScalar(finish_previous, begin, end, a, p);
}

}  // namespace talus
#endif
