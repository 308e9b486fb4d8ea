#include "scenario/snapshots.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "io/atomic_file.hpp"

namespace talus {

namespace fs = std::filesystem;

std::vector<io::WallPolygon> wall_polygons(const System& sys) {
  std::vector<io::WallPolygon> polys;
  const Vec3 ext = sys.box().hi - sys.box().lo;
  const Real extent = std::max({ext.x, ext.y, ext.z});
  for (const Wall& w : sys.walls()) {
    if (!w.active_at(sys.time())) continue;
    for (auto& p : w.outline(extent)) polys.push_back({w.name(), std::move(p)});
  }
  return polys;
}

SnapshotSeries::SnapshotSeries(fs::path out_dir, State state)
    : out_dir_(std::move(out_dir)), count_(state.count) {
  // A resumed series rewrites its .pvd files with the entries it had (they may hold entries the
  // stopped run wrote after its checkpoint).
  if (count_ > 0) {
    particles_ = std::make_unique<io::PvdSeries>(out_dir_ / "particles.pvd", std::move(state.particles));
    walls_ = std::make_unique<io::PvdSeries>(out_dir_ / "walls.pvd", std::move(state.walls));
  }
}

SnapshotSeries::State SnapshotSeries::state() const {
  if (!particles_) return {count_, {}, {}};
  return {count_, particles_->entries(), walls_->entries()};
}

void SnapshotSeries::write(const System& sys, double time) {
  if (!particles_) {
    if (io::writes_files()) fs::create_directories(out_dir_ / "vtk");
    particles_ = std::make_unique<io::PvdSeries>(out_dir_ / "particles.pvd");
    walls_ = std::make_unique<io::PvdSeries>(out_dir_ / "walls.pvd");
  }
  const std::string pname = fmt::format("vtk/particles_{:06d}.vtp", count_);
  const std::string wname = fmt::format("vtk/walls_{:06d}.vtp", count_);
  io::write_particles_vtp(out_dir_ / pname, sys.writer_particles());
  io::write_walls_vtp(out_dir_ / wname, wall_polygons(sys));
  particles_->add(time, pname);
  walls_->add(time, wname);
  ++count_;
}

}  // namespace talus
