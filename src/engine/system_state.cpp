// System::save_state / resume: the checkpoint of the dynamic state (docs/ARCHITECTURE.md).
//
// The state is written the same way on any number of processes, so that a checkpoint resumes on
// any number: what a build makes (the order of the particles, the ghosts, the pair and wall
// lists) is not stored but made again from the positions of the last build, which are, with the
// ids, all that decides it (System::rebuild; the same on any number of ranks,
// domain/comm_mpi.hpp). What the steps since then changed is stored: every particle's state and
// every contact's history, by particle ids. The open-pair skip starts over (every pair checked at
// the first evaluation), which changes no force.
#include <algorithm>
#include <cmath>
#include <tuple>

#include <fmt/format.h>

#include "engine/system.hpp"

namespace talus {

namespace {

// A pair's history as the file holds it: its particles' ids (a < b: its row is a's), then the
// law's Reals.
struct PairRecord {
  ParticleId a, b;
  bool operator<(const PairRecord& o) const { return std::tie(a, b) < std::tie(o.a, o.b); }
};

bool wall_key_less(const SavedWallContact& x, const SavedWallContact& y) {
  return std::tie(x.id, x.wall, x.prim) < std::tie(y.id, y.wall, y.prim);
}

bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Every process's pairs with a history (as PairList::save_history keeps them: the touching pairs
// whose slot holds anything), by ids, in increasing (a, b), on rank 0 (which writes the file).
void write_pair_histories(BinaryWriter& w, const PairList& pairs, const ParticleStore& ps, Comm& comm) {
  const std::size_t hs = pairs.history_size();
  std::vector<std::byte> mine;
  for (std::size_t i = 0; i < pairs.n_rows(); ++i)
    for (std::uint32_t p = pairs.offset[i]; p < pairs.offset[i + 1]; ++p) {
      if (!pairs.touching[p] || !pairs.has_history(p)) continue;
      put_bytes(mine, PairRecord{ps.id[i], ps.id[pairs.j[p]]});
      for (std::size_t h = 0; h < hs; ++h) put_bytes(mine, pairs.slot(p)[h]);
    }
  const std::vector<std::byte> all_pairs = comm.collect_bytes(mine);
  const std::size_t record = sizeof(PairRecord) + hs * sizeof(Real);
  std::vector<std::size_t> at(all_pairs.size() / record);
  for (std::size_t k = 0; k < at.size(); ++k) at[k] = k * record;
  const auto rec = [&](std::size_t offset) {
    const std::byte* p = all_pairs.data() + offset;
    return take_bytes<PairRecord>(p);
  };
  std::sort(at.begin(), at.end(), [&](std::size_t x, std::size_t y) { return rec(x) < rec(y); });
  std::vector<PairRecord> ids(at.size());
  std::vector<Real> history(at.size() * hs);
  for (std::size_t k = 0; k < at.size(); ++k) {
    const std::byte* p = all_pairs.data() + at[k];
    ids[k] = take_bytes<PairRecord>(p);
    for (std::size_t h = 0; h < hs; ++h) history[k * hs + h] = take_bytes<Real>(p);
  }
  w.section("pair histories");
  w.value(static_cast<std::uint64_t>(hs));
  w.vector(ids);
  w.vector(history);
}

// Every process's wall contacts with a history, in increasing (id, wall, primitive), on rank 0.
void write_wall_histories(BinaryWriter& w, const WallContactList& walls_list, const ParticleStore& ps,
                          Comm& comm) {
  std::vector<std::byte> mine_walls;
  for (const SavedWallContact& c : walls_list.save_history(ps)) {
    put_bytes(mine_walls, c.id);
    put_bytes(mine_walls, c.wall);
    put_bytes(mine_walls, c.prim);
    put_bytes(mine_walls, c.state);
  }
  const std::vector<std::byte> all_walls = comm.collect_bytes(mine_walls);
  std::vector<SavedWallContact> walls;
  for (const std::byte* p = all_walls.data(); p < all_walls.data() + all_walls.size();) {
    SavedWallContact c{};
    c.id = take_bytes<ParticleId>(p);
    c.wall = take_bytes<std::uint16_t>(p);
    c.prim = take_bytes<std::uint32_t>(p);
    c.state = take_bytes<ContactState>(p);
    walls.push_back(c);
  }
  std::sort(walls.begin(), walls.end(), wall_key_less);
  // (field by field: the struct's padding is no part of the state)
  std::vector<ParticleId> wall_ids;
  std::vector<std::uint16_t> wall_index;
  std::vector<std::uint32_t> prims;
  std::vector<ContactState> states;
  for (const SavedWallContact& c : walls) {
    wall_ids.push_back(c.id);
    wall_index.push_back(c.wall);
    prims.push_back(c.prim);
    states.push_back(c.state);
  }
  w.section("wall histories");
  w.vector(wall_ids);
  w.vector(wall_index);
  w.vector(prims);
  w.vector(states);
}

// The position of `id` among `ids` (increasing), or ids.size() if it is not there.
std::size_t index_in(const std::vector<ParticleId>& ids, ParticleId id) {
  const auto it = std::lower_bound(ids.begin(), ids.end(), id);
  return it != ids.end() && *it == id ? static_cast<std::size_t>(it - ids.begin()) : ids.size();
}

// What write_pair_histories wrote, each pair checked: two particles of `ids`, in increasing
// (a, b), finite.
SavedHistories read_pair_histories(BinaryReader& r, std::size_t hs_expected,
                                   const std::vector<ParticleId>& ids_in) {
  const std::size_t n = ids_in.size();
  r.section("pair histories");
  const auto hs = r.value<std::uint64_t>();
  if (hs != hs_expected)
    r.fail(fmt::format("{} Reals of history a pair, the contact law keeps {}", hs, hs_expected));
  SavedHistories saved;
  std::vector<PairRecord> ids;
  r.vector(ids);
  saved.history_size = hs;
  r.vector(saved.history);
  if (saved.history.size() != ids.size() * hs) r.fail("pair histories of another length than their pairs");
  if (!std::all_of(saved.history.begin(), saved.history.end(), [](Real h) { return std::isfinite(h); }))
    r.fail("a pair history that is not finite");
  const std::size_t id_end = n == 0 ? 0 : static_cast<std::size_t>(ids_in[n - 1].value) + 1;
  saved.start.assign(id_end, 0);
  saved.count.assign(id_end, 0);
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (index_in(ids_in, ids[k].a) == n || index_in(ids_in, ids[k].b) == n ||
        (k > 0 && !(ids[k - 1] < ids[k])))
      r.fail(
          fmt::format("pair history {} names particles {} and {}: not two particles of the state, or not in "
                      "increasing ids",
                      k, ids[k].a.value, ids[k].b.value));
    const std::size_t a = ids[k].a.value;
    if (saved.count[a]++ == 0) saved.start[a] = static_cast<std::uint32_t>(k);
    saved.contacts.push_back({ids[k].a, ids[k].b, 0});
  }
  return saved;
}

// What write_wall_histories wrote, each contact checked: a particle of `ids`, a wall and
// primitive of `walls`, finite, in increasing keys.
std::vector<SavedWallContact> read_wall_histories(BinaryReader& r, const std::vector<Wall>& walls,
                                                  const std::vector<ParticleId>& ids_in) {
  r.section("wall histories");
  std::vector<ParticleId> wall_ids;
  std::vector<std::uint16_t> wall_index;
  std::vector<std::uint32_t> prims;
  std::vector<ContactState> states;
  r.vector(wall_ids);
  r.vector(wall_index);
  r.vector(prims);
  r.vector(states);
  if (wall_index.size() != wall_ids.size() || prims.size() != wall_ids.size() ||
      states.size() != wall_ids.size())
    r.fail("wall history arrays of different lengths");
  std::vector<SavedWallContact> saved;
  for (std::size_t k = 0; k < wall_ids.size(); ++k) {
    const SavedWallContact c{wall_ids[k], wall_index[k], prims[k], states[k]};
    if (index_in(ids_in, c.id) == ids_in.size() || c.wall >= walls.size() ||
        c.prim >= walls[c.wall].n_primitives() || !finite(c.state.shear) || !finite(c.state.rolling) ||
        (!saved.empty() && !wall_key_less(saved.back(), c)))
      r.fail(
          fmt::format("wall history {} of particle {} on wall {}: not a particle, wall and primitive of "
                      "the state, not finite, or not in increasing keys",
                      k, c.id.value, c.wall));
    saved.push_back(c);
  }
  return saved;
}

}  // namespace

