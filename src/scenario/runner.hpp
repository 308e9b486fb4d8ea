#pragma once
/// Runs a configured simulation to its end, writing the standard outputs into one folder:
/// config.resolved.toml, timeseries.csv (while running), vtk/ snapshots with particles.pvd and
/// walls.pvd, final_state.csv, summary.json; on an instability also failure.json and
/// last_good_state.csv.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "core/system.hpp"
#include "io/config.hpp"
#include "io/vtk.hpp"
#include "scenario/build.hpp"

namespace talus {

struct RunOptions {
  std::filesystem::path out_dir = "out";
  int threads = 0;        // 0: OpenMP's default
  bool progress = true;   // progress line on stderr
  bool resume = false;    // continue the stopped run in out_dir from its checkpoint
  double checkpoint_every_s = 600;  // wall-clock seconds between checkpoints (0: only on a stop)
};

/// Returns the summary (also written to summary.json). A configuration with [flume] runs the
/// flume's stages (run_flume). Throws ConfigError before any step on bad input; rethrows
/// InstabilityError after writing the failure files; throws StoppedError after a SIGINT/SIGTERM,
/// once the checkpoint is written (resume with opt.resume on the same out_dir). Also keeps
/// <out>/progress.json (time, end time, steps/s, ETA) for whoever watches the run.
nlohmann::json run_simulation(const config::RunConfig& cfg, const RunOptions& opt);

/// What summary.json records beside the system's own state.
struct RunFacts {
  std::string status;         // "completed" or "failed"
  double wall_s = 0;          // s, set-up to end
  double timed_s = 0;         // s, the timed phase
  int threads = 0;
  std::int64_t timed_steps = 0;
  Real mass_in = 0;           // kg at the start
};

/// The summary keys every run writes (status, steps, timing, energies, mass, timers, derived).
nlohmann::json run_summary(const System& sys, const DerivedQuantities& d, const RunFacts& facts);
/// The derived quantities (particles, contact times, time step) as JSON.
nlohmann::json derived_json(const DerivedQuantities& d);
/// The walls active now as polygons for VTK.
std::vector<io::WallPolygon> wall_polygons(const System& sys);

/// Sets the OpenMP thread count (0 leaves the default) and returns the count in effect.
int apply_threads(int threads);

}  // namespace talus
