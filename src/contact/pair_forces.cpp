#include "contact/pair_forces.hpp"

#include <cmath>

#include "contact/contact_kernel.hpp"
#include "core/parallel.hpp"

namespace talus {

namespace {

template <class Normal, class Rolling>
std::size_t pair_loop(ParticleStore& ps, PairList& pl, const ContactTable& table, Real dt) {
  const std::size_t n = pl.n_rows();
  const std::size_t nmat = table.n_materials();
  const ContactParams* params = table.data();
  const std::size_t contacts = parallel_count(n, [&](std::size_t i) {
    std::size_t closed = 0;
    const Vec3 xi = ps.x[i], vi = ps.v[i], wi = ps.omega[i];
    const Real ri = ps.radius[i], mi = ps.mass[i];
    const std::size_t row = ps.material[i] * nmat;
    Vec3 fi{}, ti{};
    for (std::uint32_t p = pl.offset[i]; p < pl.offset[i + 1]; ++p) {
      const std::uint32_t k = pl.j[p];
      const Vec3 r = xi - ps.x[k];
      const Real rk = ps.radius[k];
      const Real rsum = ri + rk;
      const Real d2 = norm2(r);
      if (d2 >= rsum * rsum || d2 == 0) {
        // Most entries are apart; clear a pair's slots only on the step it opens.
        if (pl.touching[p]) {
          pl.touching[p] = 0;
          pl.state[p] = ContactState{};
          pl.force_j[p] = Vec3{};
          pl.torque_j[p] = Vec3{};
        }
        continue;
      }
      pl.touching[p] = 1;
      const Real d = std::sqrt(d2);
      const Real delta = rsum - d;
      const Real mk = ps.mass[k];
      ContactInput in;
      in.n = r * (1.0 / d);
      in.delta = delta;
      in.rstar = ri * rk / rsum;
      // A glued partner is immovable, so the pair is the free sphere against a wall: m* (and
      // EPSD's I_r) are the free particle's, as LAMMPS/LIGGGHTS do for frozen particles;
      // otherwise the damping (gamma ~ sqrt(m*)) would give the wrong restitution.
      const bool fixed_i = ps.fixed[i] != 0, fixed_k = ps.fixed[k] != 0;
      in.mstar = fixed_k && !fixed_i ? mi : fixed_i && !fixed_k ? mk : mi * mk / (mi + mk);
      in.cri = ri - 0.5 * delta;
      in.crj = rk - 0.5 * delta;
      in.vrel = vi - ps.v[k];
      in.wi = wi;
      in.wj = ps.omega[k];
      // EPSD: I_r = (1/(I_i + m_i r_i^2) + 1/(I_j + m_j r_j^2))^-1 with I = 2/5 m r^2
      const Real ii = 1.4 * mi * ri * ri, ik = 1.4 * mk * rk * rk;
      in.inertia_r = fixed_k && !fixed_i   ? ii
                     : fixed_i && !fixed_k ? ik
                                           : 1.0 / (1.0 / ii + 1.0 / ik);
      const ContactParams& cp = params[row + ps.material[k]];
      in.rolling_lever = cp.lever_factor * in.rstar;
      const ContactOutput out = contact_kernel<Normal, Rolling>(cp, in, dt, pl.state[p]);
      fi += out.force_i;
      ti += out.torque_i;
      pl.force_j[p] = -out.force_i;
      pl.torque_j[p] = out.torque_j;
      ++closed;
    }
    ps.f[i] += fi;
    ps.torque[i] += ti;
    return closed;
  });
  // Gather the j sides in pair order: the sum for every particle has one fixed order. Owned
  // particles are split among threads exactly as in the loop above (a particle's data stays with
  // one thread); the ghosts, fewer, follow.
  auto gather = [&](std::size_t k) {
    Vec3 fk{}, tk{};
    for (std::uint32_t q = pl.in_offset[k]; q < pl.in_offset[k + 1]; ++q) {
      const std::uint32_t p = pl.in_pair[q];
      fk += pl.force_j[p];
      tk += pl.torque_j[p];
    }
    ps.f[k] += fk;
    ps.torque[k] += tk;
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
