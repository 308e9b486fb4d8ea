#include "contact/pair_forces.hpp"

#include <omp.h>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include <cmath>
#include <type_traits>

#include "contact/contact_kernel.hpp"
#include "contact/hooke_lanes.hpp"
#include "core/parallel.hpp"

namespace talus {

bool& pair_lanes_enabled() {
  static bool enabled = true;
  return enabled;
}

namespace {
// Closed pairs ahead of the one in hand whose partner's velocity, spin, mass and history are
// fetched early: the contact law waits on those loads otherwise (chute: pair phase -3 %).
constexpr std::size_t kPrefetchAhead = 4;
// Due pairs ahead of the one in hand whose partner's position and radius the scan fetches early:
// where neighbours are a few um apart every pair is due at every step, and at 1e6 particles the
// partners one layer of cells along x are a plane of cells away in memory (a bed of 1e6 with
// neighbours 2 um apart: pair phase 22.6 -> 20.8 ns a particle-step; the chute's -3 %).
constexpr std::size_t kScanAhead = 16;

// Stage 1a: the scan. Finds the closed pairs of rows [begin, end) and lists them, in pair order,
// as (row, pair); clears the history of pairs that have opened and sets when each open pair
// checked now needs checking again. A tight loop of its own: most entries are apart, and with
// the contact law beside it the compiler keeps no registers for the scan.
void scan_rows(const ParticleStore& ps, PairList& pl, Real travel, bool spring, std::size_t begin,
               std::size_t end, PairList::ClosedPairs& out) {
  const Vec3* __restrict const x = ps.x.data();
  const Real* __restrict const radius = ps.radius.data();
  const std::uint32_t* __restrict const row_of = pl.row.data();
  const std::uint32_t* __restrict const partner = pl.j.data();
  std::uint8_t* __restrict const touching = pl.touching.data();
  float* __restrict const recheck = pl.recheck.data();
  const Real margin = pl.recheck_margin;
  // The travel in single precision, above its value (rounding to nearest moves a normal value by
  // at most 2^-24 of itself, so one 2^-23 up stays above; a subnormal by 1e-45 m, far inside
  // recheck_margin): a pair is skipped only while T <= t_up < recheck.
  const float t_up = static_cast<float>(travel + travel * 0x1p-23);
  const std::uint32_t p0 = pl.offset[begin], p1 = pl.offset[end];
  out.row.clear();
  out.pair.clear();
  out.due.resize(p1 - p0 + 16);  // room for the last vector's full store
  std::uint32_t* __restrict const due = out.due.data();
  // The pairs that may have closed (PairList::recheck), listed without a branch: which are due
  // changes from step to step, and a branch on it would be mispredicted on a good share of them.
  std::size_t n_due = 0;
  std::uint32_t q0 = p0;
#if defined(__AVX512F__)
  // Sixteen pairs at a time, the due pairs' numbers packed to the front of the vector.
  const __m512i lanes = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512 t = _mm512_set1_ps(t_up);
  for (; q0 + 16 <= p1; q0 += 16) {
    const __mmask16 m = _mm512_cmp_ps_mask(t, _mm512_loadu_ps(recheck + q0), _CMP_NLT_UQ);
    const __m512i numbers = _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(q0)), lanes);
    _mm512_storeu_si512(due + n_due, _mm512_maskz_compress_epi32(m, numbers));
    n_due += static_cast<std::size_t>(__builtin_popcount(m));
  }
#endif
  for (std::uint32_t p = q0; p < p1; ++p) {
    due[n_due] = p;
    n_due += !(t_up < recheck[p]);
  }
  for (std::size_t q = 0; q < n_due; ++q) {
    if (q + kScanAhead < n_due) {
      const std::uint32_t kn = partner[due[q + kScanAhead]];
      __builtin_prefetch(&x[kn]);
      __builtin_prefetch(&radius[kn]);
    }
    const std::uint32_t p = due[q], i = row_of[p], k = partner[p];
    const Real rsum = radius[i] + radius[k];
    const Real d2 = norm2(x[i] - x[k]);
    if (d2 >= rsum * rsum || d2 == 0) {
      // Clear a pair's history only on the step it opens.
      if (touching[p]) {
        touching[p] = 0;
        pl.shear[p] = Vec3{};
        if (spring) pl.rolling[p] = Vec3{};
      }
      // A lower bound of the gap: sqrt in single precision is within 2^-22 of the distance
      // (both roundings), and (1 - 2^-20) takes it below.
      const Real d_low = static_cast<Real>(std::sqrt(static_cast<float>(d2))) * (1 - 0x1p-20);
      const Real next = travel + 0.5 * (d_low - rsum) - margin;
      recheck[p] = static_cast<float>(next - std::abs(next) * 0x1p-23);  // at or below next (as t_up)
      continue;
    }
    touching[p] = 1;
    out.row.push_back(i);
    out.pair.push_back(p);
  }
}

