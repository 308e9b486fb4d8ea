#include "engine/system.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <span>
#include <tuple>

#include <fmt/format.h>

#include "contact/pair_forces.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/parallel.hpp"
#include "engine/travel_bound.hpp"
#include "geometry/wall_contacts.hpp"

namespace talus {

namespace {

// Adds the time spent inside MPI while it lives to `into` (System::MpiWaits).
struct MpiSpan {
  MpiSpan(const Comm& comm, double& into) : comm_(comm), into_(into), start_(comm.traffic().mpi_s) {}
  ~MpiSpan() { into_ += comm_.traffic().mpi_s - start_; }
  MpiSpan(const MpiSpan&) = delete;
  MpiSpan& operator=(const MpiSpan&) = delete;

 private:
  const Comm& comm_;
  double& into_;
  double start_;
};

// The force loops are compiled once per (normal, rolling) choice, so every particle material
// pair must share one choice, and every particle-wall pair another.
struct ModelChoice {
  const char* what;  // "particle-particle" or "particle-wall"
  bool chosen = false;
  NormalKind normal = NormalKind::hooke;
  RollingKind rolling = RollingKind::none;

  void take(const ContactTable& table, MaterialIndex a, MaterialIndex b) {
    const ContactParams& p = table(a, b);
    if (!chosen) {
      normal = p.normal;
      rolling = p.rolling;
      chosen = true;
    } else if (p.normal != normal || p.rolling != rolling) {
      throw ConfigError(fmt::format(
          "[contact.{}-{}] normal/rolling model differs from another {} pair (expected one normal "
          "and one rolling model for all {} contacts)",
          table.name_of(a), table.name_of(b), what, what));
    }
  }
};

void uniform_models(const ContactTable& table, const ParticleStore& ps, const std::vector<Wall>& walls,
                    ModelChoice& pp, ModelChoice& pw) {
  std::vector<std::uint8_t> used(table.n_materials(), 0);
  for (std::size_t i = 0; i < ps.n_owned(); ++i) used[ps.material[i]] = 1;
  for (std::size_t a = 0; a < used.size(); ++a) {
    if (!used[a]) continue;
    const auto ma = static_cast<MaterialIndex>(a);
    for (std::size_t b = 0; b < used.size(); ++b) {
      if (!used[b]) continue;
      const auto mb = static_cast<MaterialIndex>(b);
      if (!table.has(ma, mb))
        throw ConfigError(
            fmt::format("no [[contact]] for materials '{}' and '{}' (both are used by particles)",
                        table.name_of(ma), table.name_of(mb)));
      pp.take(table, ma, mb);
    }
    for (const Wall& w : walls) {
      if (!table.has(ma, w.material()))
        throw ConfigError(fmt::format("no [[contact]] for particle material '{}' and wall '{}' material '{}'",
                                      table.name_of(ma), w.name(), table.name_of(w.material())));
      pw.take(table, ma, w.material());
    }
  }
}

}  // namespace

System::System(Box box, ContactTable contacts, std::vector<Wall> walls, GravitySchedule gravity,
               SystemSettings settings, std::unique_ptr<Comm> comm)
    : box_(box),
      table_(std::move(contacts)),
      walls_(std::move(walls)),
      gravity_(std::move(gravity)),
      settings_(settings),
      comm_(std::move(comm)) {}

Real System::max_radius() const {
  Real r = 0;
  for (std::size_t i = 0; i < ps_.n_owned(); ++i) r = std::max(r, ps_.radius[i]);
  return r;
}

void System::check_sort_every() const {
  if (comm_->size() > 1 && settings_.sort_every != 1)
    throw ConfigError(fmt::format(
        "neighbor.sort_every = {} on {} ranks (expected 1: every rank puts its particles in the order of all "
        "at every build, so that its sums add up in that order)",
        settings_.sort_every, comm_->size()));
}

void System::setup() {
  check_sort_every();
  choose_models();
  rebuild_requested_ = true;
  rebuild();
  init_forces(gravity_.at(time_));
  compute_forces();
}

void System::choose_models() {
  ModelChoice pp{"particle-particle"}, pw{"particle-wall"};
  uniform_models(table_, ps_, walls_, pp, pw);
  pp_normal_ = pp.normal;
  pp_rolling_ = pp.rolling;
  pw_normal_ = pw.normal;
  pw_rolling_ = pw.rolling;
  // The pair list keeps the history slot the particle-particle law declares.
  const std::size_t slots = contact_history_size(pp_normal_, pp_rolling_);
  if (pairs_.history_size() != slots) pairs_ = PairList(slots);
  cutoff_ = 2 * max_radius() + settings_.skin;
  for (int a = 0; a < 3; ++a)
    if (box_.periodic[a] && box_.length(a) < 2 * cutoff_)
      throw ConfigError(fmt::format(
          "[domain] periodic length along {} is {} m (expected >= 2 * (2 * largest radius + skin) = {} m)",
          "xyz"[a], box_.length(a), 2 * cutoff_));
}

void System::rebuild() {
  ScopedTimer timer(timers_, Phase::neighbor);
  Histories saved;
  if (resumed_histories_) {
    saved = std::move(*resumed_histories_);
    resumed_histories_.reset();
  } else {
    saved = {pairs_.save_history(ps_), wall_list_.save_history(ps_)};
  }
  const bool sort =
      settings_.sort_every > 0 && n_builds_ % static_cast<std::size_t>(settings_.sort_every) == 0;
  if (balance_due()) balance();
  build_lists(saved.pairs, saved.walls, sort, time_);
  build_step_ = step_;
  ++n_builds_;
  rebuild_requested_ = false;
}

bool System::balance_due() const {
  return comm_->distributed() && settings_.balance_every > 0 &&
         step_ - balance_step_ >= settings_.balance_every;
}

bool System::balance() {
  // This rank's compute time since the last check: the time in advance() less the time inside
  // MPI there (transfers and waiting for the others, which is no work of this rank's; the
  // outputs' gathers, where the ranks wait for rank 0's writing, are outside).
  const double compute = advance_s_, mpi = advance_mpi_s_;
  const double work = std::max(0.0, (compute - balance_compute_s_) - (mpi - balance_mpi_s_));
  // The time is shared among the particles by their contacts (engine/load_balance.hpp): where
  // the lists still are those of the particles held now.
  const std::size_t n = ps_.n_owned();
  const bool lists = pairs_.n_rows() == n && wall_list_.offset.size() == n + 1;
  const std::vector<std::uint32_t> weight =
      lists ? particle_work(pairs_, wall_list_, n) : std::vector<std::uint32_t>{};
  imbalance_ = comm_->balance(std::span<const Vec3>(ps_.x.data(), n), weight, work, min_slab_width(),
                              settings_.balance_threshold);
  const bool moved = imbalance_ > settings_.balance_threshold;
  if (moved) ++rebalances_;
  balance_step_ = step_;
  balance_compute_s_ = compute;
  balance_mpi_s_ = mpi;
  return moved;
}

void System::build_lists(SavedHistories& saved_pairs, std::vector<SavedWallContact>& saved_walls, bool sort,
                         Real time) {
  ps_.clear_ghosts();
  comm_->start_cuts(std::span<const Vec3>(ps_.x.data(), ps_.n_owned()), min_slab_width());
  const ExchangeResult ex = comm_->exchange(ps_, box_);
  removed_count_ += ex.removed;
  removed_mass_ += ex.removed_mass;
  if (comm_->distributed()) move_histories(ex, saved_pairs, saved_walls);
  build_sorted_ = sort;
  if (sort) {
    // Cell order: particles near in space are near in memory. Within a cell by id, so that the
    // order, and every sum that follows it (the pair list's rows and pairs, the j sides), is a
    // function of the positions and ids alone, not of the order the particles came in. The
    // grid spans every process's particles: each rank's order is the one process's, restricted
    // to its own (and its key, cell then id, orders the j-side records, settle_records).
    const std::span<const Vec3> owned(ps_.x.data(), ps_.n_owned());
    Vec3 lo, hi;
    bounding_box(owned, lo, hi);
    comm_->bounds(lo, hi);
    grid_.build(owned, cutoff_, lo, hi);
    grid_.sort_cells_by_id(std::span<const ParticleId>(ps_.id.data(), ps_.n_owned()));
    const auto order = grid_.order();
    const std::vector<std::uint32_t> perm(order.begin(), order.end());
    ps_.permute_owned(perm);
    if (comm_->distributed()) {
      const auto cells = grid_.point_cells();
      order_key_.resize(perm.size());
      for (std::size_t k = 0; k < perm.size(); ++k)
        order_key_[k] = static_cast<std::uint64_t>(cells[perm[k]]) << 24 | ps_.id[k].value;
    }
  }
  comm_->build_ghosts(ps_, box_, cutoff_);
  if (comm_->distributed()) {
    // The particles whose j-side terms are settled as records: every ghost, and the owned
    // particles that have one somewhere.
    deferred_.assign(ps_.size(), 1);
    const auto& exported = comm_->exported();
    std::copy(exported.begin(), exported.end(), deferred_.begin());
    record_slot_.assign(ps_.n_owned(), kNoSlot);
    record_owner_.clear();
    for (std::size_t i = 0; i < ps_.n_owned(); ++i)
      if (exported[i]) {
        record_slot_[i] = static_cast<std::uint32_t>(record_owner_.size());
        record_owner_.push_back(static_cast<std::uint32_t>(i));
      }
  }
  grid_.build(ps_.x, cutoff_);
  pairs_.build(ps_, grid_, settings_.skin);
  pairs_.restore_history(ps_, saved_pairs);
  wall_list_.build(ps_, walls_, time, settings_.skin);
  wall_list_.restore_history(ps_, saved_walls);
  keep_build_positions();
  set_travel_margins(
      travel_margins(comm_->max_all(position_extent(std::span<const Vec3>(ps_.x.data(), ps_.x.size()))),
                     settings_.skin, cutoff_));
  update_split();
}

void System::keep_build_positions() {
  x_built_.assign(ps_.x.begin(), ps_.x.begin() + static_cast<std::ptrdiff_t>(ps_.n_owned()));
  x_at_build_.resize(ps_.n_owned());
  for (std::size_t i = 0; i < ps_.n_owned(); ++i)
    x_at_build_[i] = {static_cast<float>(ps_.x[i].x), static_cast<float>(ps_.x[i].y),
                      static_cast<float>(ps_.x[i].z)};
}

void System::set_travel_margins(const TravelMargins& m) {
  margins_ = m;
  pairs_.recheck_margin = m.recheck;
  travel_ = 0;  // the list's pairs all start unchecked (PairList::build)
}

Real System::advance_travel(Real travel, const KickFlags& k, std::size_t begin, std::size_t end) {
  travel = next_travel(travel, k, settings_.dt, margins_.drift);
  if (travel < kTravelLimit) return travel;
  std::fill(pairs_.recheck.begin() + pairs_.offset[begin], pairs_.recheck.begin() + pairs_.offset[end], 0.0f);
  return 0;
}

void System::update_split() {
  const std::size_t n = ps_.n_owned();
  const int nt = threaded(n) ? omp_get_max_threads() : 1;
  if (nt == 1 || pairs_.n_rows() != n ||
      wall_list_.offset.size() != n + 1) {  // lists not (yet) built: by count
    split_ = even_split(n, nt);
    return;
  }
  split_ = balance_.split(particle_work(pairs_, wall_list_, n), nt);
}

bool System::walls_changed(Real t_old, Real t_new) const {
  for (const Wall& w : walls_)
    if (w.active_at(t_old) != w.active_at(t_new)) return true;
  return false;
}

void System::init_forces(const Vec3& g) {
  const std::size_t n = ps_.n_owned();
  parallel_for(n, [&](std::size_t i) {
    ps_.f[i] = ps_.fixed[i] ? Vec3{} : g * ps_.mass[i];
    ps_.torque[i] = Vec3{};
  });
}

void System::compute_forces() {
  // Owned forces start at the weight (set in the first half-kick or init_forces). Local images
  // take no force (their terms go to their owners); other ghosts start at zero (below). Two passes, each
  // thread on its own share of the particles: (1) the i sides of its rows' pairs and its particles' wall
  // contacts; (2) after the barrier, the j sides of its particles, their images' folded onto them when the
  // images are held locally (otherwise each image's sum goes to its owner through the Comm afterwards). Every
  // particle sums in the same order for any thread count: weight, i sides in row order, walls, j sides in
  // pair order. Both orders follow the particles' order in memory, which the cell sort sets from their
  // positions and ids alone (rebuild).
  const auto start = std::chrono::steady_clock::now();
  if (comm_->local_images()) {
    ps_.ensure_indexed();
  } else if (!comm_->distributed()) {
    // Ghosts whose motion this process's travel bound has not seen: check every pair (a
    // distributed Comm shares the bound, combine in first_half). Their forces start at zero each
    // evaluation; reverse_forces sends them back afterwards.
    pairs_.recheck_all();
    for (std::size_t g = ps_.n_owned(); g < ps_.size(); ++g) ps_.f[g] = ps_.torque[g] = Vec3{};
  }
  const std::uint8_t* deferred = comm_->distributed() ? deferred_.data() : nullptr;
  pairs_.keep_rows = comm_->distributed();
  pairs_.prepare_j_sides(split_.shares());
  std::size_t pair_count = 0, wall_count = 0;
  double wall_seconds = 0;  // thread 0's, as the phase split of a threaded pass
  parallel_shares(split_, [&](std::size_t, std::size_t, int t, int nt) {
    const ShareCounts c = force_share_i(t, travel_, wall_seconds);
#pragma omp atomic
    pair_count += c.pairs;
#pragma omp atomic
    wall_count += c.walls;
#pragma omp barrier
    pair_j_sides(ps_, pairs_, t, nt, deferred);
  });
  if (comm_->distributed()) {
    const MpiSpan span(*comm_, waits_.records_s);
    settle_records();
  } else if (!comm_->local_images())
    comm_->reverse_forces(ps_);
  pair_contacts_ = pair_count;
  wall_contacts_count_ = wall_count;
  const auto finish = std::chrono::steady_clock::now();
  timers_.add(Phase::wall_forces, wall_seconds);
  timers_.add(Phase::pair_forces, std::chrono::duration<double>(finish - start).count() - wall_seconds);
}

System::ShareCounts System::force_share_i(int t, Real travel, double& wall_seconds) {
  ShareCounts c;
  c.pairs = pair_i_sides(ps_, pairs_, table_, pp_normal_, pp_rolling_, settings_.dt, travel,
                         comm_->fold_images(), split_, t);
  const auto walls_start = std::chrono::steady_clock::now();
  c.walls = wall_forces_of(ps_, wall_list_, walls_, table_, pw_normal_, pw_rolling_, settings_.dt,
                           split_.begin(t), split_.end(t));
  if (t == 0)
    wall_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - walls_start).count();
  return c;
}

