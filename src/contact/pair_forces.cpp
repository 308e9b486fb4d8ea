// The pair loop, compiled once per SIMD target (Google Highway, core/simd-inl.hpp) and run on the
// best one the CPU has: the due-pair scan compares and packs a vector of pairs at a time, and the
// contact law takes one closed pair a lane.
#include "contact/pair_forces.hpp"

#include <omp.h>

#include <cmath>
#include <cstddef>
#include <type_traits>
#include <utility>

#include <fmt/format.h>

#include "contact/contact_kernel.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/simd.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "contact/pair_forces.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>

#include "core/simd-inl.hpp"

HWY_BEFORE_NAMESPACE();
namespace talus {
namespace HWY_NAMESPACE {

// The contact law in this target's namespace (contact/contact_kernel-inl.hpp).
#include "contact/contact_kernel-inl.hpp"

namespace {

// Closed pairs ahead of the one in hand whose partner's velocity, spin, mass and history are
// fetched early: the contact law waits on those loads otherwise. In lanes, the next batch's.
constexpr std::size_t kPrefetchAhead = 4;
// Due pairs ahead of the one in hand whose partner's position and radius the scan fetches early:
// where neighbours are a few um apart every pair is due at every step, and at 1e6 particles the
// partners one layer of cells along x are a plane of cells away in memory.
constexpr std::size_t kScanAhead = 16;

// Stage 1a, first step: the pairs [p0, p1) that may have closed (PairList::recheck) listed into
// `due`, without a branch: which are due changes from step to step, and a branch on it would be
// mispredicted on a good share of them. A vector of pairs at a time, the due pairs' numbers
// packed to the front (!(t_up < recheck): a NaN recheck is due, as in the scalar rest). Returns
// how many; `due` has room for p1 - p0 and the last vector's full store.
HWY_INLINE std::size_t list_due(const float* __restrict recheck, float t_up, std::uint32_t p0,
                                std::uint32_t p1, std::uint32_t* __restrict due) {
  const hn::ScalableTag<float> df;
  const hn::RebindToUnsigned<decltype(df)> du;
  const auto lanes = static_cast<std::uint32_t>(hn::Lanes(df));
  std::size_t n_due = 0;
  std::uint32_t q0 = p0;
  const auto t_vec = hn::Set(df, t_up);
  const auto lane = hn::Iota(du, 0);  // once: Iota is a store and a reload, slow inside the loop
  for (; q0 + lanes <= p1; q0 += lanes) {
    const auto is_due = hn::Not(t_vec < hn::LoadU(df, recheck + q0));
    n_due += compress_store(hn::Add(lane, hn::Set(du, q0)), hn::RebindMask(du, is_due), du, due + n_due);
  }
  for (std::uint32_t p = q0; p < p1; ++p) {
    due[n_due] = p;
    n_due += !(t_up < recheck[p]);
  }
  return n_due;
}

// Stage 1a, second step: each due pair, closed or open, without a branch on which (it changes
// from pair to pair): closed pairs go to out's closed list (out.count of them), open ones to its
// open list, with their squared distances and radius sums, for their rechecks. A pair that has
// opened since the last evaluation has its history slot (`slots` Reals) cleared. Returns the
// number of open pairs.
HWY_INLINE std::size_t sort_due(const ParticleStore& ps, PairList& pl, std::size_t slots, std::size_t n_due,
                                PairList::ClosedPairs& out) {
  const Vec3* __restrict const x = ps.x.data();
  const Real* __restrict const radius = ps.radius.data();
  const std::uint32_t* __restrict const row_of = pl.row.data();
  const std::uint32_t* __restrict const partner = pl.j.data();
  std::uint8_t* __restrict const touching = pl.touching.data();
  Real* __restrict const history = pl.history.data();
  const std::uint32_t* __restrict const due = out.due.data();
  std::uint32_t* __restrict const closed_row = out.row.data();
  std::uint32_t* __restrict const closed_pair = out.pair.data();
  std::uint32_t* __restrict const open = out.open.data();
  Real* __restrict const open_d2 = out.open_d2.data();
  Real* __restrict const open_rsum = out.open_rsum.data();
  std::size_t n_closed = 0, n_open = 0;
  for (std::size_t q = 0; q < n_due; ++q) {
    if (q + kScanAhead < n_due) {
      const std::uint32_t kn = partner[due[q + kScanAhead]];
      __builtin_prefetch(&x[kn]);
      __builtin_prefetch(&radius[kn]);
    }
    const std::uint32_t p = due[q], i = row_of[p], k = partner[p];
    const Real rsum = radius[i] + radius[k];
    const Real d2 = norm2(x[i] - x[k]);
    const bool apart = (d2 >= rsum * rsum) | (d2 == 0);  // (| : no branch on either)
    // Clear a pair's history only on the step it opens (rare: a branch the predictor gets).
    if (apart & (touching[p] != 0)) std::fill_n(history + p * slots, slots, Real{0});
    touching[p] = !apart;
    closed_row[n_closed] = i;
    closed_pair[n_closed] = p;
    n_closed += !apart;
    open[n_open] = p;
    open_d2[n_open] = d2;
    open_rsum[n_open] = rsum;
    n_open += apart;
  }
  out.count = n_closed;
  return n_open;
}

// Stage 1a, third step: the open pairs' rechecks, a vector at a time: a lower bound of the gap
// (sqrt in single precision is within 2^-22 of the distance, both roundings, and (1 - 2^-20)
// takes it below), and half of it added to the travel, less the margin, rounded down to single
// precision (as t_up, rounded up in scan_rows). The lanes past the last open pair compute from
// leftovers and are not stored.
HWY_INLINE void set_rechecks(const PairList::ClosedPairs& out, std::size_t n_open, Real travel, Real margin,
                             float* __restrict recheck) {
  const std::uint32_t* __restrict const open = out.open.data();
  const Real* __restrict const open_d2 = out.open_d2.data();
  const Real* __restrict const open_rsum = out.open_rsum.data();
  const DReal d;
  const hn::Rebind<float, DReal> dfr;
  const std::size_t width = hn::Lanes(d);
  const auto below = hn::Set(d, 1 - 0x1p-20), half = hn::Set(d, 0.5), ulp = hn::Set(d, 0x1p-23);
  const auto t = hn::Set(d, travel), m = hn::Set(d, margin);
  HWY_ALIGN float next_f[kMaxRealLanes];
  for (std::size_t o = 0; o < n_open; o += width) {
    const auto d_low = hn::PromoteTo(d, hn::Sqrt(hn::DemoteTo(dfr, hn::LoadU(d, open_d2 + o)))) * below;
    const auto next = (t + half * (d_low - hn::LoadU(d, open_rsum + o))) - m;
    hn::Store(hn::DemoteTo(dfr, next - hn::Abs(next) * ulp), dfr, next_f);
    const std::size_t used = std::min(width, n_open - o);
    for (std::size_t l = 0; l < used; ++l) recheck[open[o + l]] = next_f[l];
  }
}

// Stage 1a: the scan. Finds the closed pairs of rows [begin, end) and lists them, in pair order,
// as (row, pair); clears the history slot (`slots` Reals) of pairs that have opened and sets when
// each open pair checked now needs checking again. Loops of their own: most entries are apart,
// and with the contact law beside them the compiler keeps no registers for the scan.
void scan_rows(const ParticleStore& ps, PairList& pl, Real travel, std::size_t slots, std::size_t begin,
               std::size_t end, PairList::ClosedPairs& out) {
  // The travel in single precision, above its value (rounding to nearest moves a normal value by
  // at most 2^-24 of itself, so one 2^-23 up stays above; a subnormal by 1e-45 m, far inside
  // recheck_margin): a pair is skipped only while T <= t_up < recheck.
  const float t_up = static_cast<float>(travel + travel * 0x1p-23);
  const std::uint32_t p0 = pl.offset[begin], p1 = pl.offset[end];
  const std::size_t lanes = hn::Lanes(hn::ScalableTag<float>());
  // (grown only: a resize down and up again would clear what is then overwritten)
  auto room = [](auto& v, std::size_t size) {
    if (v.size() < size) v.resize(size);
  };
  room(out.due, p1 - p0 + lanes);  // and the last vector's full store
  const std::size_t n_due = list_due(pl.recheck.data(), t_up, p0, p1, out.due.data());
  room(out.row, n_due);
  room(out.pair, n_due);
  room(out.open, n_due + lanes);
  room(out.open_d2, n_due + lanes);
  room(out.open_rsum, n_due + lanes);
  const std::size_t n_open = sort_due(ps, pl, slots, n_due, out);
  set_rechecks(out, n_open, travel, pl.recheck_margin, pl.recheck.data());
}

/// The arrays a closed pair reads and writes.
struct PairArrays {
  const Vec3* __restrict x;
  const Vec3* __restrict v;
  const Vec3* __restrict omega;
  const Real* __restrict radius;
  const Real* __restrict mass;
  const ContactParams* __restrict params;
  Real* __restrict history;  // the pairs' slots (PairList::history)
};

/// Which particle or pair of a closed pair an array is read at: i, k, the particle whose
/// velocity and spin are k's (k, or the owner of a local image), the pair itself.
enum Side { kI, kK, kMoving, kPair, kSides };

/// One closed pair, for ScalarLanes.
struct OnePair {
  std::uint32_t at[kSides];
  std::size_t slot;  // its history's first Real (the pair times the slot size)
  const ContactParams* p;
  bool only_i_fixed, only_k_fixed;
  Real real(const Real* base, Side s) const { return base[at[s]]; }
  Vec3 vec3(const Vec3* base, Side s) const { return base[at[s]]; }
  /// The vector at `offset` of the pair's history slot, and its write-back.
  Vec3 history(const Real* base, std::size_t offset) const {
    const Real* h = base + slot + offset;
    return {h[0], h[1], h[2]};
  }
  void put_history(Real* base, std::size_t offset, const Vec3& a) const {
    Real* h = base + slot + offset;
    h[0] = a.x;
    h[1] = a.y;
    h[2] = a.z;
  }
  template <class Normal>
  const auto& normal() const {
    return Normal::of(*p);
  }
  const TangentialParams& tangential() const { return p->tangential; }
  template <class Rolling>
  decltype(auto) rolling() const {
    return Rolling::of(*p);
  }
};

/// A vector of closed pairs, one a lane, for VecLanes: the numbers are filled one lane at a time
/// by the caller and every array is read at them. Lanes past the last pair repeat it, so
/// that every load reads a real pair and the stores write its history twice, alike.
struct LaneBatch {
  using L = VecLanes<DReal>;
  using T = L::T;
  using V3 = L::V3;
  static constexpr std::size_t kRow = sizeof(ContactParams) / sizeof(Real);
  static_assert(sizeof(ContactParams) % sizeof(Real) == 0, "ContactParams rows are read by Real");
  HWY_ALIGN std::int64_t at[2][kMaxRealLanes];  // i's and k's numbers (kI, kK)
  // 3 times each side's number: a Vec3's first Real; for kPair the first Real of the pair's
  // history slot (read one lane at a time)
  HWY_ALIGN std::int64_t at3[kSides][kMaxRealLanes];
  HWY_ALIGN std::int64_t row[kMaxRealLanes];  // the pair's ContactParams, in Reals
  // the pairs' flags, a bit a lane in the first byte (the bytes LoadMaskBits may read)
  std::uint8_t tensile[8], rotate[8], only_i_fixed[8], only_k_fixed[8];

#if HWY_MAX_BYTES >= 32 && !HWY_HAVE_SCALABLE
  using V3x4 = HWY_NAMESPACE::V3<hn::Vec<hn::CappedTag<Real, 4>>>;
#endif
  static hn::Vec<hn::RebindToSigned<DReal>> index(const std::int64_t* a) {
    return hn::Load(hn::RebindToSigned<DReal>(), a);
  }
  TALUS_INLINE T real(const Real* base, Side s) const {
    if (one_sphere) return hn::Set(DReal(), base[0]);
    return hn::GatherIndex(DReal(), base, index(at[s]));  // (the law reads i's and k's)
  }
  /// Whether every particle has particle 0's radius and mass (the two arrays real() reads): then
  /// they are read there, and what the law computes from them alone is the same for every pair.
  bool one_sphere = false;
  /// Three Reals from b at each lane's at3[s].
  TALUS_INLINE V3 reals3(const Real* b, Side s) const {
#if HWY_MAX_BYTES >= 32 && !HWY_HAVE_SCALABLE
    // Where a vector holds 4 or 8 Reals: each lane's three as one row of four (the fourth masked
    // off, so nothing past the array is read), four rows transposed at a time: the same Reals as
    // three gathers, for less (with put_history's stores, 10 % of BM_PairForces on an AMD EPYC).
    const hn::CappedTag<Real, 4> d4;
    const auto three = hn::FirstN(d4, 3);
    auto quad = [&](std::size_t l) {  // lanes l .. l + 3
      const auto r0 = hn::MaskedLoad(three, d4, b + at3[s][l]),
                 r1 = hn::MaskedLoad(three, d4, b + at3[s][l + 1]);
      const auto r2 = hn::MaskedLoad(three, d4, b + at3[s][l + 2]),
                 r3 = hn::MaskedLoad(three, d4, b + at3[s][l + 3]);
      // [x0 x1 z0 z1], [y0 y1 - -], [x2 x3 z2 z3], [y2 y3 - -]
      const auto t0 = hn::InterleaveLower(d4, r0, r1), t1 = hn::InterleaveUpper(d4, r0, r1);
      const auto t2 = hn::InterleaveLower(d4, r2, r3), t3 = hn::InterleaveUpper(d4, r2, r3);
      return V3x4{hn::ConcatLowerLower(d4, t2, t0), hn::ConcatLowerLower(d4, t3, t1),
                  hn::ConcatUpperUpper(d4, t2, t0)};
    };
#if HWY_MAX_BYTES == 32
    return quad(0);
#else
    static_assert(hn::MaxLanes(DReal()) == 8, "rows of four fill 4 or 8 lanes");
    const V3x4 lo = quad(0), hi = quad(4);
    return {hn::Combine(DReal(), hi.x, lo.x), hn::Combine(DReal(), hi.y, lo.y),
            hn::Combine(DReal(), hi.z, lo.z)};
#endif
#else
    const auto i3 = index(at3[s]);
    return {hn::GatherIndex(DReal(), b, i3), hn::GatherIndex(DReal(), b + 1, i3),
            hn::GatherIndex(DReal(), b + 2, i3)};
#endif
  }
  TALUS_INLINE V3 vec3(const Vec3* base, Side s) const { return reals3(&base->x, s); }
  TALUS_INLINE V3 history(const Real* base, std::size_t offset) const { return reals3(base + offset, kPair); }
  TALUS_INLINE void put_history(Real* base, std::size_t offset, const V3& a) const {
    Real* b = base + offset;
#if HWY_MAX_BYTES >= 32 && !HWY_HAVE_SCALABLE
    // The inverse of reals3's transpose: four lanes' three Reals as rows, each stored alone
    // (scatters are slower still than gathers).
    const hn::CappedTag<Real, 4> d4;
    auto quad = [&](std::size_t l, hn::Vec<decltype(d4)> x, hn::Vec<decltype(d4)> y,
                    hn::Vec<decltype(d4)> z) {
      // [x0 y0 x2 y2], [x1 y1 x3 y3], [z0 z0 z2 z2], [z1 z1 z3 z3]
      const auto t0 = hn::InterleaveLower(d4, x, y), t1 = hn::InterleaveUpper(d4, x, y);
      const auto t2 = hn::InterleaveLower(d4, z, z), t3 = hn::InterleaveUpper(d4, z, z);
      store3(hn::ConcatLowerLower(d4, t2, t0), b + at3[kPair][l]);
      store3(hn::ConcatLowerLower(d4, t3, t1), b + at3[kPair][l + 1]);
      store3(hn::ConcatUpperUpper(d4, t2, t0), b + at3[kPair][l + 2]);
      store3(hn::ConcatUpperUpper(d4, t3, t1), b + at3[kPair][l + 3]);
    };
#if HWY_MAX_BYTES == 32
    quad(0, a.x, a.y, a.z);
#else
    const hn::Half<DReal> dh;
    quad(0, hn::LowerHalf(dh, a.x), hn::LowerHalf(dh, a.y), hn::LowerHalf(dh, a.z));
    quad(4, hn::UpperHalf(dh, a.x), hn::UpperHalf(dh, a.y), hn::UpperHalf(dh, a.z));
#endif
#else
    const auto i3 = index(at3[kPair]);
    hn::ScatterIndex(a.x, DReal(), b, i3);
    hn::ScatterIndex(a.y, DReal(), b + 1, i3);
    hn::ScatterIndex(a.z, DReal(), b + 2, i3);
#endif
  }
#if HWY_MAX_BYTES >= 32 && !HWY_HAVE_SCALABLE
  /// The first three Reals of a row of four, at p (and nothing past them).
  TALUS_INLINE static void store3(hn::Vec<hn::CappedTag<Real, 4>> row, Real* p) {
    const hn::CappedTag<Real, 4> d4;
#if HWY_MAX_BYTES == 64
    hn::BlendedStore(row, hn::FirstN(d4, 3), d4, p);  // a masked store: as fast as a plain one
#else
    const hn::Half<decltype(d4)> d2;  // (AVX2's masked store is no plain store: two plain ones)
    hn::StoreU(hn::LowerHalf(d2, row), d2, p);
    p[2] = hn::GetLane(hn::UpperHalf(d2, row));
#endif
  }
#endif
  /// Whether every lane's pair has the same ContactParams (one material pair: most beds).
  bool one_row = false;
  /// The field at `offset` of each lane's ContactParams: one value for all where the rows agree.
  T field(const ContactParams* params, std::size_t offset) const {
    const Real* base = reinterpret_cast<const Real*>(reinterpret_cast<const char*>(params) + offset);
    if (one_row) return hn::Set(DReal(), base[row[0]]);
    return hn::GatherIndex(DReal(), base, index(row));
  }
  static L::M mask(const std::uint8_t* bits) { return hn::LoadMaskBits(DReal(), bits); }