// Stage 1b: the contact law on the closed pairs of stage 1a. i's side is summed over its row's
// closed pairs in pair order, then added to f[i]; j's side is queued for the share that owns k.
template <class Normal, class Rolling>
std::size_t i_sides(ParticleStore& ps, PairList& pl, const ContactTable& table, Real dt, Real travel,
                    bool fold_images, std::size_t begin, std::size_t end, std::vector<PairList::JSide>& queues,
                    PairList::ClosedPairs& closed, const Split& split) {
  constexpr bool kSpring = std::is_same_v<Rolling, EpsdRolling>;
  scan_rows(ps, pl, travel, kSpring, begin, end, closed);
  const std::size_t nmat = table.n_materials();
  const std::size_t n = ps.n_owned();
  const std::uint32_t* __restrict const ghost_owner = ps.ghost_owner.data();
  // Raw restrict pointers, copied into the loop's own locals: through vectors or lambda captures
  // the compiler must reload every data pointer after each store that may alias them.
  const ContactParams* __restrict const params = table.data();
  const Vec3* __restrict const x = ps.x.data();
  const Vec3* __restrict const v = ps.v.data();
  const Vec3* __restrict const omega = ps.omega.data();
  const Real* __restrict const radius = ps.radius.data();
  const Real* __restrict const mass = ps.mass.data();
  const std::uint8_t* __restrict const fixed = ps.fixed.data();
  const MaterialIndex* __restrict const material = ps.material.data();
  Vec3* __restrict const f = ps.f.data();
  Vec3* __restrict const torque = ps.torque.data();
  const std::uint32_t* __restrict const partner = pl.j.data();
  Vec3* __restrict const shear = pl.shear.data();
  Vec3* __restrict const rolling = pl.rolling.data();
  const std::uint32_t* __restrict const rows = closed.row.data();
  const std::uint32_t* __restrict const pairs = closed.pair.data();
  const std::size_t m = closed.pair.size();

  // A closed pair's result, in pair order: i's side summed over its row, j's side queued for
  // the share that owns k (or owns the particle k images), and with fold_images for that
  // particle itself: an image's force and torque are its owner's (a shifted copy).
  Vec3 fi{}, ti{};
  // A local image is its owner, shifted: its velocity and spin are read there (the kick refreshes
  // only the images' positions, ParticleStore::update_image_positions), and its j side is
  // queued for it.
  auto moving = [&](std::uint32_t k) { return fold_images && k >= n ? ghost_owner[k - n] : k; };
  // The partner's velocity, spin and mass and the pair's history of a closed pair ahead (pair pn).
  auto fetch_ahead = [&](std::uint32_t pn) {
    const std::uint32_t kn = partner[pn], kvn = moving(kn);
    __builtin_prefetch(&v[kvn]);
    __builtin_prefetch(&omega[kvn]);
    __builtin_prefetch(&shear[pn]);
    __builtin_prefetch(&mass[kn]);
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
  };

#if defined(__AVX512F__)
  constexpr bool kLanes = std::is_same_v<Normal, HookeNormal> &&
                          (std::is_same_v<Rolling, CdtRolling> || std::is_same_v<Rolling, NoRolling>);
  // (the lanes address Vec3 components by 32-bit index: 3 times the largest particle or pair)
  constexpr std::size_t kLaneIndexLimit = 0x7fffffff / 3;
  if (kLanes && pair_lanes_enabled() && ps.size() < kLaneIndexLimit && pl.n_pairs() < kLaneIndexLimit) {
    // Eight closed pairs at a time (contact/hooke_lanes.hpp), the same results to the bit; the
    // sums and queues then take them one by one in pair order.
    const lanes::Arrays arrays{x, v, omega, radius, mass, params, shear};
    lanes::Batch b;
    lanes::Out out;
    for (std::size_t c0 = 0; c0 < m; c0 += 8) {
      const unsigned lanes_used = static_cast<unsigned>(std::min<std::size_t>(8, m - c0));
      b.live = static_cast<lanes::M>((1u << lanes_used) - 1);
      b.tensile = b.rotate = b.only_i_fixed = b.only_k_fixed = 0;
      for (unsigned l = 0; l < lanes_used; ++l) {
        const std::uint32_t i = rows[c0 + l], p = pairs[c0 + l], k = partner[p];
        const std::uint32_t q = material[i] * static_cast<std::uint32_t>(nmat) + material[k];
        b.i[l] = static_cast<std::int32_t>(i);
        b.k[l] = static_cast<std::int32_t>(k);
        b.kv[l] = static_cast<std::int32_t>(moving(k));
        b.pair[l] = static_cast<std::int32_t>(p);
        b.param[l] = static_cast<std::int32_t>(q);
        const auto bit = static_cast<lanes::M>(1u << l);
        if (params[q].tensile) b.tensile |= bit;
        if (params[q].rotate_history) b.rotate |= bit;
        if (fixed[i] && !fixed[k]) b.only_i_fixed |= bit;
        if (fixed[k] && !fixed[i]) b.only_k_fixed |= bit;
        if (c0 + 8 + l < m) fetch_ahead(pairs[c0 + 8 + l]);  // the next batch's, as kPrefetchAhead below
      }
      lanes::hooke_pairs<std::is_same_v<Rolling, CdtRolling>>(b, arrays, dt, out);
      for (unsigned l = 0; l < lanes_used; ++l)
        take(c0 + l, {out.fx[l], out.fy[l], out.fz[l]}, {out.tix[l], out.tiy[l], out.tiz[l]},
             {out.tjx[l], out.tjy[l], out.tjz[l]});
    }
    return m;
  }
#endif
  for (std::size_t c = 0; c < m; ++c) {
    const std::uint32_t i = rows[c], p = pairs[c], k = partner[p];
    if (c + kPrefetchAhead < m) fetch_ahead(pairs[c + kPrefetchAhead]);
    const Vec3 r = x[i] - x[k];
    const Real ri = radius[i], rk = radius[k];
    const Real rsum = ri + rk;
    const Real d = std::sqrt(norm2(r));
    const Real delta = rsum - d;
    const Real mi = mass[i], mk = mass[k];
    ContactInput in;
    in.n = r * (1.0 / d);
    in.delta = delta;
    in.rstar = ri * rk / rsum;
    // A glued partner is immovable, so the pair is the free sphere against a wall: m* (and
    // EPSD's I_r) are the free particle's, as LAMMPS/LIGGGHTS do for frozen particles;
    // otherwise the damping (gamma ~ sqrt(m*)) would give the wrong restitution.
    const bool fixed_i = fixed[i] != 0, fixed_k = fixed[k] != 0;
    in.mstar = fixed_k && !fixed_i ? mi : fixed_i && !fixed_k ? mk : mi * mk / (mi + mk);
    in.cri = ri - 0.5 * delta;
    in.crj = rk - 0.5 * delta;
    const std::uint32_t kv = moving(k);
    in.vrel = v[i] - v[kv];
    in.wi = omega[i];
    in.wj = omega[kv];
    if constexpr (kSpring) {
      // I_r = (1/(I_i + m_i r_i^2) + 1/(I_j + m_j r_j^2))^-1 with I = 2/5 m r^2
      const Real ii = 1.4 * mi * ri * ri, ik = 1.4 * mk * rk * rk;
      in.inertia_r = fixed_k && !fixed_i   ? ii
                     : fixed_i && !fixed_k ? ik
                                           : 1.0 / (1.0 / ii + 1.0 / ik);
    } else {
      in.inertia_r = 0;
    }
    const ContactParams& cp = params[material[i] * nmat + material[k]];
    in.rolling_lever = cp.lever_factor * in.rstar;
    ContactState st{shear[p], kSpring ? rolling[p] : Vec3{}};
    const ContactOutput out = contact_kernel<Normal, Rolling>(cp, in, dt, st);
    shear[p] = st.shear;
    if constexpr (kSpring) rolling[p] = st.rolling;
    take(c, out.force_i, out.torque_i, out.torque_j);
  }
  return m;
}

}  // namespace

