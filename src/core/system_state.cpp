// System::save_state / resume: the checkpoint of the dynamic state (docs/ARCHITECTURE.md).
#include <fmt/format.h>

#include "core/system.hpp"

namespace talus {

namespace {
constexpr std::uint64_t kMagic = 0x31544B4353554C54ull;  // "TLUSCKT1"
// 2: no stored wall totals (System::wall_force sums the entries); 3: no owner-to-image lists (the
// images of an owner are a run of ghosts); 4: the build's positions in single precision
constexpr std::uint32_t kVersion = 4;
}  // namespace

void System::save_state(BinaryWriter& w) const {
  w.value(kMagic);
  w.value(kVersion);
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
  w.value(static_cast<std::uint64_t>(n_builds_));
  w.value(static_cast<std::uint64_t>(pair_contacts_));
  w.value(static_cast<std::uint64_t>(wall_contacts_count_));
  w.value(static_cast<std::uint64_t>(removed_count_));
  w.value(removed_mass_);
  w.value(static_cast<std::uint8_t>(rebuild_requested_));
  ps_.save(w);
  pairs_.save(w);
  wall_list_.save(w);
  w.vector(x_at_build_);
}

void System::resume(BinaryReader& r) {
  if (r.value<std::uint64_t>() != kMagic) r.fail("not a talus checkpoint");
  if (const auto v = r.value<std::uint32_t>(); v != kVersion)
    r.fail(fmt::format("format version {} (this build reads version {})", v, kVersion));
  if (r.value<std::uint32_t>() != sizeof(Real)) r.fail("written with another floating-point type");
  const Real dt = r.value<Real>(), skin = r.value<Real>();
  if (dt != settings_.dt || skin != settings_.skin)
    r.fail(fmt::format("time step {} s and skin {} m differ from the configuration's {} s and {} m", dt,
                       skin, settings_.dt, settings_.skin));
  const auto n_walls = r.value<std::uint64_t>();
  if (n_walls != walls_.size())
    r.fail(fmt::format("{} walls, the configuration has {}", n_walls, walls_.size()));
  for (Wall& wall : walls_) {
    const std::string name = r.string();
    if (name != wall.name()) r.fail(fmt::format("wall '{}' where the configuration has '{}'", name, wall.name()));
    const Real add = r.value<Real>(), remove = r.value<Real>();
    wall.set_lifetime(add, remove);
  }
  const Vec3 g0 = r.value<Vec3>();
  std::vector<GravityChange> changes;
  r.vector(changes);
  gravity_ = GravitySchedule(g0, std::move(changes));
  time_ = r.value<Real>();
  step_ = r.value<std::int64_t>();
  n_builds_ = r.value<std::uint64_t>();
  pair_contacts_ = r.value<std::uint64_t>();
  wall_contacts_count_ = r.value<std::uint64_t>();
  removed_count_ = r.value<std::uint64_t>();
  removed_mass_ = r.value<Real>();
  const bool rebuild_requested = r.value<std::uint8_t>() != 0;
  ps_ = ParticleStore{};
  ps_.load(r);
  pairs_.load(r);
  wall_list_.load(r);
  r.vector(x_at_build_);
  if (x_at_build_.size() != ps_.n_owned() || pairs_.n_rows() != ps_.n_owned())
    r.fail("neighbour lists do not match the particles");
  // The models and the cutoff follow from the configuration and the particles, as in setup().
  choose_models();
  set_travel_margins();  // the loaded list checks every pair first (PairList::load)
  update_split();
  rebuild_requested_ = rebuild_requested;
}

}  // namespace talus
