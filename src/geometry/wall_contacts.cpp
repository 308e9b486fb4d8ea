#include "geometry/wall_contacts.hpp"

#include <algorithm>
#include <tuple>

#include <fmt/format.h>

#include "core/parallel.hpp"

namespace talus {

namespace {
// Saved wall contacts are ordered by (particle id, wall, primitive).
bool key_less(const SavedWallContact& a, const SavedWallContact& b) {
  return std::tie(a.id, a.wall, a.prim) < std::tie(b.id, b.wall, b.prim);
}
}  // namespace

void WallContactList::build(const ParticleStore& ps, const std::vector<Wall>& walls, Real time, Real skin) {
  const std::size_t n = ps.n_owned();
  std::vector<std::vector<std::pair<std::uint16_t, std::uint32_t>>> per(n);
  parallel_for(n, [&](std::size_t i) {
    if (ps.fixed[i]) return;
    thread_local std::vector<std::uint32_t> cand;
    for (std::size_t w = 0; w < walls.size(); ++w) {
      if (!walls[w].active_at(time)) continue;
      walls[w].candidates(ps.x[i], ps.radius[i] + skin, cand);
      for (const std::uint32_t k : cand) per[i].emplace_back(static_cast<std::uint16_t>(w), k);
    }
  });
  offset.assign(n + 1, 0);
  near.clear();
  for (std::size_t i = 0; i < n; ++i) {
    offset[i + 1] = offset[i] + static_cast<std::uint32_t>(per[i].size());
    if (!per[i].empty()) near.push_back(static_cast<std::uint32_t>(i));
  }
  const std::size_t ne = offset[n];
  wall.resize(ne);
  prim.resize(ne);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t e = 0; e < per[i].size(); ++e) {
      wall[offset[i] + e] = per[i][e].first;
      prim[offset[i] + e] = per[i][e].second;
    }
  state.assign(ne, ContactState{});
  force.assign(ne, Vec3{});
}

std::vector<SavedWallContact> WallContactList::save_history(const ParticleStore& ps) const {
  std::vector<SavedWallContact> saved;
  for (std::size_t i = 0; i + 1 < offset.size(); ++i)
    for (std::uint32_t e = offset[i]; e < offset[i + 1]; ++e)
      if (state[e].active()) saved.push_back({ps.id[i], wall[e], prim[e], state[e]});
  std::sort(saved.begin(), saved.end(), key_less);
  return saved;
}

void WallContactList::restore_history(const ParticleStore& ps, const std::vector<SavedWallContact>& saved) {
  if (saved.empty()) return;
  const std::size_t n = offset.size() - 1;
  parallel_for(n, [&](std::size_t i) {
    for (std::uint32_t e = offset[i]; e < offset[i + 1]; ++e) {
      const SavedWallContact key{ps.id[i], wall[e], prim[e], {}};
      auto it = std::lower_bound(saved.begin(), saved.end(), key, key_less);
      if (it != saved.end() && it->id == key.id && it->wall == key.wall && it->prim == key.prim)
        state[e] = it->state;
    }
  });
}