void System::force_share_j(int t, int nt) { pair_j_sides(ps_, pairs_, t, nt); }

void System::step() { advance(1); }

void System::advance(std::int64_t steps) {
  const auto start = std::chrono::steady_clock::now();
  const double mpi0 = comm_->traffic().mpi_s;
  // A balance check between builds (they are far apart in a bed at rest); at a build, rebuild()
  // checks (and a pending one comes at the next step).
  if (steps > 0 && !rebuild_requested_ && balance_due() && balance()) {
    ScopedTimer timer(timers_, Phase::neighbor);
    move_cuts_now();
    ++moves_between_builds_;
  }
  advance_steps(steps);
  advance_s_ += seconds_since(start);
  advance_mpi_s_ += comm_->traffic().mpi_s - mpi0;
}

void System::advance_steps(std::int64_t steps) {
  if (split_.bounds.back() != ps_.n_owned()) update_split();  // particles added since the last build
  // Between two steps of one call the second half-kick of the step before and the first
  // half-kick of this one run as one pass over the particles: the same operations in the same
  // order (bitwise the same trajectory as step() after step()), a third less memory traffic.
  // With a thread team and local images, the steps between rebuilds run in one parallel region
  // (run_fused); the step that rebuilds, and every step otherwise, run pass by pass below. Both
  // ways run the same per-share pieces in the same order: the same results.
  const bool fusable = split_.shares() > 1 && comm_->local_images();
  std::int64_t s = 0;
  while (s < steps) {
    bool moved = false, half_done = false;
    if (fusable && !rebuild_requested_) {
      const FusedResult r = run_fused(steps - s, /*finish_previous=*/s > 0);
      s += r.steps;
      if (r.bad) report_instability();
      if (!r.half) continue;  // the steps ran out
      half_done = true;
      moved = r.moved;
    }
    if (!half_done) moved = first_half(/*finish_previous=*/s > 0);
    const Real t_old = time_;
    ++step_;
    time_ = static_cast<Real>(step_) * settings_.dt;  // no drift from repeated addition
    if (walls_changed(t_old, time_)) rebuild_requested_ = true;
    if (rebuild_requested_ || moved) {
      rebuild();
    } else if (!comm_->local_images()) {  // local images were refreshed with their owners
      ScopedTimer timer(timers_, Phase::neighbor);
      const MpiSpan span(*comm_, waits_.ghosts_s);
      comm_->update_ghosts(ps_);
    }
    compute_forces();
    ++s;
  }
  if (steps > 0) second_half();
}

