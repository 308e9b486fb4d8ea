// The vector side of the lane-generic loops, for the SIMD target being compiled (Google Highway:
// each file that includes this is compiled once per target through hwy/foreach_target.h, and the
// best one the CPU has is chosen when it runs, core/simd.hpp). Highway's -inl convention: the
// guard below lets each target's pass through the file include this once.
//
// Every operation here is the IEEE operation a scalar loop performs on the same operands, so a
// loop written over a lane type gives the same bits with VecLanes as with ScalarLanes, whatever
// the width: additions, products, quotients and square roots are correctly rounded in any lane,
// and the one fused operation, fma(), is fused on every target (Highway's MulAdd is a product and
// a sum on targets without FMA: those lanes call std::fma instead).
#if defined(TALUS_CORE_SIMD_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TALUS_CORE_SIMD_INL_H_
#undef TALUS_CORE_SIMD_INL_H_
#else
#define TALUS_CORE_SIMD_INL_H_
#endif

#include <hwy/highway.h>

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "core/vec3.hpp"

HWY_BEFORE_NAMESPACE();
namespace talus {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

/// The vectors of doubles every vector loop uses: the CPU's width.
using DReal = hn::ScalableTag<Real>;
/// The most doubles a vector of any compiled target holds (AVX-512: 8), for fixed-size buffers.
constexpr std::size_t kMaxRealLanes = HWY_LANES(Real);

/// a b + c rounded once, on every target.
template <class D, class V = hn::VFromD<D>>
HWY_INLINE V fma(D d, V a, V b, V c) {
#if HWY_NATIVE_FMA
  (void)d;
  return hn::MulAdd(a, b, c);
#else
  using T = hn::TFromD<D>;
  HWY_ALIGN T x[hn::MaxLanes(d)], y[hn::MaxLanes(d)], z[hn::MaxLanes(d)];
  hn::Store(a, d, x);
  hn::Store(b, d, y);
  hn::Store(c, d, z);
  for (std::size_t l = 0; l < hn::Lanes(d); ++l) x[l] = std::fma(x[l], y[l], z[l]);
  return hn::Load(d, x);
#endif
}

/// For each 8-bit mask, the numbers of its set lanes in order, then zeros: a compress of up to
/// eight 32-bit lanes as one table lookup (compress_store). Built once, in read-only memory.
struct CompressTable {
  alignas(64) std::int32_t lanes[256][8];
};
constexpr CompressTable make_compress_table() {
  CompressTable t{};
  for (int bits = 0; bits < 256; ++bits) {
    int n = 0;
    for (int l = 0; l < 8; ++l)
      if ((bits >> l) & 1) t.lanes[bits][n++] = l;
  }
  return t;
}
inline constexpr CompressTable kCompressTable = make_compress_table();

/// The lanes of v (32-bit) where m is set, packed to the front and stored at p with a full store
/// (p has room for Lanes(d) from there); returns how many. Highway's own CompressStore and
/// Compress are slow here with GCC: on AVX-512 the store form is microcoded on AMD's cores, and
/// on the other targets each call copies a lookup table of up to 2 KB onto the stack (a
/// non-static constexpr array). AVX-512 compresses in a register; the others look up
/// kCompressTable.
template <class D, class V = hn::VFromD<D>, class M>
HWY_INLINE std::size_t compress_store(V v, M m, D d, hn::TFromD<D>* p) {
  static_assert(sizeof(hn::TFromD<D>) == 4, "32-bit lanes");
#if HWY_TARGET <= HWY_AVX3
  hn::StoreU(hn::Compress(v, m), d, p);
  return hn::CountTrue(d, m);
#else
  static_assert(hn::MaxLanes(D()) <= 8, "at most eight lanes a lookup");
  std::uint8_t bits[8] = {};
  hn::StoreMaskBits(d, m, bits);
  if constexpr (hn::MaxLanes(D()) == 1) {
    hn::StoreU(v, d, p);
  } else {
    const hn::RebindToSigned<D> di;
    const auto lanes = hn::LoadU(di, kCompressTable.lanes[bits[0]]);
    hn::StoreU(hn::TableLookupLanes(v, hn::IndicesFromVec(d, lanes)), d, p);
  }
  return static_cast<std::size_t>(__builtin_popcount(bits[0]));
#endif
}

/// Three vectors: the x, y and z of one Vec3 a lane. The operations are Vec3's, lane by lane,
/// each component in Vec3's order (dot: x x + y y, then + z z).
template <class V>
struct V3 {
  V x, y, z;
};
template <class V>
HWY_INLINE V3<V> operator+(const V3<V>& a, const V3<V>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class V>
HWY_INLINE V3<V> operator-(const V3<V>& a, const V3<V>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class V>
HWY_INLINE V3<V> operator*(const V3<V>& a, V s) {
  return {a.x * s, a.y * s, a.z * s};
}
template <class V>
HWY_INLINE V dot(const V3<V>& a, const V3<V>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class V>
HWY_INLINE V norm2(const V3<V>& a) {
  return dot(a, a);
}
template <class V>
HWY_INLINE V3<V> cross(const V3<V>& a, const V3<V>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

/// The lane type of core/scalar_lanes.hpp for vectors of tag D: one contact a lane.
template <class D = DReal>
struct VecLanes {
  using T = hn::VFromD<D>;
  using M = decltype(hn::FirstN(D(), 0));
  using V3 = HWY_NAMESPACE::V3<T>;
  static constexpr std::size_t kLanes = hn::MaxLanes(D());

  static T splat(Real c) { return hn::Set(D(), c); }
  static T sqrt(T a) { return hn::Sqrt(a); }
  static T abs(T a) { return hn::Abs(a); }
  static T neg(T a) { return hn::Neg(a); }
  static M lt(T a, T b) { return a < b; }
  static M gt(T a, T b) { return a > b; }
  static M le(T a, T b) { return a <= b; }
  static M both(M a, M b) { return hn::And(a, b); }
  static M but_not(M a, M b) { return hn::AndNot(b, a); }
  static bool any(M m) { return !hn::AllFalse(D(), m); }
  static T select(M m, T yes, T no) { return hn::IfThenElse(m, yes, no); }
  static V3 select(M m, const V3& yes, const V3& no) {
    return {select(m, yes.x, no.x), select(m, yes.y, no.y), select(m, yes.z, no.z)};
  }
  static T max0(T a) { return hn::IfThenElse(a < hn::Zero(D()), hn::Zero(D()), a); }
};

}  // namespace HWY_NAMESPACE
}  // namespace talus
HWY_AFTER_NAMESPACE();

#endif  // TALUS_CORE_SIMD_INL_H_
