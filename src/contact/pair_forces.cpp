#include "contact/pair_forces.hpp"

#include <omp.h>

#include <cmath>
#include <type_traits>

#include "contact/contact_kernel.hpp"
#include "core/parallel.hpp"

namespace talus {

namespace {

template <class Normal, class Rolling>
std::size_t pair_loop(ParticleStore& ps, PairList& pl, const ContactTable& table, Real dt) {
  const std::size_t n = pl.n_rows();
  const std::size_t nmat = table.n_materials();
  const int max_threads = threaded(n) ? omp_get_max_threads() : 1;
  if (pl.jside.size() < static_cast<std::size_t>(max_threads)) pl.jside.resize(max_threads);
  PairList::JSide* const jside = pl.jside.data();
  for (auto& b : pl.jside) b.clear();  // a thread the team may not start leaves nothing behind
  // Raw restrict pointers, copied into the loop's own locals: through vectors or lambda captures
  // the compiler must reload every data pointer after each byte store (a char store may alias
  // anything), which costs more than the distance test of an open pair.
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
  const std::uint32_t* __restrict const offset = pl.offset.data();
  const std::uint32_t* __restrict const partner = pl.j.data();
  ContactState* __restrict const state = pl.state.data();
  std::uint8_t* __restrict const touching = pl.touching.data();

  parallel_ranges(n, [=](std::size_t begin, std::size_t end) {
    PairList::JSide& out_j = jside[threaded(n) ? omp_get_thread_num() : 0];
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3 xi = x[i];
      const Real ri = radius[i];
      const std::uint32_t p_end = offset[i + 1];
      Vec3 fi{}, ti{};
      bool any = false;
      for (std::uint32_t p = offset[i]; p < p_end; ++p) {
        const std::uint32_t k = partner[p];
        const Vec3 r = xi - x[k];
        const Real rk = radius[k];
        const Real rsum = ri + rk;
        const Real d2 = norm2(r);
        if (d2 >= rsum * rsum || d2 == 0) {
          // Most entries are apart; clear a pair's history only on the step it opens.
          if (touching[p]) {
            touching[p] = 0;
            state[p] = ContactState{};
          }
          continue;
        }
        touching[p] = 1;
        any = true;
        const Real d = std::sqrt(d2);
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
        in.vrel = v[i] - v[k];
        in.wi = omega[i];
        in.wj = omega[k];
        if constexpr (std::is_same_v<Rolling, EpsdRolling>) {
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
        const ContactOutput out = contact_kernel<Normal, Rolling>(cp, in, dt, state[p]);
        fi += out.force_i;
        ti += out.torque_i;
        out_j.k.push_back(k);
        out_j.force.push_back(-out.force_i);
        out_j.torque.push_back(out.torque_j);
      }
      if (any) {
        f[i] += fi;
        torque[i] += ti;
      }
    }
  });
  // The j sides. The buffers, read in thread order, hold the closed pairs in increasing pair
  // order whatever the thread count, and every particle adds its terms in that order: the same
  // sum for any thread count. Each thread applies the terms of the particles it owns in every
  // other loop (its share of the owned particles and of the ghosts), so no two threads write
  // one particle and a particle's data stay with one core.
  const int filled = threaded(n) ? max_threads : 1;
  std::size_t contacts = 0;
  for (int t = 0; t < filled; ++t) contacts += jside[t].k.size();
  const std::size_t ghosts = ps.size() - n;
  auto apply = [=](std::size_t own_begin, std::size_t own_end, std::size_t ghost_begin,
                   std::size_t ghost_end) {
    for (int t = 0; t < filled; ++t) {
      const std::uint32_t* __restrict const ks = jside[t].k.data();
      const Vec3* __restrict const fs = jside[t].force.data();
      const Vec3* __restrict const ts = jside[t].torque.data();
      const std::size_t m = jside[t].k.size();
      for (std::size_t q = 0; q < m; ++q) {
        const std::size_t k = ks[q];
        if ((k >= own_begin && k < own_end) || (k >= ghost_begin && k < ghost_end)) {
          f[k] += fs[q];
          torque[k] += ts[q];
        }
      }
    }
  };
  if (!threaded(n)) {  // even a few closed pairs: applying them on the partner's own core is cheaper than moving its lines
    apply(0, n, n, n + ghosts);
  } else {
#pragma omp parallel
    {
      const int t = omp_get_thread_num(), nt = omp_get_num_threads();
      apply(detail::share_begin(n, t, nt), detail::share_begin(n, t + 1, nt),
            n + detail::share_begin(ghosts, t, nt), n + detail::share_begin(ghosts, t + 1, nt));
    }
  }
  return contacts;
}

}  // namespace

std::size_t compute_pair_forces(ParticleStore& ps, PairList& pairs, const ContactTable& table,
                                NormalKind normal, RollingKind rolling, Real dt) {
  return dispatch_contact_model(normal, rolling, [&]<class N, class R>() {
    return pair_loop<N, R>(ps, pairs, table, dt);
  });
}

}  // namespace talus