// run_fused's shared state: per-thread results, a cache line each (every thread reads them all
// after a barrier and so takes the same decision), the team's barrier, thread 0's timings.
struct System::FusedRun {
  struct alignas(64) Slot {
    KickFlags kick;
    ShareCounts counts;
  };
  FusedRun(int team_, std::int64_t max_steps_, bool finish_previous_, std::int64_t step0_, Real time0_)
      : team(team_),
        max_steps(max_steps_),
        finish_previous(finish_previous_),
        step0(step0_),
        time0(time0_),
        slots(static_cast<std::size_t>(team_)),
        barrier(team_) {}
  const int team;
  const std::int64_t max_steps;
  const bool finish_previous;
  const std::int64_t step0;
  const Real time0;
  std::vector<Slot> slots;
  SpinBarrier barrier;
  FusedResult result;
  double integrate_s = 0, pair_s = 0, wall_s = 0;  // thread 0's
  int short_team = 0;
};

System::FusedResult System::run_fused(std::int64_t max_steps, bool finish_previous) {
  ps_.ensure_indexed();
  const int team = split_.shares();
  pairs_.prepare_j_sides(team);
  FusedRun run(team, max_steps, finish_previous, step_, time_);
#pragma omp parallel num_threads(team)
  fused_thread(run, omp_get_thread_num());
  if (run.short_team) throw_short_team(team, run.short_team);
  finish_fused(run);
  return run.result;
}

