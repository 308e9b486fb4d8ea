#include "contact/pair_forces.hpp"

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
  const ContactParams* params = table.data();
  // Raw pointers, loaded once: through the vectors the compiler must reload every data pointer
  // after each store (a store might change a vector), which costs more than the arithmetic.
  const Vec3* const x = ps.x.data();
  const Vec3* const v = ps.v.data();
  const Vec3* const omega = ps.omega.data();
  const Real* const radius = ps.radius.data();
  const Real* const mass = ps.mass.data();
  const std::uint8_t* const fixed = ps.fixed.data();
  const MaterialIndex* const material = ps.material.data();
  Vec3* const f = ps.f.data();
  Vec3* const torque = ps.torque.data();
  const std::uint32_t* const offset = pl.offset.data();
  const std::uint32_t* const partner = pl.j.data();
  ContactState* const state = pl.state.data();
  std::uint8_t* const touching = pl.touching.data();
  Vec3* const force_j = pl.force_j.data();
  Vec3* const torque_j = pl.torque_j.data();
  const std::size_t contacts = parallel_count(n, [=](std::size_t i) {
    std::size_t closed = 0;
    const Vec3 xi = x[i], vi = v[i], wi = omega[i];
    const Real ri = radius[i], mi = mass[i];
    const std::size_t row = material[i] * nmat;
    Vec3 fi{}, ti{};
    for (std::uint32_t p = offset[i]; p < offset[i + 1]; ++p) {
      const std::uint32_t k = partner[p];
      const Vec3 r = xi - x[k];
      const Real rk = radius[k];
      const Real rsum = ri + rk;
      const Real d2 = norm2(r);
      if (d2 >= rsum * rsum || d2 == 0) {
        // Most entries are apart; clear a pair's slots only on the step it opens.
        if (touching[p]) {
          touching[p] = 0;
          state[p] = ContactState{};
          force_j[p] = Vec3{};
          torque_j[p] = Vec3{};
        }
        continue;
      }
      touching[p] = 1;
      const Real d = std::sqrt(d2);
      const Real delta = rsum - d;
      const Real mk = mass[k];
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
      in.vrel = vi - v[k];
      in.wi = wi;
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
      const ContactParams& cp = params[row + material[k]];
      in.rolling_lever = cp.lever_factor * in.rstar;
      const ContactOutput out = contact_kernel<Normal, Rolling>(cp, in, dt, state[p]);
      fi += out.force_i;
      ti += out.torque_i;
      force_j[p] = -out.force_i;
      torque_j[p] = out.torque_j;
      ++closed;
    }
    f[i] += fi;
    torque[i] += ti;
    return closed;
  });
  // Gather the j sides in pair order: the sum for every particle has one fixed order. Owned
  // particles are split among threads exactly as in the loop above (a particle's data stays with
  // one thread); the ghosts, fewer, follow.
  const std::uint32_t* const in_offset = pl.in_offset.data();
  const std::uint32_t* const in_pair = pl.in_pair.data();
  auto gather = [=](std::size_t k) {
    Vec3 fk{}, tk{};
    for (std::uint32_t q = in_offset[k]; q < in_offset[k + 1]; ++q) {
      const std::uint32_t p = in_pair[q];
      fk += force_j[p];
      tk += torque_j[p];
    }
    f[k] += fk;
    torque[k] += tk;
  };
  parallel_for(n, gather);
  const std::size_t ghosts = ps.size() - n;
  parallel_for(ghosts, [&](std::size_t g) { gather(n + g); });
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