void System::save_state(BinaryWriter& w) const {
  w.section("system");
  w.value(static_cast<std::uint32_t>(sizeof(Real)));
  w.value(settings_.dt);
  w.value(settings_.skin);
  w.value(static_cast<std::uint64_t>(walls_.size()));
  for (const Wall& wall : walls_) {
    w.string(wall.name());
    w.value(wall.add_time());
    w.value(wall.remove_time());
  }
  w.value(gravity_.initial());
  w.vector(gravity_.changes());
  w.value(time_);
  w.value(step_);
  w.value(build_step_);
  w.value(static_cast<std::uint64_t>(n_builds_));
  w.value(static_cast<std::uint64_t>(pair_contacts()));
  w.value(static_cast<std::uint64_t>(wall_contacts()));
  w.value(static_cast<std::uint64_t>(removed_count_));
  w.value(removed_mass_);
  w.value(static_cast<std::uint8_t>(rebuild_requested_));

  // Every owned particle in increasing id, its position at the last build beside it.
  IdRows built;
  built.width = 3;
  for (std::size_t i = 0; i < x_built_.size() && i < ps_.n_owned(); ++i)
    built.add(ps_.id[i], {x_built_[i].x, x_built_[i].y, x_built_[i].z});
  comm_->collect_by_id(built);
  ParticleStore owned;
  if (comm_->distributed()) {
    owned = writer_particles(pack_owned());  // (rank 0 writes the file; the others hold none)
  } else {
    owned = ps_;
    owned.clear_ghosts();
    owned.permute_owned(owned.by_id());
  }
  w.section("particles");
  owned.save(w);
  w.section("build positions");
  std::vector<Vec3> xb(built.size());
  for (std::size_t k = 0; k < built.size(); ++k) xb[k] = {built.row(k)[0], built.row(k)[1], built.row(k)[2]};
  w.vector(xb);
  // The order of the last build when it did not sort (one process, neighbor.sort_every != 1):
  // the ids in memory order. Empty when it sorted: a resume sorts again, to the same order.
  std::vector<ParticleId> memory_order;
  if (!build_sorted_)
    memory_order.assign(ps_.id.begin(), ps_.id.begin() + static_cast<std::ptrdiff_t>(ps_.n_owned()));
  w.value(static_cast<std::uint8_t>(build_sorted_));
  w.vector(memory_order);

  // The histories, by ids, in increasing (a, b) and (id, wall, primitive): each process's rows
  // and wall contacts, gathered.
  write_pair_histories(w, pairs_, ps_, *comm_);
  write_wall_histories(w, wall_list_, ps_, *comm_);
}