void System::fused_thread(FusedRun& run, int t) {
  using Clock = std::chrono::steady_clock;
  const int nt = run.team;
  // (a team short of a thread would wait at the first barrier for ever: none starts)
  const bool whole = omp_get_num_threads() == nt;
  const std::size_t begin = whole ? split_.begin(t) : 0, end = whole ? split_.end(t) : 0;
  FusedRun::Slot& mine = run.slots[static_cast<std::size_t>(whole ? t : 0)];
  Real travel = travel_;  // each thread's copy: all take the same values
  std::int64_t k = 0;
  double busy = 0;  // this thread's own work, without the waits at barriers
  if (!whole && t == 0) run.short_team = omp_get_num_threads();
  while (whole && k < run.max_steps) {
    const auto t0 = Clock::now();
    mine.kick = kick_share(run.finish_previous || k > 0, run.step0 + k + 1, begin, end);
    busy += std::chrono::duration<double>(Clock::now() - t0).count();
    run.barrier.wait(t);
    KickFlags all;
    for (const FusedRun::Slot& slot : run.slots) all.widen(slot.kick);
    travel = advance_travel(travel, all, begin, end);
    const Real t_old = k == 0 ? run.time0 : static_cast<Real>(run.step0 + k) * settings_.dt;  // as advance()
    const Real t_new = static_cast<Real>(run.step0 + k + 1) * settings_.dt;
    const auto t1 = Clock::now();
    if (t == 0) run.integrate_s += std::chrono::duration<double>(t1 - t0).count();
    if (all.bad || all.moved || walls_changed(t_old, t_new)) {
      if (t == 0) {
        run.result.bad = all.bad != 0;
        run.result.half = !run.result.bad;
        run.result.moved = all.moved != 0;
      }
      break;
    }
    mine.counts = force_share_i(t, travel, run.wall_s);
    const auto t2 = Clock::now();
    busy += std::chrono::duration<double>(t2 - t1).count();
    run.barrier.wait(t);
    const auto t3 = Clock::now();
    force_share_j(t, nt);
    busy += std::chrono::duration<double>(Clock::now() - t3).count();
    // No barrier here: the next pass of this thread reads and writes only its own share
    // until the barrier that follows it, which every thread reaches after its j sides.
    if (t == 0) run.pair_s += std::chrono::duration<double>(Clock::now() - t1).count();
    ++k;
  }
  balance_.add_busy(t, busy);
  if (t == 0) {
    run.result.steps = k;
    travel_ = travel;
  }
}