namespace {

int rank(geometry::Feature f) {
  return f == geometry::Feature::face ? 2 : f == geometry::Feature::edge ? 1 : 0;
}

// A sphere touches a surface once where its pieces meet: the triangles of a mesh, and walls
// that share an edge or a corner (the flume's barrier and deflector plates meet at the barrier's
// top). On a shared edge or vertex every piece that has it reports the same point; beside a
// shared edge (or vertex) one piece reports its face and the neighbour a point on the edge, which
// is also on the first piece. So a contact (entry e, touch t) is dropped when another closed
// contact of the particle outranks it: a face over an edge over a vertex whose piece holds t's
// point, or the same point found at an earlier entry with the same rank. Two faces of a concave
// corner touch at two points and stay two contacts; edges and corners that nothing else covers
// (a cube's convex edge, a lone plate's rim) keep one contact.
bool shadowed(const std::vector<Wall>& walls, const Vec3& x, Real r, const WallContactList& wc,
              std::uint32_t e0, std::uint32_t e1, std::uint32_t e, const WallTouch& t) {
  const Real tol2 = 1e-18 * r * r;
  const int re = rank(t.feature);
  for (std::uint32_t q = e0; q < e1; ++q) {
    if (q == e || (re == 2 && q > e)) continue;
    const Wall& wq = walls[wc.wall[q]];
    WallTouch tq;
    if (!wq.touch(x, r, wc.prim[q], tq)) continue;
    const int rq = rank(tq.feature);
    if (rq > re ? wq.distance2(t.point, wc.prim[q]) <= tol2
                : rq == re && q < e && norm2(tq.point - t.point) <= tol2)
      return true;
  }
  return false;
}

/// Whether the entries [e0, e1) can shadow each other: a mesh's triangles, or more than one wall.
bool may_shadow(const std::vector<Wall>& walls, const WallContactList& wc, std::uint32_t e0,
                std::uint32_t e1) {
  for (std::uint32_t q = e0; q < e1; ++q)
    if (wc.wall[q] != wc.wall[e0] || walls[wc.wall[q]].shape() == WallShape::mesh) return true;
  return false;
}

/// A sphere that rolls or slides from one triangle of a mesh onto a coplanar neighbour keeps its
/// contact history, as on one flat plate (LIGGGHTS carries it across a mesh's coplanar
/// neighbours likewise): where a triangle that held a contact (its state active) touches no
/// longer, or is shadowed by its neighbour, and a coplanar neighbour (Wall::coplanar_neighbours)
/// that held none touches now, the state moves to the neighbour. Runs before the forces, on the
/// states of the last step.
void hand_over_history(const std::vector<Wall>& walls, const Vec3& x, Real r, WallContactList& wc,
                       std::uint32_t e0, std::uint32_t e1) {
  const auto touching = [&](std::uint32_t e) {
    WallTouch t;
    return walls[wc.wall[e]].touch(x, r, wc.prim[e], t) && !shadowed(walls, x, r, wc, e0, e1, e, t);
  };
  for (std::uint32_t q = e0; q < e1; ++q) {
    const Wall& w = walls[wc.wall[q]];
    if (!wc.state[q].active() || w.shape() != WallShape::mesh || touching(q)) continue;
    for (std::uint32_t e = e0; e < e1; ++e) {
      if (e == q || wc.wall[e] != wc.wall[q] || wc.state[e].active()) continue;
      if (!w.coplanar_neighbours(wc.prim[q], wc.prim[e]) || !touching(e)) continue;
      wc.state[e] = wc.state[q];
      wc.state[q] = ContactState{};
      break;
    }
  }
}

template <class Normal, class Rolling>
std::size_t wall_loop(ParticleStore& ps, WallContactList& wc, const std::vector<Wall>& walls,
                      const ContactTable& table, Real dt, std::size_t begin, std::size_t end) {
  auto wall_contacts_of = [&](std::size_t i) -> std::size_t {
    const std::uint32_t e0 = wc.offset[i], e1 = wc.offset[i + 1];
    std::size_t closed_count = 0;
    const Vec3 xi = ps.x[i];
    const Real ri = ps.radius[i];
    Vec3 fi{}, ti{};
    const bool overlapping_pieces = e1 - e0 > 1 && may_shadow(walls, wc, e0, e1);
    if (overlapping_pieces) hand_over_history(walls, xi, ri, wc, e0, e1);
    for (std::uint32_t e = e0; e < e1; ++e) {
      const Wall& w = walls[wc.wall[e]];
      WallTouch t;
      bool closed = w.touch(xi, ri, wc.prim[e], t);
      if (closed && overlapping_pieces) closed = !shadowed(walls, xi, ri, wc, e0, e1, e, t);
      if (!closed) {
        wc.state[e] = ContactState{};
        wc.force[e] = Vec3{};
        continue;
      }
      const Real mi = ps.mass[i];  // read only for a closed contact (a miss for most near particles)
      ContactInput in;
      in.n = t.n;
      in.delta = t.delta;
      in.rstar = ri;
      in.mstar = mi;
      in.cri = ri - 0.5 * t.delta;
      in.crj = 0;
      in.vrel = ps.v[i];
      in.wi = ps.omega[i];
      in.wj = Vec3{};
      in.inertia_r = 1.4 * mi * ri * ri;
      in.rolling_lever = in.cri;
      const ContactOutput out =
          contact_kernel<Normal, Rolling>(table(ps.material[i], w.material()), in, dt, wc.state[e]);
      fi += out.force_i;
      ti += out.torque_i;
      wc.force[e] = out.force_i;
      ++closed_count;
    }
    if (closed_count == 0) return 0;  // most near particles touch nothing: f and torque stay unread
    ps.f[i] += fi;
    ps.torque[i] += ti;
    return closed_count;
  };
  // Only particles near a wall have entries: visit those (a bed on a floor: one layer in many).
  // They lie apart in memory (one in each column of cells), so each visit would wait on memory for
  // its position: fetch those some particles ahead.
  // A particle that touched a wall at the last evaluation (its first entry's force is not zero)
  // most likely touches it again: its velocity, spin, force, torque and mass are fetched too,
  // nearer, as the contact law reads them soon after the position.
  constexpr std::ptrdiff_t kAhead = 32, kTouchingAhead = 16;
  const auto first = std::lower_bound(wc.near.begin(), wc.near.end(), begin);
  const auto last = std::lower_bound(first, wc.near.end(), end);
  std::size_t contacts = 0;
  for (auto it = first; it != last; ++it) {
    if (last - it > kAhead) {
      const std::uint32_t ahead = it[kAhead];
      __builtin_prefetch(&ps.x[ahead]);
      __builtin_prefetch(&ps.radius[ahead]);
      __builtin_prefetch(&wc.offset[ahead]);
    }
    if (last - it > kTouchingAhead) {
      const std::uint32_t soon = it[kTouchingAhead];
      if (!(wc.force[wc.offset[soon]] == Vec3{})) {
        __builtin_prefetch(&ps.v[soon]);
        __builtin_prefetch(&ps.omega[soon]);
        __builtin_prefetch(&ps.f[soon]);
        __builtin_prefetch(&ps.torque[soon]);
        __builtin_prefetch(&ps.mass[soon]);
        __builtin_prefetch(&ps.material[soon]);
      }
    }
    contacts += wall_contacts_of(*it);
  }
  return contacts;
}

}  // namespace