bool System::read_clock(BinaryReader& r) {
  r.section("system");
  if (r.value<std::uint32_t>() != sizeof(Real)) r.fail("written with another floating-point type");
  const Real dt = r.value<Real>(), skin = r.value<Real>();
  if (dt != settings_.dt || skin != settings_.skin)
    r.fail(fmt::format("time step {} s and skin {} m differ from the configuration's {} s and {} m", dt, skin,
                       settings_.dt, settings_.skin));
  const auto n_walls = r.value<std::uint64_t>();
  if (n_walls != walls_.size())
    r.fail(fmt::format("{} walls, the configuration has {}", n_walls, walls_.size()));
  for (Wall& wall : walls_) {
    const std::string name = r.string();
    if (name != wall.name())
      r.fail(fmt::format("wall '{}' where the configuration has '{}'", name, wall.name()));
    const Real add = r.value<Real>(), remove = r.value<Real>();
    wall.set_lifetime(add, remove);
  }
  const Vec3 g0 = r.value<Vec3>();
  std::vector<GravityChange> changes;
  r.vector(changes);
  gravity_ = GravitySchedule(g0, std::move(changes));
  time_ = r.value<Real>();
  step_ = r.value<std::int64_t>();
  build_step_ = r.value<std::int64_t>();
  n_builds_ = r.value<std::uint64_t>();
  const auto pair_contacts = r.value<std::uint64_t>();
  const auto wall_contacts = r.value<std::uint64_t>();
  removed_count_ = r.value<std::uint64_t>();
  removed_mass_ = r.value<Real>();
  const bool rebuild_requested = r.value<std::uint8_t>() != 0;
  balance_step_ = step_;  // (the cuts start even, and the work is measured from here)
  if (!(time_ >= 0) || step_ < 0 || !(removed_mass_ >= 0) || build_step_ < 0 || build_step_ > step_ ||
      n_builds_ == 0)
    r.fail("a negative or undefined clock or counter, or a last build after the clock");
  // (the counts of the last evaluation: one process holds them, every sum over ranks gives them)
  pair_contacts_ = comm_->rank() == 0 ? pair_contacts : 0;
  wall_contacts_count_ = comm_->rank() == 0 ? wall_contacts : 0;
  return rebuild_requested;
}