void System::finish_fused(const FusedRun& run) {
  step_ = run.step0 + run.result.steps;
  time_ = static_cast<Real>(step_) * settings_.dt;
  if (run.result.steps > 0) {
    pair_contacts_ = wall_contacts_count_ = 0;
    for (const FusedRun::Slot& slot : run.slots) {
      pair_contacts_ += slot.counts.pairs;
      wall_contacts_count_ += slot.counts.walls;
    }
  }
  timers_.add(Phase::integrate, run.integrate_s);
  timers_.add(Phase::wall_forces, run.wall_s);
  timers_.add(Phase::pair_forces, run.pair_s - run.wall_s);
}

KickFlags System::kick_share(bool finish_previous, std::int64_t next_step, std::size_t begin,
                             std::size_t end) {
  const Real dt = settings_.dt;
  const KickParams p{dt, gravity_.at(static_cast<Real>(next_step) * dt), margins_.skin_limit2,
                     settings_.max_velocity * settings_.max_velocity};
  const KickArrays a{ps_.x.data(),           ps_.v.data(),      ps_.omega.data(),
                     ps_.f.data(),           ps_.torque.data(), ps_.inv_mass.data(),
                     ps_.inv_inertia.data(), ps_.mass.data(),   x_at_build_.data()};
  const KickFlags r = kick_drift(finish_previous, begin, end, a, p);
  // Images held here of these owners are moved here, by the thread that has just moved the owners
  // (wasted on a step that rebuilds, which makes new ones: one step in hundreds); the pair loop
  // reads their velocities and spins from the owners.
  comm_->move_images(ps_, begin, end);
  return r;
}

bool System::first_half(bool finish_previous) {
  ScopedTimer timer(timers_, Phase::integrate);
  if (comm_->local_images()) ps_.ensure_indexed();
  KickFlags all;
  parallel_shares(split_, [&](std::size_t begin, std::size_t end, int, int) {
    const KickFlags r = kick_share(finish_previous, step_ + 1, begin, end);
#pragma omp critical(talus_kick_flags)
    all.widen(r);
  });
  {
    const MpiSpan span(*comm_, waits_.flags_s);
    comm_->combine(all);
  }
  if (all.bad) report_instability();
  travel_ = advance_travel(travel_, all, 0, ps_.n_owned());
  return all.moved != 0;
}

