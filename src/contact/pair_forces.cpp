// The pair loop, compiled once per SIMD target (Google Highway, core/simd-inl.hpp) and run on the
// best one the CPU has: the due-pair scan compares and packs a vector of pairs at a time, and the
// contact law takes one closed pair a lane.
#include "contact/pair_forces.hpp"

#include <omp.h>

#include <cmath>
#include <cstddef>
#include <type_traits>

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
/// by the caller and every array is gathered from them. Lanes past the last pair repeat it, so
/// that every gather reads a real pair and the scatters write its history twice, alike.
struct LaneBatch {
  using L = VecLanes<DReal>;
  using T = L::T;
  using V3 = L::V3;
  static constexpr std::size_t kRow = sizeof(ContactParams) / sizeof(Real);
  static_assert(sizeof(ContactParams) % sizeof(Real) == 0, "ContactParams rows are read by Real");
  HWY_ALIGN std::int64_t at[kSides][kMaxRealLanes];  // particle and pair numbers
  // 3 times those: a Vec3's first Real; for kPair the first Real of the pair's history slot
  HWY_ALIGN std::int64_t at3[kSides][kMaxRealLanes];
  HWY_ALIGN std::int64_t row[kMaxRealLanes];  // the pair's ContactParams, in Reals
  // the pair's flags as lanes of all ones or zero (a load is a mask: no bits to expand)
  HWY_ALIGN std::int64_t tensile[kMaxRealLanes], rotate[kMaxRealLanes];
  HWY_ALIGN std::int64_t only_i_fixed[kMaxRealLanes], only_k_fixed[kMaxRealLanes];

  static hn::Vec<hn::RebindToSigned<DReal>> index(const std::int64_t* a) {
    return hn::Load(hn::RebindToSigned<DReal>(), a);
  }
  T real(const Real* base, Side s) const { return hn::GatherIndex(DReal(), base, index(at[s])); }
  /// Three Reals from b at each lane's at3[s].
  V3 reals3(const Real* b, Side s) const {
    const auto i3 = index(at3[s]);
    return {hn::GatherIndex(DReal(), b, i3), hn::GatherIndex(DReal(), b + 1, i3),
            hn::GatherIndex(DReal(), b + 2, i3)};
  }
  V3 vec3(const Vec3* base, Side s) const { return reals3(&base->x, s); }
  V3 history(const Real* base, std::size_t offset) const { return reals3(base + offset, kPair); }
  void put_history(Real* base, std::size_t offset, const V3& a) const {
    const auto i3 = index(at3[kPair]);
    Real* b = base + offset;
    hn::ScatterIndex(a.x, DReal(), b, i3);
    hn::ScatterIndex(a.y, DReal(), b + 1, i3);
    hn::ScatterIndex(a.z, DReal(), b + 2, i3);
  }
  /// Whether every lane's pair has the same ContactParams (one material pair: most beds).
  bool one_row = false;
  /// The field at `offset` of each lane's ContactParams: one value for all where the rows agree.
  T field(const ContactParams* params, std::size_t offset) const {
    const Real* base = reinterpret_cast<const Real*>(reinterpret_cast<const char*>(params) + offset);
    if (one_row) return hn::Set(DReal(), base[row[0]]);
    return hn::GatherIndex(DReal(), base, index(row));
  }
  static L::M mask(const std::int64_t* flags) { return hn::MaskFromVec(hn::BitCast(DReal(), index(flags))); }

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
  const std::uint32_t* __restrict partner;
  const std::uint32_t* __restrict rows;
  const std::uint32_t* __restrict pairs;
  std::size_t m;
};

/// The per-pair steps that both loops of stage 1b share (lambdas of i_sides, inlined).
template <class Moving, class Fetch, class Take, class Row>
struct PairOps {
  Moving& moving;      // moving(k): the particle whose velocity and spin are k's
  Fetch& fetch_ahead;  // fetch_ahead(pair): prefetch a closed pair ahead
  Take& take;          // take(c, f_i, t_i, t_j): the result of closed pair c, in pair order
  Row& param_row;      // param_row(i, k): the pair's row of the ContactTable
};

