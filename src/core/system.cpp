#include "core/system.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "contact/pair_forces.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/parallel.hpp"

namespace talus {

namespace {

// The force loops are compiled once per (normal, rolling) choice, so every particle material
// pair must share one choice, and every particle-wall pair another.
void uniform_models(const ContactTable& table, const ParticleStore& ps, const std::vector<Wall>& walls,
                    NormalKind& pp_n, RollingKind& pp_r, NormalKind& pw_n, RollingKind& pw_r) {
  std::vector<std::uint8_t> used(table.n_materials(), 0);
  for (std::size_t i = 0; i < ps.n_owned(); ++i) used[ps.material[i]] = 1;
  bool first_pp = true, first_pw = true;
  for (std::size_t a = 0; a < used.size(); ++a) {
    if (!used[a]) continue;
    const auto ma = static_cast<MaterialIndex>(a);
    for (std::size_t b = 0; b < used.size(); ++b) {
      if (!used[b]) continue;
      const auto mb = static_cast<MaterialIndex>(b);
      if (!table.has(ma, mb))
        throw ConfigError(fmt::format("no [[contact]] for materials '{}' and '{}' (both are used by particles)",
                                      table.name_of(ma), table.name_of(mb)));
      const ContactParams& p = table(ma, mb);
      if (first_pp) {
        pp_n = p.normal;
        pp_r = p.rolling;
        first_pp = false;
      } else if (p.normal != pp_n || p.rolling != pp_r) {
        throw ConfigError(fmt::format(
            "[contact.{}-{}] normal/rolling model differs from another particle-particle pair "
            "(expected one normal and one rolling model for all particle-particle contacts)",
            table.name_of(ma), table.name_of(mb)));
      }
    }
    for (const Wall& w : walls) {
      if (!table.has(ma, w.material()))
        throw ConfigError(fmt::format("no [[contact]] for particle material '{}' and wall '{}' material '{}'",
                                      table.name_of(ma), w.name(), table.name_of(w.material())));
      const ContactParams& p = table(ma, w.material());
      if (first_pw) {
        pw_n = p.normal;
        pw_r = p.rolling;
        first_pw = false;
      } else if (p.normal != pw_n || p.rolling != pw_r) {
        throw ConfigError(fmt::format(
            "[contact.{}-{}] normal/rolling model differs from another particle-wall pair "
            "(expected one normal and one rolling model for all particle-wall contacts)",
            table.name_of(ma), table.name_of(w.material())));
      }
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

void System::setup() {
  uniform_models(table_, ps_, walls_, pp_normal_, pp_rolling_, pw_normal_, pw_rolling_);
  cutoff_ = 2 * max_radius() + settings_.skin;
  for (int a = 0; a < 3; ++a)
    if (box_.periodic[a] && box_.length(a) < 2 * cutoff_)
      throw ConfigError(fmt::format(
          "[domain] periodic length along {} is {} m (expected >= 2 * (2 * largest radius + skin) = {} m)",
          "xyz"[a], box_.length(a), 2 * cutoff_));
  rebuild_requested_ = true;
  rebuild();
  compute_forces();
}

void System::rebuild() {
  ScopedTimer timer(timers_, Phase::neighbor);
  const auto saved_pairs = pairs_.save_history(ps_);
  const auto saved_walls = wall_list_.save_history(ps_);
  ps_.clear_ghosts();
  const ExchangeResult ex = comm_->exchange(ps_, box_);
  removed_count_ += ex.removed;
  removed_mass_ += ex.removed_mass;
  if (settings_.sort_every > 0 && n_builds_ % static_cast<std::size_t>(settings_.sort_every) == 0) {
    // Cell order: particles near in space are near in memory.
    grid_.build(std::span<const Vec3>(ps_.x.data(), ps_.n_owned()), cutoff_);
    std::vector<std::uint32_t> perm(ps_.n_owned());
    std::vector<std::uint32_t> fill(perm.size());
    const auto cells = grid_.point_cells();
    std::vector<std::uint32_t> order(perm.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::uint32_t>(i);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return cells[a] < cells[b]; });
    ps_.permute_owned(order);
  }
  comm_->build_ghosts(ps_, box_, cutoff_);
  grid_.build(ps_.x, cutoff_);
  pairs_.build(ps_, grid_, settings_.skin);
  pairs_.restore_history(ps_, saved_pairs);
  wall_list_.build(ps_, walls_, time_, settings_.skin);
  wall_list_.restore_history(ps_, saved_walls);
  x_at_build_.assign(ps_.x.begin(), ps_.x.begin() + static_cast<std::ptrdiff_t>(ps_.n_owned()));
  ++n_builds_;
  rebuild_requested_ = false;
}

bool System::moved_past_half_skin() const {
  const Real limit2 = 0.25 * settings_.skin * settings_.skin;
  const std::size_t n = ps_.n_owned();
  bool moved = false;
#pragma omp parallel for schedule(static) reduction(|| : moved) if(threaded(n))
  for (std::size_t i = 0; i < n; ++i)
    if (norm2(ps_.x[i] - x_at_build_[i]) > limit2) moved = true;
  return moved;
}

bool System::walls_changed(Real t_old, Real t_new) const {
  for (const Wall& w : walls_)
    if (w.active_at(t_old) != w.active_at(t_new)) return true;
  return false;
}

void System::compute_forces() {
  const std::size_t n = ps_.n_owned(), total = ps_.size();
  const Vec3 g = gravity_.at(time_);
  {
    ScopedTimer timer(timers_, Phase::integrate);
#pragma omp parallel for schedule(static) if(threaded(total))
    for (std::size_t i = 0; i < total; ++i) {
      ps_.f[i] = (i < n && !ps_.fixed[i]) ? g * ps_.mass[i] : Vec3{};
      ps_.torque[i] = Vec3{};
    }
  }
  {
    ScopedTimer timer(timers_, Phase::pair_forces);
    pair_contacts_ = compute_pair_forces(ps_, pairs_, table_, pp_normal_, pp_rolling_, settings_.dt);
    comm_->reverse_forces(ps_);
  }
  {
    ScopedTimer timer(timers_, Phase::wall_forces);
    wall_contacts_count_ = compute_wall_forces(ps_, wall_list_, walls_, table_, pw_normal_, pw_rolling_,
                                               settings_.dt, wall_force_);
  }
}

void System::step() {
  const Real dt = settings_.dt;
  const std::size_t n = ps_.n_owned();
  {
    ScopedTimer timer(timers_, Phase::integrate);
#pragma omp parallel for schedule(static) if(threaded(n))
    for (std::size_t i = 0; i < n; ++i) {
      const Real hm = 0.5 * dt * ps_.inv_mass[i];
      const Real hi = 0.5 * dt * ps_.inv_inertia[i];
      ps_.v[i] += ps_.f[i] * hm;
      ps_.x[i] += ps_.v[i] * dt;
      ps_.omega[i] += ps_.torque[i] * hi;
    }
  }
  const Real t_old = time_;
  ++step_;
  time_ = static_cast<Real>(step_) * dt;  // no drift from repeated addition
  if (walls_changed(t_old, time_)) rebuild_requested_ = true;
  bool rebuild_now = rebuild_requested_;
  if (!rebuild_now) {
    ScopedTimer timer(timers_, Phase::neighbor);
    rebuild_now = moved_past_half_skin();
  }
  if (rebuild_now) {
    rebuild();
  } else {
    ScopedTimer timer(timers_, Phase::neighbor);
    comm_->update_ghosts(ps_);
  }
  compute_forces();
  {
    ScopedTimer timer(timers_, Phase::integrate);
    const std::size_t m = ps_.n_owned();
#pragma omp parallel for schedule(static) if(threaded(m))
    for (std::size_t i = 0; i < m; ++i) {
      ps_.v[i] += ps_.f[i] * (0.5 * dt * ps_.inv_mass[i]);
      ps_.omega[i] += ps_.torque[i] * (0.5 * dt * ps_.inv_inertia[i]);
    }
    check_state();
  }
}

void System::check_state() const {
  const std::size_t n = ps_.n_owned();
  const Real vmax2 = settings_.max_velocity * settings_.max_velocity;
  bool bad = false;
#pragma omp parallel for schedule(static) reduction(|| : bad) if(threaded(n))
  for (std::size_t i = 0; i < n; ++i)
    if (!(norm2(ps_.v[i]) <= vmax2) || !is_finite(ps_.x[i]) || !is_finite(ps_.omega[i])) bad = true;
  if (!bad) return;
  for (std::size_t i = 0; i < n; ++i) {
    const bool nan = !is_finite(ps_.x[i]) || !is_finite(ps_.v[i]) || !is_finite(ps_.omega[i]);
    if (nan || !(norm2(ps_.v[i]) <= vmax2)) {
      const Vec3 x = ps_.x[i], v = ps_.v[i], w = ps_.omega[i], f = ps_.f[i];
      throw InstabilityError(fmt::format(
          "{} at step {} (t = {:.9g} s): particle id {} at x = ({:.6g}, {:.6g}, {:.6g}) m, "
          "v = ({:.6g}, {:.6g}, {:.6g}) m/s, omega = ({:.6g}, {:.6g}, {:.6g}) rad/s, "
          "F = ({:.6g}, {:.6g}, {:.6g}) N, radius {:.6g} m (limit simulation.max_velocity = {} m/s; "
          "a time step too large for the stiffness, or overlapping initial particles, are the usual causes)",
          nan ? "non-finite state" : "runaway velocity", step_, time_, ps_.id[i].value, x.x, x.y, x.z,
          v.x, v.y, v.z, w.x, w.y, w.z, f.x, f.y, f.z, ps_.radius[i], settings_.max_velocity));
    }
  }
}

Energy System::kinetic_energy() const {
  // Serial sum in index order: the same value for any thread count.
  Energy e;
  for (std::size_t i = 0; i < ps_.n_owned(); ++i) {
    if (ps_.fixed[i]) continue;
    e.translational += 0.5 * ps_.mass[i] * norm2(ps_.v[i]);
    e.rotational += 0.5 * (0.4 * ps_.mass[i] * ps_.radius[i] * ps_.radius[i]) * norm2(ps_.omega[i]);
  }
  return e;
}

}  // namespace talus
