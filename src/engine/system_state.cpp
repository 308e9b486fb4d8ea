// System::save_state / resume: the checkpoint of the dynamic state (docs/ARCHITECTURE.md).
#include <fmt/format.h>

#include "engine/system.hpp"

namespace talus {

// The file's magic and format version are BinaryWriter's (core/binary_io.cpp): one per file.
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
  w.value(static_cast<std::uint64_t>(n_builds_));
  w.value(static_cast<std::uint64_t>(pair_contacts_));
  w.value(static_cast<std::uint64_t>(wall_contacts_count_));
  w.value(static_cast<std::uint64_t>(removed_count_));
  w.value(removed_mass_);
  w.value(static_cast<std::uint8_t>(rebuild_requested_));
  w.section("particles");
  ps_.save(w);
  w.section("pair list");
  pairs_.save(w);
  w.section("wall contacts");
  wall_list_.save(w);
  w.section("build positions");
  w.vector(x_at_build_);
  w.value(margins_.drift);
  w.value(margins_.skin_limit2);
  w.value(margins_.recheck);
}

void System::resume(BinaryReader& r) {
  // A checkpoint holds one process's ghosts and lists; a rank's need its own (not yet written).
  if (comm_->distributed())
    throw Error("resuming a checkpoint under mpirun is not available yet (resume it without mpirun)");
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
  n_builds_ = r.value<std::uint64_t>();
  pair_contacts_ = r.value<std::uint64_t>();
  wall_contacts_count_ = r.value<std::uint64_t>();
  removed_count_ = r.value<std::uint64_t>();
  removed_mass_ = r.value<Real>();
  const bool rebuild_requested = r.value<std::uint8_t>() != 0;
  if (!(time_ >= 0) || step_ < 0 || !(removed_mass_ >= 0)) r.fail("a negative or undefined clock or counter");
  r.section("particles");
  ps_ = ParticleStore{};
  ps_.load(r, table_.n_materials());
  // The models (and so the pair list's history slot) and the cutoff follow from the
  // configuration and the particles, as in setup().
  choose_models();
  r.section("pair list");
  pairs_.load(r, ps_.n_owned(), ps_.size());
  r.section("wall contacts");
  wall_list_.load(r, ps_.n_owned(), walls_);
  r.section("build positions");
  r.vector(x_at_build_);
  if (x_at_build_.size() != ps_.n_owned()) r.fail("build positions do not match the particles");
  TravelMargins m;
  m.drift = r.value<Real>();
  m.skin_limit2 = r.value<Real>();
  m.recheck = r.value<Real>();
  if (!(m.drift >= 0 && m.drift < settings_.skin && m.skin_limit2 >= 0 &&
        m.skin_limit2 <= 0.25 * settings_.skin * settings_.skin && m.recheck >= 0 &&
        m.recheck < settings_.skin))
    r.fail("travel margins outside [0, skin]");
  set_travel_margins(m);  // the loaded list checks every pair first (PairList::load)
  update_split();
  rebuild_requested_ = rebuild_requested;
}

}  // namespace talus