std::size_t wall_forces_of(ParticleStore& ps, WallContactList& wc, const std::vector<Wall>& walls,
                           const ContactTable& table, NormalKind normal, RollingKind rolling, Real dt,
                           std::size_t begin, std::size_t end) {
  if (wc.size() == 0) return 0;
  return dispatch_contact_model(normal, rolling, [&]<class N, class R>() {
    return wall_loop<N, R>(ps, wc, walls, table, dt, begin, end);
  });
}

void sum_wall_forces(const ParticleStore& ps, const WallContactList& wc, std::vector<Vec3>& wall_force) {
  std::fill(wall_force.begin(), wall_force.end(), Vec3{});
  for (const std::uint32_t i : ps.by_id())
    for (std::uint32_t e = wc.offset[i]; e < wc.offset[i + 1]; ++e) wall_force[wc.wall[e]] -= wc.force[e];
}

std::size_t compute_wall_forces(ParticleStore& ps, WallContactList& wc, const std::vector<Wall>& walls,
                                const ContactTable& table, NormalKind normal, RollingKind rolling, Real dt,
                                std::vector<Vec3>& wall_force) {
  // Each thread the near particles within its own share of the particles.
  std::size_t contacts = 0;
  parallel_ranges(ps.n_owned(), [&](std::size_t begin, std::size_t end) {
    const std::size_t mine = wall_forces_of(ps, wc, walls, table, normal, rolling, dt, begin, end);
#pragma omp atomic
    contacts += mine;
  });
  wall_force.assign(walls.size(), Vec3{});
  sum_wall_forces(ps, wc, wall_force);
  return contacts;
}

}  // namespace talus