  /// Only the fields that the chosen sub-models read are gathered: gathers are slow. The flags
  /// come as masks, filled with the numbers.
  const ContactParams* table = nullptr;
#define TALUS_FIELD(f) field(table, offsetof(ContactParams, f))
  template <class Normal>
  auto normal() const {
    if constexpr (std::is_same_v<Normal, HertzNormal>) {
      return BasicHertzParams<T, L::M>{TALUS_FIELD(hertz.K),       TALUS_FIELD(hertz.sn_coef),
                                       TALUS_FIELD(hertz.kt_coef), TALUS_FIELD(hertz.damp_n),
                                       TALUS_FIELD(hertz.damp_t),  mask(tensile)};
    } else {
      static_assert(std::is_same_v<Normal, HookeNormal>, "a normal law without lanes");
      return BasicHookeParams<T, L::M>{TALUS_FIELD(hooke.k_n), TALUS_FIELD(hooke.k_t),
                                       TALUS_FIELD(hooke.damp_n), TALUS_FIELD(hooke.damp_t), mask(tensile)};
    }
  }
  BasicTangentialParams<T, L::M> tangential() const { return {TALUS_FIELD(tangential.mu), mask(rotate)}; }
  template <class Rolling>
  auto rolling() const {
    if constexpr (std::is_same_v<Rolling, CdtRolling>) {
      return BasicCdtParams<T>{TALUS_FIELD(cdt.mu_r), TALUS_FIELD(cdt.lever_factor)};
    } else if constexpr (std::is_same_v<Rolling, EpsdRolling>) {
      return BasicEpsdParams<T>{TALUS_FIELD(epsd.mu_r), TALUS_FIELD(epsd.eta_r),
                                TALUS_FIELD(epsd.lever_factor), TALUS_FIELD(epsd.projected)};
    } else {
      return NoRollingParams{};
    }
  }
#undef TALUS_FIELD
};

/// The contact of one closed pair, or of one a lane (G: OnePair or LaneBatch, with L): its
/// geometry, the contact law, its histories written back. The same operations in the same order
/// for either, so a pair gets the same bits in any lane.
template <class Normal, class Rolling, class L, class G>
TALUS_INLINE BasicContactOutput<L> closed_pair(const G& g, const PairArrays& a, Real dt,
                                               typename L::M only_i_fixed, typename L::M only_k_fixed) {
  using T = typename L::T;
  using V3 = typename L::V3;
  const T zero = L::splat(0);
  const V3 r = g.vec3(a.x, kI) - g.vec3(a.x, kK);
  const T ri = g.real(a.radius, kI), rk = g.real(a.radius, kK);
  const T rsum = ri + rk;
  const T d = L::sqrt(norm2(r));
  const T delta = rsum - d;
  const T mi = g.real(a.mass, kI), mk = g.real(a.mass, kK);
  const T rstar = ri * rk / rsum;
  T inertia_r = zero;
  if constexpr (Rolling::kSpring) {
    // I_r = (1/(I_i + m_i r_i^2) + 1/(I_j + m_j r_j^2))^-1 with I = 2/5 m r^2
    const T ii = L::splat(1.4) * mi * ri * ri, ik = L::splat(1.4) * mk * rk * rk;
    const T one = L::splat(1.0);
    inertia_r = L::select(only_k_fixed, ii, L::select(only_i_fixed, ik, one / (one / ii + one / ik)));
  }
  const auto& np = g.template normal<Normal>();
  const auto& tp = g.tangential();
  const auto& rp = g.template rolling<Rolling>();
  T rolling_lever = zero;  // (read by the rolling laws only)
  if constexpr (!std::is_same_v<Rolling, NoRolling>) rolling_lever = rp.lever_factor * rstar;
  // (aggregate initialisation: a struct of vectors built by a default constructor is compiled
  // outside the target on some of them)
  const BasicContactInput<L> in{
      .n = r * (L::splat(1.0) / d),
      .delta = delta,
      .rstar = rstar,
      // A glued partner is immovable, so the pair is the free sphere against a wall: m* (and
      // EPSD's I_r) are the free particle's, as LAMMPS/LIGGGHTS do for frozen particles;
      // otherwise the damping (gamma ~ sqrt(m*)) would give the wrong restitution.
      .mstar = L::select(only_k_fixed, mi, L::select(only_i_fixed, mk, mi * mk / (mi + mk))),
      .cri = ri - L::splat(0.5) * delta,
      .crj = rk - L::splat(0.5) * delta,
      .vrel = g.vec3(a.v, kI) - g.vec3(a.v, kMoving),
      .wi = g.vec3(a.omega, kI),
      .wj = g.vec3(a.omega, kMoving),
      .inertia_r = inertia_r,
      .rolling_lever = rolling_lever,
  };
  using Slot = HistoryLayout<Normal, Rolling>;
  V3 shear = g.history(a.history, Slot::kShear);
  V3 rolling{zero, zero, zero};
  if constexpr (Rolling::kSpring) rolling = g.history(a.history, Slot::kRolling);
  // (qualified: talus has the one-lane copy of the law too, which argument lookup would find)
  const BasicContactOutput<L> out =
      HWY_NAMESPACE::contact_kernel<Normal, Rolling, L>(np, tp, rp, in, L::splat(dt), shear, rolling);
  g.put_history(a.history, Slot::kShear, shear);
  if constexpr (Rolling::kSpring) g.put_history(a.history, Slot::kRolling, rolling);
  return out;
}

/// What the loops over closed pairs read (stage 1b): the particles' and pairs' arrays, and the
/// closed pairs of the scan, (rows[c], pairs[c]) for c < m.
struct ClosedArrays {
  const PairArrays& arrays;
  const std::uint8_t* __restrict fixed;
  // every particle (ghosts too) of one material, radius and mass, and none fixed: every pair has
  // one ContactParams row (uniform_row, that material's with itself) and no fixed side
  bool uniform;
  std::uint32_t uniform_row;
  const std::uint32_t* __restrict partner;
  const std::uint32_t* __restrict rows;
  const std::uint32_t* __restrict pairs;
  std::size_t m;
};

/// v times the constant K, by shifts and adds (not every target multiplies 64-bit lanes).
template <std::size_t K, class V>
TALUS_INLINE V times(V v) {
  static_assert(K < 256, "a history slot of fewer than 256 Reals");
  V sum = hn::Zero(hn::DFromV<V>());
  auto bit = [&]<std::size_t b>() {
    if constexpr (((K >> b) & 1) != 0) sum = hn::Add(sum, hn::ShiftLeft<b>(v));
  };
  [&]<std::size_t... b>(std::index_sequence<b...>) { (bit.template operator()<b>(), ...); }
  (std::make_index_sequence<8>());
  return sum;
}

/// A vector of closed pairs' numbers, one pair a lane (32-bit lanes, as many as DReal's).
using DIndex = hn::Rebind<std::uint32_t, DReal>;
using VIndex = hn::Vec<DIndex>;
struct LaneNumbers {
  VIndex i, p, k, moving;  // the row's particle, the pair, its partner, the partner's mover
};

// Stage 1b in lanes: a vector of closed pairs at a time; `take` then takes them one by one in
// pair order. kUniform: c.uniform, so that the lanes skip the materials and the fixed flags (one
// row for every lane, its flags in every lane, no fixed side). Each batch's numbers come as
// vectors (`numbers`: no lane by lane work, and no branch on whether a partner is an image, which
// changes from pair to pair; past the end, the last pair again), one batch ahead, so that its
// partners' data are fetched early.
template <class Normal, class Rolling, bool kUniform, class Ops>
HWY_INLINE void lane_pairs_of(const ClosedArrays& c, Real dt, Ops& ops) {
  constexpr std::size_t kSlot = HistoryLayout<Normal, Rolling>::kSize;
  using L = LaneBatch::L;
  const std::size_t width = hn::Lanes(DReal()), m = c.m;
  const ContactParams* __restrict const params = c.arrays.params;
  const std::uint8_t* __restrict const fixed = c.fixed;
  const std::uint32_t* __restrict const rows = c.rows;
  const std::uint32_t* __restrict const pairs = c.pairs;
  const std::uint32_t* __restrict const partner = c.partner;
  const DIndex du;
  const hn::RebindToSigned<DIndex> di;
  const hn::Rebind<std::uint64_t, DReal> d64;
  const hn::RebindToSigned<decltype(d64)> ds64;
  auto numbers = [&](std::size_t c0) {
    LaneNumbers e;
    if (c0 + width <= m) {
      e.i = hn::LoadU(du, rows + c0);
      e.p = hn::LoadU(du, pairs + c0);
    } else {
      const auto at = hn::BitCast(di, hn::Min(hn::Iota(du, static_cast<std::uint32_t>(c0)),
                                              hn::Set(du, static_cast<std::uint32_t>(m - 1))));
      e.i = hn::GatherIndex(du, rows, at);
      e.p = hn::GatherIndex(du, pairs, at);
    }
    e.k = hn::GatherIndex(du, partner, hn::BitCast(di, e.p));
    e.moving = ops.moving(e.k);
    return e;
  };
  auto put = [&](VIndex v, auto times_k, std::int64_t* to) {
    hn::Store(hn::BitCast(ds64, times_k(hn::PromoteTo(d64, v))), ds64, to);
  };
  auto by3 = [](auto v) { return times<3>(v); };
  LaneBatch b;
  b.table = params;
  const ContactParams& row = params[c.uniform_row];
  b.one_row = b.one_sphere = kUniform;
  b.row[0] = static_cast<std::int64_t>(c.uniform_row * LaneBatch::kRow);
  const std::uint32_t all = (1u << width) - 1;
  LaneNumbers next = m > 0 ? numbers(0) : LaneNumbers{};
  for (std::size_t c0 = 0; c0 < m; c0 += width) {
    const std::size_t used = std::min(width, m - c0);
    const LaneNumbers now = next;
    if (c0 + width < m) {
      next = numbers(c0 + width);
      ops.fetch_ahead(next, std::min(width, m - c0 - width), !kUniform);
    }
    put(now.i, by3, b.at3[kI]);
    put(now.k, by3, b.at3[kK]);
    put(now.moving, by3, b.at3[kMoving]);
    put(
        now.p, [](auto v) { return times<kSlot>(v); }, b.at3[kPair]);
    std::uint32_t tensile = kUniform && Normal::of(row).tensile ? all : 0;
    std::uint32_t rotate = kUniform && row.tangential.rotate_history ? all : 0;
    std::uint32_t only_i_fixed = 0, only_k_fixed = 0;
    if constexpr (!kUniform) {
      put(
          now.i, [](auto v) { return v; }, b.at[kI]);
      put(
          now.k, [](auto v) { return v; }, b.at[kK]);
      for (std::size_t l = 0; l < width; ++l) {
        const auto i = static_cast<std::uint32_t>(b.at[kI][l]), k = static_cast<std::uint32_t>(b.at[kK][l]);
        const std::uint32_t q = ops.param_row(i, k);
        b.row[l] = static_cast<std::int64_t>(q * LaneBatch::kRow);
        b.one_row = l == 0 || (b.one_row && b.row[l] == b.row[0]);
        tensile |= std::uint32_t{Normal::of(params[q]).tensile} << l;
        rotate |= std::uint32_t{params[q].tangential.rotate_history} << l;
        only_i_fixed |= std::uint32_t{fixed[i] && !fixed[k]} << l;
        only_k_fixed |= std::uint32_t{fixed[k] && !fixed[i]} << l;
      }
    }
    b.tensile[0] = static_cast<std::uint8_t>(tensile);
    b.rotate[0] = static_cast<std::uint8_t>(rotate);
    b.only_i_fixed[0] = static_cast<std::uint8_t>(only_i_fixed);
    b.only_k_fixed[0] = static_cast<std::uint8_t>(only_k_fixed);
    const BasicContactOutput<L> r = closed_pair<Normal, Rolling, L>(
        b, c.arrays, dt, LaneBatch::mask(b.only_i_fixed), LaneBatch::mask(b.only_k_fixed));
    ops.take_lanes(c0, used, r, now.moving);
  }
}

template <class Normal, class Rolling, class Ops>
HWY_INLINE void lane_pairs(const ClosedArrays& c, Real dt, Ops& ops) {
  if (c.uniform)
    lane_pairs_of<Normal, Rolling, true>(c, dt, ops);
  else
    lane_pairs_of<Normal, Rolling, false>(c, dt, ops);
}

// Stage 1b one closed pair at a time (ops as lane_pairs').
template <class Normal, class Rolling, class Ops>
HWY_INLINE void one_pairs(const ClosedArrays& c, Real dt, Ops& ops) {
  constexpr std::size_t kSlot = HistoryLayout<Normal, Rolling>::kSize;
  const std::size_t m = c.m;
  const ContactParams* __restrict const params = c.arrays.params;
  const std::uint8_t* __restrict const fixed = c.fixed;
  const std::uint32_t* __restrict const rows = c.rows;
  const std::uint32_t* __restrict const pairs = c.pairs;
  const std::uint32_t* __restrict const partner = c.partner;
  for (std::size_t e = 0; e < m; ++e) {
    const std::uint32_t i = rows[e], p = pairs[e], k = partner[p];
    if (e + kPrefetchAhead < m) ops.fetch_ahead(pairs[e + kPrefetchAhead]);
    const bool fixed_i = fixed[i] != 0, fixed_k = fixed[k] != 0;
    const OnePair one{{i, k, ops.moving(k), p},
                      kSlot * p,
                      &params[ops.param_row(i, k)],
                      fixed_i && !fixed_k,
                      fixed_k && !fixed_i};
    const auto out =
        closed_pair<Normal, Rolling, ScalarLanes>(one, c.arrays, dt, one.only_i_fixed, one.only_k_fixed);
    ops.take(e, out.force_i, out.torque_i, out.torque_j);
  }
}

/// Where the results of stage 1b go, and what both of its loops look up on the way (`ops` of
/// lane_pairs and one_pairs). A closed pair's result is taken in pair order: i's side summed over
/// its row, then added to f[i]; j's side queued for the share that owns k (or owns the particle
/// k images), and with fold_images for that particle itself: an image's force and torque are its
/// owner's (a shifted copy).
struct PairResults {
  Vec3* __restrict f;
  Vec3* __restrict torque;
  const std::uint32_t* __restrict rows;  // the closed pairs, (rows[c], pairs[c]) for c < m
  const std::uint32_t* __restrict pairs;
  std::size_t m;
  const std::uint32_t* __restrict partner;
  const std::uint32_t* __restrict ghost_owner;
  std::size_t n_ghosts;
  const MaterialIndex* __restrict material;
  const PairArrays& arrays;
  std::size_t n, n_materials, slot;  // owned particles, the table's materials, Reals a history
  bool fold_images, keep_rows;
  std::vector<PairList::JSide>& queues;
  const Split& split;
  Vec3 fi{}, ti{};  // the row in hand's i side so far

