#pragma once
/// VTK snapshots of a run: vtk/particles_NNNNNN.vtp and vtk/walls_NNNNNN.vtp, listed with their
/// times in particles.pvd and walls.pvd (ParaView opens the .pvd as a time series). The one
/// writer of snapshots for every scenario; its state travels in the checkpoint so that a resumed
/// run numbers and lists its snapshots on from where the stopped one was.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/system.hpp"
#include "io/vtk.hpp"

namespace talus {

/// The walls active now as polygons for VTK.
std::vector<io::WallPolygon> wall_polygons(const System& sys);

class SnapshotSeries {
 public:
  using Entries = std::vector<std::pair<double, std::string>>;
  /// What a checkpoint keeps: the next snapshot's number and the entries of both series.
  struct State {
    std::int64_t count = 0;
    Entries particles, walls;
    NLOHMANN_DEFINE_TYPE_INTRUSIVE(State, count, particles, walls)
  };

  /// Nothing is written until the first snapshot (then vtk/ and the .pvd files are created).
  SnapshotSeries(std::filesystem::path out_dir, State state);
  /// Writes snapshot number state().count of `sys`, listed at `time` (s, the run's clock).
  void write(const System& sys, double time);
  State state() const;

 private:
  std::filesystem::path out_dir_;
  std::int64_t count_ = 0;
  std::unique_ptr<io::PvdSeries> particles_, walls_;
};

}  // namespace talus