void System::resume(BinaryReader& r) {
  check_sort_every();
  const bool rebuild_requested = read_clock(r);
  r.section("particles");
  ParticleStore loaded;
  loaded.load(r, table_.n_materials());
  const std::size_t n = loaded.n_owned();
  if (loaded.n_ghost() != 0) r.fail("ghosts among the particles (a state holds owned particles alone)");
  for (std::size_t i = 1; i < n; ++i)
    if (!(loaded.id[i - 1] < loaded.id[i])) r.fail("particles not in increasing id");
  const std::vector<ParticleId> ids_in_order(loaded.id.begin(), loaded.id.end());
  const auto index_of = [&](ParticleId id) { return index_in(ids_in_order, id); };
  r.section("build positions");
  std::vector<Vec3> xb;
  r.vector(xb);
  const bool sorted = r.value<std::uint8_t>() != 0;
  std::vector<ParticleId> memory_order;
  r.vector(memory_order);
  // (particles added since the last build have none: the next step builds anew)
  if (xb.size() != n && !(rebuild_requested && xb.size() <= n))
    r.fail(fmt::format("{} build positions for {} particles", xb.size(), n));
  if (!std::all_of(xb.begin(), xb.end(), finite)) r.fail("a build position that is not finite");
  if (!sorted) {
    std::vector<ParticleId> ids = memory_order;
    std::sort(ids.begin(), ids.end());
    if (ids != ids_in_order) r.fail("the order of the last build is not one of the particles' ids each once");
  }

  ps_ = std::move(loaded);
  // The models (and so the pair list's history slot) and the cutoff follow from the
  // configuration and the particles, as in setup().
  choose_models();
  Histories saved;
  saved.pairs = read_pair_histories(r, pairs_.history_size(), ids_in_order);
  saved.walls = read_wall_histories(r, walls_, ids_in_order);

  if (rebuild_requested) {
    // The next step builds anew from the positions it has then, and puts these histories back.
    keep_build_positions();
    resumed_histories_ = std::move(saved);
    build_sorted_ = sorted;
    set_travel_margins(travel_margins(comm_->max_all(position_extent(std::span<const Vec3>(ps_.x.data(), n))),
                                      settings_.skin, cutoff_));
    update_split();
    rebuild_requested_ = true;
    return;
  }
  // The last build again, from its positions (every rank keeping its own, as at setup), then the
  // state of now put back by id.
  PositionsById now{ids_in_order, std::vector<Vec3>(ps_.x.begin(), ps_.x.end())};
  std::copy(xb.begin(), xb.end(), ps_.x.begin());
  if (!sorted) {
    std::vector<std::uint32_t> perm(n);
    for (std::size_t k = 0; k < n; ++k) perm[k] = static_cast<std::uint32_t>(index_of(memory_order[k]));
    ps_.permute_owned(perm);
  }
  build_sorted_ = sorted;
  repeat_last_build(saved, now);
}

void System::repeat_last_build(Histories& saved, const PositionsById& now) {
  build_lists(saved.pairs, saved.walls, build_sorted_, static_cast<Real>(build_step_) * settings_.dt);
  for (std::size_t i = 0; i < ps_.n_owned(); ++i) {
    const std::size_t k = index_in(now.id, ps_.id[i]);
    if (k == now.id.size())
      throw Error(fmt::format("rank {}: no position now for particle id {} after the build was repeated",
                              comm_->rank(), ps_.id[i].value));
    ps_.x[i] = now.x[k];
  }
  comm_->update_ghosts(ps_);
  rebuild_requested_ = false;
}

void System::move_cuts_now() {
  // The build repeated under the new cuts, from the build's positions: the same lists, order
  // and margins as that build had, so no bit of what follows changes (the argument of resume,
  // which does the same onto another number of ranks). Each particle's position now goes with
  // it: the ones that change rank are gathered to all (a few layers at the old cuts).
  Histories saved{pairs_.save_history(ps_), wall_list_.save_history(ps_)};
  const std::size_t n = ps_.n_owned();
  const auto [lo, hi] = comm_->subdomain();  // under the new cuts
  IdRows leaving;
  leaving.width = 3;
  PositionsById now;
  {
    std::vector<std::pair<ParticleId, Vec3>> kept;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& x = ps_.x[i];
      if (x_built_[i].x >= lo && x_built_[i].x < hi)
        kept.emplace_back(ps_.id[i], x);
      else
        leaving.add(ps_.id[i], {x.x, x.y, x.z});
    }
    comm_->gather_by_id(leaving);
    for (std::size_t k = 0; k < leaving.size(); ++k) {
      const Real* r = leaving.row(k);
      kept.emplace_back(leaving.id[k], Vec3{r[0], r[1], r[2]});
    }
    std::sort(kept.begin(), kept.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [id, x] : kept) {
      now.id.push_back(id);
      now.x.push_back(x);
    }
  }
  std::copy(x_built_.begin(), x_built_.end(), ps_.x.begin());
  repeat_last_build(saved, now);  // (not a build of the run's: n_builds_ counts rebuild()'s)
}

}  // namespace talus