void System::second_half() {
  ScopedTimer timer(timers_, Phase::integrate);
  const Real dt = settings_.dt;
  const Real vmax2 = settings_.max_velocity * settings_.max_velocity;
  Vec3* __restrict const v = ps_.v.data();
  Vec3* __restrict const omega = ps_.omega.data();
  const Vec3* __restrict const f = ps_.f.data();
  const Vec3* __restrict const torque = ps_.torque.data();
  const Real* __restrict const inv_mass = ps_.inv_mass.data();
  const Real* __restrict const inv_inertia = ps_.inv_inertia.data();
  const bool bad = parallel_any(ps_.n_owned(), [&](std::size_t i) {
    const Real hm = 0.5 * dt * inv_mass[i];
    const Real hi = 0.5 * dt * inv_inertia[i];
    v[i] = kick(v[i], f[i], hm);
    omega[i] = kick(omega[i], torque[i], hi);
    return unstable(v[i], omega[i], vmax2);
  });
  if (comm_->any(bad)) report_instability();
}

void System::report_instability() const {
  const Real vmax2 = settings_.max_velocity * settings_.max_velocity;
  std::string message;
  ParticleId lowest;
  for (const std::uint32_t i : ps_.by_id()) {  // the lowest id: the same report for any layout
    const bool nan = !is_finite(ps_.x[i]) || !is_finite(ps_.v[i]) || !is_finite(ps_.omega[i]);
    if (nan || !(norm2(ps_.v[i]) <= vmax2)) {
      const Vec3 x = ps_.x[i], v = ps_.v[i], w = ps_.omega[i], f = ps_.f[i];
      lowest = ps_.id[i];
      message = fmt::format(
          "{} at step {} (t = {:.9g} s): particle id {} at x = ({:.6g}, {:.6g}, {:.6g}) m, "
          "v = ({:.6g}, {:.6g}, {:.6g}) m/s, omega = ({:.6g}, {:.6g}, {:.6g}) rad/s, "
          "F = ({:.6g}, {:.6g}, {:.6g}) N, radius {:.6g} m (limit simulation.max_velocity = {} m/s; "
          "a time step too large for the stiffness, or overlapping initial particles, are the usual causes)",
          nan ? "non-finite state" : "runaway velocity", step_, time_, ps_.id[i].value, x.x, x.y, x.z, v.x,
          v.y, v.z, w.x, w.y, w.z, f.x, f.y, f.z, ps_.radius[i], settings_.max_velocity);
      break;
    }
  }
  if (comm_->distributed()) {
    // Every rank stops with the report of the lowest id of all, sent by the rank that holds it.
    IdRows found;
    found.width = 0;
    if (!message.empty()) found.add(lowest, {});
    comm_->gather_by_id(found);
    const bool mine = !message.empty() && found.id.front() == lowest;
    message = comm_->first_message(mine ? message : std::string{});
  }
  if (message.empty())
    throw InstabilityError(fmt::format("unstable state at step {} (no particle found on rescan)", step_));
  throw InstabilityError(message);
}

std::vector<Vec3> System::wall_force() const {
  std::vector<Vec3> total(walls_.size());
  if (!comm_->distributed()) {
    sum_wall_forces(ps_, wall_list_, total);
    return total;
  }
  // Every rank's entries, particle by particle in id order and each particle's in entry order:
  // sum_wall_forces' order over all of them.
  IdRows rows;
  rows.width = 4;
  for (std::size_t i = 0; i < ps_.n_owned(); ++i)
    for (std::uint32_t e = wall_list_.offset[i]; e < wall_list_.offset[i + 1]; ++e) {
      const Vec3& f = wall_list_.force[e];
      rows.add(ps_.id[i], {static_cast<Real>(wall_list_.wall[e]), f.x, f.y, f.z});
    }
  comm_->collect_by_id(rows);  // rank 0 adds them up, and sends the totals
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Real* r = rows.row(k);
    total[static_cast<std::size_t>(r[0])] -= Vec3{r[1], r[2], r[3]};
  }
  std::vector<Real> flat;
  for (const Vec3& f : total) flat.insert(flat.end(), {f.x, f.y, f.z});
  comm_->share_first(flat);
  for (std::size_t w = 0; w < total.size(); ++w) total[w] = {flat[3 * w], flat[3 * w + 1], flat[3 * w + 2]};
  return total;
}

Energy System::kinetic_energy() const {
  // Serial sum in id order: the same value for any thread count, particle order and rank count.
  auto translational = [&](std::size_t i) { return 0.5 * ps_.mass[i] * norm2(ps_.v[i]); };
  auto rotational = [&](std::size_t i) {
    return 0.5 * (0.4 * ps_.mass[i] * ps_.radius[i] * ps_.radius[i]) * norm2(ps_.omega[i]);
  };
  Energy e;
  if (!comm_->distributed()) {
    for (const std::uint32_t i : ps_.by_id()) {
      if (ps_.fixed[i]) continue;
      e.translational += translational(i);
      e.rotational += rotational(i);
    }
    return e;
  }
  IdRows rows;
  rows.width = 2;
  for (std::size_t i = 0; i < ps_.n_owned(); ++i)
    if (!ps_.fixed[i]) rows.add(ps_.id[i], {translational(i), rotational(i)});
  comm_->collect_by_id(rows);  // rank 0 adds them up, and sends the sums
  for (std::size_t k = 0; k < rows.size(); ++k) {
    e.translational += rows.row(k)[0];
    e.rotational += rows.row(k)[1];
  }
  Real sums[2] = {e.translational, e.rotational};
  comm_->share_first(sums);
  return {sums[0], sums[1]};
}