std::size_t pair_i_sides(ParticleStore& ps, PairList& pairs, const ContactTable& table, NormalKind normal,
                         RollingKind rolling, Real dt, Real travel, bool fold_images, const Split& split,
                         int t) {
  for (auto& q : pairs.jside[static_cast<std::size_t>(t)]) q.clear();  // last pass's, read by then
  return dispatch_contact_model(normal, rolling, [&]<class N, class R>() {
    return i_sides<N, R>(ps, pairs, table, dt, travel, fold_images, split.begin(t), split.end(t),
                         pairs.jside[static_cast<std::size_t>(t)], pairs.closed[static_cast<std::size_t>(t)],
                         split);
  });
}

// The j sides. Share d's queues, read in thread order, hold the closed pairs in increasing pair
// order whatever the thread count, and every particle adds its terms in that order (its images'
// among them, when folded): the same sum for any thread count. Each thread applies the terms of
// the particles it owns in every other loop (its share of the owned particles, and the images of
// those), so no two threads write one particle and a particle's data stay with one core; it reads
// only the queues addressed to it.
void pair_j_sides(ParticleStore& ps, const PairList& pairs, int d, int nt) {
  Vec3* __restrict const f = ps.f.data();
  Vec3* __restrict const torque = ps.torque.data();
  for (int t = 0; t < nt; ++t) {
    const PairList::JSide& q = pairs.jside[static_cast<std::size_t>(t)][static_cast<std::size_t>(d)];
    const std::uint32_t* __restrict const ks = q.k.data();
    const Vec3* __restrict const fs = q.force.data();
    const Vec3* __restrict const ts = q.torque.data();
    const std::size_t m = q.k.size();
    for (std::size_t e = 0; e < m; ++e) {
      f[ks[e]] += fs[e];
      torque[ks[e]] += ts[e];
    }
  }
}

std::size_t compute_pair_forces(ParticleStore& ps, PairList& pairs, const ContactTable& table,
                                NormalKind normal, RollingKind rolling, Real dt) {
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