  /// The particle whose velocity and spin are k's: a local image is its owner, shifted (the kick
  /// refreshes only the images' positions, ParticleStore::update_image_positions), and its j side
  /// is queued for it.
  TALUS_INLINE std::uint32_t moving(std::uint32_t k) const {
    return fold_images && k >= n ? ghost_owner[k - n] : k;
  }
  /// The same for a vector of partners: the images' owners gathered (all lanes', clamped, so
  /// that no branch waits on which lanes are images).
  TALUS_INLINE VIndex moving(VIndex k) const {
    if (!fold_images || n_ghosts == 0) return k;
    const DIndex du;
    const auto nv = hn::Set(du, static_cast<std::uint32_t>(n));
    const auto image = hn::Not(hn::Lt(k, nv));
    const auto at = hn::BitCast(hn::RebindToSigned<DIndex>(), hn::IfThenElseZero(image, hn::Sub(k, nv)));
    return hn::IfThenElse(image, hn::GatherIndex(du, ghost_owner, at), k);
  }

  TALUS_INLINE std::uint32_t param_row(std::uint32_t i, std::uint32_t k) const {
    return material[i] * static_cast<std::uint32_t>(n_materials) + material[k];
  }
  /// The data a closed pair ahead reads where they may be far: pair pn's history, its partner
  /// kn's mass (with `masses`), and the velocity and spin of kn's mover kvn.
  TALUS_INLINE void prefetch(std::uint32_t pn, std::uint32_t kn, std::uint32_t kvn, bool masses) const {
    __builtin_prefetch(&arrays.v[kvn]);
    __builtin_prefetch(&arrays.omega[kvn]);
    __builtin_prefetch(&arrays.history[pn * slot]);
    if (masses) __builtin_prefetch(&arrays.mass[kn]);
  }
  /// The same for closed pair pn ahead.
  TALUS_INLINE void fetch_ahead(std::uint32_t pn) const {
    const std::uint32_t kn = partner[pn];
    prefetch(pn, kn, moving(kn), true);
  }
  /// The same for the first `used` lanes of a batch ahead (the masses only with `masses`).
  TALUS_INLINE void fetch_ahead(const LaneNumbers& e, std::size_t used, bool masses) const {
    const DIndex du;
    HWY_ALIGN std::uint32_t pn[kMaxRealLanes], kn[kMaxRealLanes], kvn[kMaxRealLanes];
    hn::Store(e.p, du, pn);
    hn::Store(e.k, du, kn);
    hn::Store(e.moving, du, kvn);
    for (std::size_t l = 0; l < used; ++l) prefetch(pn[l], kn[l], kvn[l], masses);
  }
  /// The share whose queue takes partner k's j side: the share that owns k, or the particle k
  /// images.
  TALUS_INLINE int share_of(std::uint32_t k) const { return split.share_of(k < n ? k : ghost_owner[k - n]); }
  TALUS_INLINE PairList::JSide& queue_of(std::uint32_t k) {
    return queues[static_cast<std::size_t>(share_of(k))];
  }
  /// Closed pair c's i side added to its row's sums (sum_f, sum_t), which go to f[i] and
  /// torque[i] at the row's last closed pair.
  TALUS_INLINE void add_i_side(std::size_t c, const Vec3& force_i, const Vec3& torque_i, Vec3& sum_f,
                               Vec3& sum_t) const {
    const std::uint32_t i = rows[c];
    sum_f += force_i;
    sum_t += torque_i;
    if (c + 1 == m || rows[c + 1] != i) {
      f[i] += sum_f;
      torque[i] += sum_t;
      sum_f = sum_t = Vec3{};
    }
  }
  /// Closed pair c's result.
  TALUS_INLINE void take(std::size_t c, const Vec3& force_i, const Vec3& torque_i, const Vec3& torque_j) {
    add_i_side(c, force_i, torque_i, fi, ti);
    const std::uint32_t k = partner[pairs[c]];
    queue_of(k).push(moving(k), -force_i, torque_j, rows[c], keep_rows);
  }
  /// The results of closed pairs c0 .. c0 + used - 1, a lane each, whose partners' movers are
  /// `movers`: i's sides as take's, one by one; the j sides appended to their queue as whole
  /// vectors where every lane's goes to one queue (with one thread, always).
  TALUS_INLINE void take_lanes(std::size_t c0, std::size_t used, const BasicContactOutput<LaneBatch::L>& r,
                               VIndex movers);
};

TALUS_INLINE void PairResults::take_lanes(std::size_t c0, std::size_t used,
                                          const BasicContactOutput<LaneBatch::L>& r, VIndex movers) {
  const DReal dr;
  HWY_ALIGN Real out[6][kMaxRealLanes];
  hn::Store(r.force_i.x, dr, out[0]);
  hn::Store(r.force_i.y, dr, out[1]);
  hn::Store(r.force_i.z, dr, out[2]);
  hn::Store(r.torque_i.x, dr, out[3]);
  hn::Store(r.torque_i.y, dr, out[4]);
  hn::Store(r.torque_i.z, dr, out[5]);
  const bool one_share = split.shares() == 1;
  int share = 0;
  bool together = true;
  Vec3 sum_f = fi, sum_t = ti;  // (locals, kept in registers across the lanes)
  for (std::size_t l = 0; l < used; ++l) {
    const std::size_t c = c0 + l;
    add_i_side(c, {out[0][l], out[1][l], out[2][l]}, {out[3][l], out[4][l], out[5][l]}, sum_f, sum_t);
    if (!one_share) {
      const int d = share_of(partner[pairs[c]]);
      together = together && (l == 0 || d == share);
      share = d;
    }
  }
  fi = sum_f;
  ti = sum_t;
  if (!together) {
    HWY_ALIGN Real tj[3][kMaxRealLanes];
    hn::Store(r.torque_j.x, dr, tj[0]);
    hn::Store(r.torque_j.y, dr, tj[1]);
    hn::Store(r.torque_j.z, dr, tj[2]);
    for (std::size_t l = 0; l < used; ++l) {
      const std::uint32_t i = rows[c0 + l], k = partner[pairs[c0 + l]];
      queue_of(k).push(moving(k), -Vec3{out[0][l], out[1][l], out[2][l]}, {tj[0][l], tj[1][l], tj[2][l]}, i,
                       keep_rows);
    }
    return;
  }
  PairList::JSide& to = queues[static_cast<std::size_t>(share)];
  to.make_room(hn::Lanes(dr), keep_rows);  // whole vectors stored; `used` of them kept
  const std::size_t at = to.count;
  hn::StoreInterleaved3(hn::Neg(r.force_i.x), hn::Neg(r.force_i.y), hn::Neg(r.force_i.z), dr,
                        &to.force[at].x);
  hn::StoreInterleaved3(r.torque_j.x, r.torque_j.y, r.torque_j.z, dr, &to.torque[at].x);
  hn::StoreU(movers, DIndex(), &to.k[at]);
  if (keep_rows)
    for (std::size_t l = 0; l < used; ++l) to.row[at + l] = rows[c0 + l];
  to.count += used;
}

// Stage 1b: the contact law on the closed pairs of stage 1a, their results taken by PairResults.
template <class Normal, class Rolling>
std::size_t i_sides(ParticleStore& ps, PairList& pl, const ContactTable& table, Real dt, Real travel,
                    bool fold_images, bool lanes, std::size_t begin, std::size_t end,
                    std::vector<PairList::JSide>& queues, PairList::ClosedPairs& closed, const Split& split) {
  constexpr std::size_t kSlot = HistoryLayout<Normal, Rolling>::kSize;  // == pl.history_size()
  scan_rows(ps, pl, travel, kSlot, begin, end, closed);
  // Raw restrict pointers, copied into the loop's own locals: through vectors the compiler must
  // reload every data pointer after each store that may alias them.
  const PairArrays arrays{ps.x.data(),    ps.v.data(),  ps.omega.data(),  ps.radius.data(),
                          ps.mass.data(), table.data(), pl.history.data()};
  PairResults ops{ps.f.data(),
                  ps.torque.data(),
                  closed.row.data(),
                  closed.pair.data(),
                  closed.count,
                  pl.j.data(),
                  ps.ghost_owner.data(),
                  ps.ghost_owner.size(),
                  ps.material.data(),
                  arrays,
                  ps.n_owned(),
                  table.n_materials(),
                  kSlot,
                  fold_images,
                  pl.keep_rows,
                  queues,
                  split};
  const bool uniform = pl.particles_alike;
  const ClosedArrays c{arrays,      ps.fixed.data(), uniform,   uniform ? ops.param_row(0, 0) : 0,
                       ops.partner, ops.rows,        ops.pairs, ops.m};
  if constexpr (Normal::kLanes) {
    if (lanes && hn::Lanes(DReal()) > 1) {
      lane_pairs<Normal, Rolling>(c, dt, ops);
      return c.m;
    }
  }
  one_pairs<Normal, Rolling>(c, dt, ops);
  return c.m;
}

}  // namespace

std::size_t PairISides(ParticleStore& ps, PairList& pairs, const ContactTable& table, NormalKind normal,
                       RollingKind rolling, Real dt, Real travel, bool fold_images, bool lanes,
                       const Split& split, int t) {
  return HWY_NAMESPACE::dispatch_contact_model(normal, rolling, [&]<class N, class R>() {
    return i_sides<N, R>(ps, pairs, table, dt, travel, fold_images, lanes, split.begin(t), split.end(t),
                         pairs.jside[static_cast<std::size_t>(t)], pairs.closed[static_cast<std::size_t>(t)],
                         split);
  });
}

}  // namespace HWY_NAMESPACE
}  // namespace talus
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace talus {

bool& pair_lanes_enabled() {
  static bool enabled = true;
  return enabled;
}

HWY_EXPORT(PairISides);

std::size_t pair_i_sides(ParticleStore& ps, PairList& pairs, const ContactTable& table, NormalKind normal,
                         RollingKind rolling, Real dt, Real travel, bool fold_images, const Split& split,
                         int t) {
  for (auto& q : pairs.jside[static_cast<std::size_t>(t)]) q.clear();  // last pass's, read by then
  return HWY_DYNAMIC_DISPATCH(PairISides)(ps, pairs, table, normal, rolling, dt, travel, fold_images,
                                          pair_lanes_enabled(), split, t);
}

// The j sides. Share d's queues, read in thread order, hold the closed pairs in increasing pair
// order whatever the thread count, and every particle adds its terms in that order (its images'
// among them, when folded): the same sum for any thread count. Each thread applies the terms of
// the particles it owns in every other loop (its share of the owned particles, and the images of
// those), so no two threads write one particle and a particle's data stay with one core; it reads
// only the queues addressed to it.
void pair_j_sides(ParticleStore& ps, PairList& pairs, int d, int nt, const std::uint8_t* deferred) {
  Vec3* __restrict const f = ps.f.data();
  Vec3* __restrict const torque = ps.torque.data();
  PairList::Deferred* later = deferred ? &pairs.deferred[static_cast<std::size_t>(d)] : nullptr;
  if (later) later->clear();
  for (int t = 0; t < nt; ++t) {
    const PairList::JSide& q = pairs.jside[static_cast<std::size_t>(t)][static_cast<std::size_t>(d)];
    const std::uint32_t* __restrict const ks = q.k.data();
    const Vec3* __restrict const fs = q.force.data();
    const Vec3* __restrict const ts = q.torque.data();
    const std::size_t m = q.count;
    if (later) {
      for (std::size_t e = 0; e < m; ++e) {
        if (deferred[ks[e]]) {
          later->push(ks[e], fs[e], ts[e], q.row[e], true);
        } else {
          f[ks[e]] += fs[e];
          torque[ks[e]] += ts[e];
        }
      }
      continue;
    }
    for (std::size_t e = 0; e < m; ++e) {
      f[ks[e]] += fs[e];
      torque[ks[e]] += ts[e];
    }
  }
}

std::size_t compute_pair_forces(ParticleStore& ps, PairList& pairs, const ContactTable& table,
                                NormalKind normal, RollingKind rolling, Real dt) {
  if (pairs.history_size() != contact_history_size(normal, rolling))
    throw Error(fmt::format("compute_pair_forces: the list keeps {} Reals of history a pair, the law {}",
                            pairs.history_size(), contact_history_size(normal, rolling)));
  const std::size_t n = pairs.n_rows();
  const Split split = even_split(n, threaded(n) ? omp_get_max_threads() : 1);
  pairs.prepare_j_sides(split.shares());
  pairs.recheck_all();  // the caller may have moved the particles any distance
  std::size_t contacts = 0;
  parallel_shares(split, [&](std::size_t, std::size_t, int t, int nt) {
    const std::size_t c = pair_i_sides(ps, pairs, table, normal, rolling, dt, 0, false, split, t);
#pragma omp atomic
    contacts += c;
#pragma omp barrier
    pair_j_sides(ps, pairs, t, nt);
  });
  return contacts;
}

}  // namespace talus
#endif