void System::pack_owned(std::vector<std::byte>& out) const {
  out.clear();
  out.reserve(ps_.n_owned() * ParticleStore::packed_size());
  for (std::size_t i = 0; i < ps_.n_owned(); ++i) ps_.pack(i, out);
}

std::vector<std::byte> System::pack_owned() const {
  std::vector<std::byte> mine;
  pack_owned(mine);
  return mine;
}

ParticleStore System::writer_particles(const std::vector<std::byte>& mine) const {
  const std::vector<std::byte> all = comm_->collect_bytes(mine);
  ParticleStore out;
  const std::size_t size = ParticleStore::packed_size();
  for (std::size_t b = 0; b + size <= all.size(); b += size) out.unpack(all.data() + b, false);
  out.permute_owned(out.by_id());
  return out;
}

const ParticleStore& System::writer_particles() const {
  if (!comm_->distributed()) return ps_;
  gathered_ = ParticleStore{};  // (the last one's memory goes before the new one is made)
  gathered_ = writer_particles(pack_owned());
  return gathered_;
}

std::vector<System::RankTraffic> System::traffic_by_rank() const {
  const RankTraffic mine{ps_.n_owned(), comm_->traffic(), comm_->subdomain(), waits_};
  std::vector<std::byte> bytes(sizeof(RankTraffic));
  std::memcpy(bytes.data(), &mine, sizeof(RankTraffic));
  const std::vector<std::byte> all = comm_->gather_bytes(bytes);
  std::vector<RankTraffic> out;
  for (const std::byte* p = all.data(); p + sizeof(RankTraffic) <= all.data() + all.size();)
    out.push_back(take_bytes<RankTraffic>(p));
  return out;
}

std::size_t System::pair_contacts() const { return comm_->sum_all(pair_contacts_); }
std::size_t System::wall_contacts() const { return comm_->sum_all(wall_contacts_count_); }
std::size_t System::n_particles() const { return comm_->sum_all(ps_.n_owned()); }

void System::move_histories(const ExchangeResult& ex, SavedHistories& pairs,
                            std::vector<SavedWallContact>& walls) {
  // The contacts of each particle that left: its row's (it is their lower id) and its walls'.
  std::vector<std::vector<std::byte>> out(ex.departed.size());
  const std::size_t hs = pairs.history_size;
  for (std::size_t s = 0; s < out.size(); ++s)
    for (const ParticleId id : ex.departed[s]) {
      const std::size_t a = id.value;
      const std::uint32_t count = a < pairs.count.size() ? pairs.count[a] : 0;
      put_bytes(out[s], id);
      put_bytes(out[s], count);
      for (std::uint32_t c = 0; c < count; ++c) {
        const std::size_t q = pairs.start[a] + c;
        put_bytes(out[s], pairs.contacts[q].b);
        for (std::size_t h = 0; h < hs; ++h) put_bytes(out[s], pairs.history[q * hs + h]);
      }
      const auto first = std::partition_point(walls.begin(), walls.end(),
                                              [&](const SavedWallContact& w) { return w.id < id; });
      const auto last =
          std::partition_point(first, walls.end(), [&](const SavedWallContact& w) { return w.id == id; });
      put_bytes(out[s], static_cast<std::uint32_t>(last - first));
      for (auto w = first; w != last; ++w) put_bytes(out[s], *w);
    }
  const std::vector<std::vector<std::byte>> in = comm_->route(out);
  bool walls_added = false;
  for (const auto& bytes : in) {
    const std::byte* p = bytes.data();
    const std::byte* end = p + bytes.size();
    while (p < end) {
      const auto id = take_bytes<ParticleId>(p);
      const auto count = take_bytes<std::uint32_t>(p);
      const std::size_t a = id.value;
      if (a >= pairs.start.size()) {
        pairs.start.resize(a + 1, 0);
        pairs.count.resize(a + 1, 0);
      }
      pairs.start[a] = static_cast<std::uint32_t>(pairs.contacts.size());
      pairs.count[a] = count;
      for (std::uint32_t c = 0; c < count; ++c) {
        pairs.contacts.push_back({id, take_bytes<ParticleId>(p), 0});
        for (std::size_t h = 0; h < hs; ++h) pairs.history.push_back(take_bytes<Real>(p));
      }
      const auto n_walls = take_bytes<std::uint32_t>(p);
      for (std::uint32_t w = 0; w < n_walls; ++w) {
        walls.push_back(take_bytes<SavedWallContact>(p));
        walls_added = true;
      }
    }
  }
  if (walls_added)
    std::sort(walls.begin(), walls.end(), [](const SavedWallContact& x, const SavedWallContact& y) {
      return std::tie(x.id, x.wall, x.prim) < std::tie(y.id, y.wall, y.prim);
    });
}

