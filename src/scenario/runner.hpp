#pragma once
/// Runs a configured simulation to its end, writing the standard outputs into one folder:
/// config.resolved.toml, timeseries.csv (while running), vtk/ snapshots with particles.pvd and
/// walls.pvd, final_state.csv, summary.json; on an instability also failure.json and
/// last_good_state.csv.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "io/config.hpp"

namespace talus {

struct RunOptions {
  std::filesystem::path out_dir = "out";
  int threads = 0;        // 0: OpenMP's default
  bool progress = true;   // progress line on stderr
  bool resume = false;    // continue the stopped run in out_dir from its checkpoint
  double checkpoint_every_s = 600;  // wall-clock seconds between checkpoints (0: only on a stop)
};

/// Returns the summary (also written to summary.json). Throws ConfigError before any step on bad
/// input; rethrows InstabilityError after writing the failure files; throws StoppedError after a
/// SIGINT/SIGTERM, once the checkpoint is written (resume with opt.resume on the same out_dir).
/// Also keeps <out>/progress.json (time, end time, steps/s, ETA) for whoever watches the run.
nlohmann::json run_simulation(const config::RunConfig& cfg, const RunOptions& opt);

/// Sets the OpenMP thread count (0 leaves the default) and returns the count in effect.
int apply_threads(int threads);

}  // namespace talus