// Stage 1b in lanes: a vector of closed pairs at a time; `take` then takes them one by one in
// pair order.
template <class Normal, class Rolling, class Ops>
HWY_INLINE void lane_pairs(const ClosedArrays& c, Real dt, Ops& ops) {
  constexpr std::size_t kSlot = HistoryLayout<Normal, Rolling>::kSize;
  using L = LaneBatch::L;
  const std::size_t width = hn::Lanes(DReal()), m = c.m;
  const ContactParams* __restrict const params = c.arrays.params;
  const std::uint8_t* __restrict const fixed = c.fixed;
  const std::uint32_t* __restrict const rows = c.rows;
  const std::uint32_t* __restrict const pairs = c.pairs;
  const std::uint32_t* __restrict const partner = c.partner;
  LaneBatch b;
  b.table = params;
  HWY_ALIGN Real out[9][kMaxRealLanes];
  for (std::size_t c0 = 0; c0 < m; c0 += width) {
    const std::size_t used = std::min(width, m - c0);
    for (std::size_t l = 0; l < width; ++l) {
      const std::size_t e = c0 + std::min(l, used - 1);  // past the end: the last pair again
      const std::uint32_t i = rows[e], p = pairs[e], k = partner[p];
      const std::uint32_t q = ops.param_row(i, k);
      const std::uint32_t at[kSides] = {i, k, ops.moving(k), p};
      for (int s = 0; s < kSides; ++s) {
        b.at[s][l] = at[s];
        b.at3[s][l] = 3 * static_cast<std::int64_t>(at[s]);
      }
      b.at3[kPair][l] = static_cast<std::int64_t>(kSlot) * p;
      b.row[l] = static_cast<std::int64_t>(q * LaneBatch::kRow);
      b.one_row = l == 0 || (b.one_row && b.row[l] == b.row[0]);
      b.tensile[l] = -std::int64_t{Normal::of(params[q]).tensile};
      b.rotate[l] = -std::int64_t{params[q].tangential.rotate_history};
      b.only_i_fixed[l] = -std::int64_t{fixed[i] && !fixed[k]};
      b.only_k_fixed[l] = -std::int64_t{fixed[k] && !fixed[i]};
      if (c0 + width + l < m) ops.fetch_ahead(pairs[c0 + width + l]);  // the next batch's
    }
    const BasicContactOutput<L> r = closed_pair<Normal, Rolling, L>(
        b, c.arrays, dt, LaneBatch::mask(b.only_i_fixed), LaneBatch::mask(b.only_k_fixed));
    const L::T parts[9] = {r.force_i.x,  r.force_i.y,  r.force_i.z,  r.torque_i.x, r.torque_i.y,
                           r.torque_i.z, r.torque_j.x, r.torque_j.y, r.torque_j.z};
    for (int e = 0; e < 9; ++e) hn::Store(parts[e], DReal(), out[e]);
    for (std::size_t l = 0; l < used; ++l)
      ops.take(c0 + l, {out[0][l], out[1][l], out[2][l]}, {out[3][l], out[4][l], out[5][l]},
               {out[6][l], out[7][l], out[8][l]});
  }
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

// Stage 1b: the contact law on the closed pairs of stage 1a. i's side is summed over its row's
// closed pairs in pair order, then added to f[i]; j's side is queued for the share that owns k.
template <class Normal, class Rolling>
std::size_t i_sides(ParticleStore& ps, PairList& pl, const ContactTable& table, Real dt, Real travel,
                    bool fold_images, bool lanes, std::size_t begin, std::size_t end,
                    std::vector<PairList::JSide>& queues, PairList::ClosedPairs& closed, const Split& split) {
  constexpr std::size_t kSlot = HistoryLayout<Normal, Rolling>::kSize;  // == pl.history_size()
  scan_rows(ps, pl, travel, kSlot, begin, end, closed);
  const std::size_t nmat = table.n_materials();
  const std::size_t n = ps.n_owned();
  const std::uint32_t* __restrict const ghost_owner = ps.ghost_owner.data();
  // Raw restrict pointers, copied into the loop's own locals: through vectors or lambda captures
  // the compiler must reload every data pointer after each store that may alias them.
  const PairArrays arrays{ps.x.data(),    ps.v.data(),  ps.omega.data(),  ps.radius.data(),
                          ps.mass.data(), table.data(), pl.history.data()};
  const MaterialIndex* __restrict const material = ps.material.data();
  Vec3* __restrict const f = ps.f.data();
  Vec3* __restrict const torque = ps.torque.data();
  const std::uint32_t* __restrict const partner = pl.j.data();
  const std::uint32_t* __restrict const rows = closed.row.data();
  const std::uint32_t* __restrict const pairs = closed.pair.data();
  const std::size_t m = closed.count;

  // A closed pair's result, in pair order: i's side summed over its row, j's side queued for
  // the share that owns k (or owns the particle k images), and with fold_images for that
  // particle itself: an image's force and torque are its owner's (a shifted copy).
  Vec3 fi{}, ti{};
  // A local image is its owner, shifted: its velocity and spin are read there (the kick refreshes
  // only the images' positions, ParticleStore::update_image_positions), and its j side is
  // queued for it.
  auto moving = [&](std::uint32_t k) { return fold_images && k >= n ? ghost_owner[k - n] : k; };
  const bool keep_rows = pl.keep_rows;
  // The partner's velocity, spin and mass and the pair's history of a closed pair ahead (pair pn).
  auto fetch_ahead = [&](std::uint32_t pn) {
    const std::uint32_t kn = partner[pn], kvn = moving(kn);
    __builtin_prefetch(&arrays.v[kvn]);
    __builtin_prefetch(&arrays.omega[kvn]);
    __builtin_prefetch(&arrays.history[pn * kSlot]);
    __builtin_prefetch(&arrays.mass[kn]);
  };
  auto take = [&](std::size_t c, const Vec3& force_i, const Vec3& torque_i, const Vec3& torque_j) {
    const std::uint32_t i = rows[c], k = partner[pairs[c]];
    fi += force_i;
    ti += torque_i;
    if (c + 1 == m || rows[c + 1] != i) {  // the row's last closed pair
      f[i] += fi;
      torque[i] += ti;
      fi = ti = Vec3{};
    }
    const std::uint32_t home = k < n ? k : ghost_owner[k - n];
    PairList::JSide& to = queues[static_cast<std::size_t>(split.share_of(home))];
    to.k.push_back(moving(k));
    to.force.push_back(-force_i);
    to.torque.push_back(torque_j);
    if (keep_rows) to.row.push_back(i);
  };
  auto param_row = [&](std::uint32_t i, std::uint32_t k) {
    return material[i] * static_cast<std::uint32_t>(nmat) + material[k];
  };
  PairOps<decltype(moving), decltype(fetch_ahead), decltype(take), decltype(param_row)> ops{
      moving, fetch_ahead, take, param_row};
  const ClosedArrays c{arrays, ps.fixed.data(), partner, rows, pairs, m};
  if constexpr (Normal::kLanes) {
    if (lanes && hn::Lanes(DReal()) > 1) {
      lane_pairs<Normal, Rolling>(c, dt, ops);
      return m;
    }
  }
  one_pairs<Normal, Rolling>(c, dt, ops);
  return m;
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
    const std::size_t m = q.k.size();
    if (later) {
      for (std::size_t e = 0; e < m; ++e) {
        if (deferred[ks[e]]) {
          later->k.push_back(ks[e]);
          later->force.push_back(fs[e]);
          later->torque.push_back(ts[e]);
          later->row.push_back(q.row[e]);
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