void System::settle_records() {
  // The j-side terms deferred by the pair loop: those on a ghost go to its origin (back to the
  // neighbour that sent it, or to the owned particle it images here), and each owned particle
  // that receives any adds all of its terms in the order of the rows they came from (their
  // particles' keys, order_key_): the order one process adds them in, whatever rank held each
  // row. Only the particles that have a ghost on a neighbour (record_owner_) receive any: the
  // terms are grouped by their slots among those. The buffers only grow, and each term is
  // written in place (a push_back of a term built on the stack cost a third of this pass).
  const std::size_t n = ps_.n_owned();
  const auto& origins = comm_->ghost_origins();
  auto slot_of = [&](std::uint32_t i) {
    const std::uint32_t slot = record_slot_[i];
    if (slot == kNoSlot) throw Error(fmt::format("a force record names particle {}, which has no ghost", i));
    return slot;
  };
  std::size_t deferred = 0;
  for (const PairList::Deferred& d : pairs_.deferred) deferred += d.count;
  std::vector<RecordTerm>& here = records_;
  if (here.size() < deferred) here.resize(deferred);
  std::array<std::vector<RecordTerm>, 2>& away = records_out_;
  for (auto& list : away)
    if (list.size() < deferred) list.resize(deferred);
  std::size_t m_here = 0;
  std::array<std::size_t, 2> m_away{0, 0};
  for (const PairList::Deferred& d : pairs_.deferred) {
    for (std::size_t e = 0; e < d.count; ++e) {
      const std::uint32_t k = d.k[e];
      RecordTerm* t;
      if (k < n) {
        t = &here[m_here++];
        t->k = slot_of(k);
      } else if (const GhostOrigin& o = origins[k - n]; o.slot < 0) {
        t = &here[m_here++];
        t->k = slot_of(o.index);
      } else {
        const auto s = static_cast<std::size_t>(o.slot);
        t = &away[s][m_away[s]++];
        t->k = o.index;
      }
      t->key = order_key_[d.row[e]];
      t->force = d.force[e];
      t->torque = d.torque[e];
    }
  }
  NeighbourBytes out;
  for (std::size_t s = 0; s < 2; ++s) {
    out[s].resize(m_away[s] * sizeof(RecordTerm));
    std::memcpy(out[s].data(), away[s].data(), out[s].size());
  }
  const NeighbourBytes in = comm_->swap(out);
  const std::size_t received = (in[0].size() + in[1].size()) / sizeof(RecordTerm);
  if (here.size() < m_here + received) here.resize(m_here + received);
  for (std::size_t s = 0; s < 2; ++s) {
    const auto& sent = comm_->sent_to(static_cast<int>(s));
    for (const std::byte* p = in[s].data(); p + sizeof(RecordTerm) <= in[s].data() + in[s].size();) {
      RecordTerm& t = here[m_here++];
      t = take_bytes<RecordTerm>(p);
      if (t.k >= sent.size())
        throw Error(fmt::format("a force record names ghost entry {} of {} sent", t.k, sent.size()));
      t.k = slot_of(sent[t.k]);
    }
  }
  add_records(m_here);
}

void System::add_records(std::size_t count) {
  // Each particle's terms in key order: grouped by slot (a counting sort, which keeps their
  // order), then each group by key. A group is a few sorted runs (this rank's rows, then each
  // neighbour's, every one in increasing key), so an insertion sort is all it needs.
  const std::size_t m = record_owner_.size();
  std::vector<std::uint32_t>& start = record_start_;
  start.assign(m + 1, 0);
  const std::span<const RecordTerm> terms(records_.data(), count);
  for (const RecordTerm& t : terms) ++start[t.k + 1];
  for (std::size_t k = 0; k < m; ++k) start[k + 1] += start[k];
  std::vector<RecordTerm>& grouped = grouped_records_;
  if (grouped.size() < count) grouped.resize(count);
  for (const RecordTerm& t : terms) grouped[start[t.k]++] = t;  // start[k] ends as group k's end
  std::uint32_t first_of_group = 0;
  for (std::size_t k = 0; k < m; ++k) {
    RecordTerm* const first = grouped.data() + first_of_group;
    RecordTerm* const last = grouped.data() + start[k];
    first_of_group = start[k];
    for (RecordTerm* a = first + 1; a < last; ++a)
      for (RecordTerm* b = a; b > first && b->key < (b - 1)->key; --b) std::swap(*b, *(b - 1));
    const std::uint32_t i = record_owner_[k];
    for (const RecordTerm* t = first; t < last; ++t) {
      ps_.f[i] += t->force;
      ps_.torque[i] += t->torque;
    }
  }
}

}  // namespace talus
