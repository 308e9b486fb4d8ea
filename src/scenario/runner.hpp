#pragma once
/// Runs a configured simulation to its end, writing the standard outputs into one folder:
/// config.resolved.toml, timeseries.csv (while running), vtk/ snapshots with particles.pvd and
/// walls.pvd, final_state.csv, summary.json; on an instability also failure.json and
/// last_good_state.csv.
#include <array>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "core/timers.hpp"
#include "engine/system.hpp"
#include "io/config.hpp"
#include "scenario/build.hpp"
#include "scenario/run_state.hpp"

namespace talus {

struct RunOptions {
  std::filesystem::path out_dir = "out";
  int threads = 0;       // 0: OpenMP's default
  bool progress = true;  // progress line on stderr
  bool resume = false;   // continue the stopped run in out_dir from its checkpoint
  // A fresh run whose out_dir already holds a run (claim_out_dir): true deletes that run's results
  // first, false refuses (InputError). `talus run` passes its --force; library callers replace.
  bool replace = true;
  double checkpoint_every_s = 600;  // wall-clock seconds between checkpoints (0: only on a stop)
};

/// Returns the summary (also written to summary.json). A configuration with [flume] runs the
/// flume's stages (run_flume). Throws ConfigError on bad input before out_dir is created or
/// written, then claims out_dir (claim_out_dir) for a fresh run; rethrows
/// InstabilityError after writing the failure files; throws StoppedError after a SIGINT/SIGTERM,
/// once the checkpoint is written (resume with opt.resume on the same out_dir). Also keeps
/// <out>/progress.json (time, end time, steps/s, ETA) for whoever watches the run.
nlohmann::json run_simulation(const config::RunConfig& cfg, const RunOptions& opt);

/// The files whose presence says that a folder holds a run (finished, stopped or killed).
inline constexpr std::array<const char*, 8> kRunMarkers{
    "checkpoint.bin", "summary.json",    "config.resolved.toml", "timeseries.csv",
    "progress.json",  "final_state.csv", "failure.json",         "last_good_state.csv"};

/// Makes `dir` ready for a fresh run. An absent folder, or one with none of kRunMarkers, is fine.
/// Otherwise, without `replace`, throws InputError naming what the folder holds and how to go on
/// (`talus run --resume DIR` where a checkpoint exists, --force to start over); with `replace`,
/// deletes the earlier run's results (the marker files, particles.pvd, walls.pvd, vtk/*.vtp) so
/// that nothing of it is taken for the new run's. Also removes temporaries that a killed process
/// left (write_file_atomic's "<file>.tmp.<pid>"). Writes nothing else.
void claim_out_dir(const std::filesystem::path& dir, bool replace);
/// Removes the write_file_atomic temporaries ("<name>.tmp.<pid>", not this process's) that killed
/// processes left in `dir`, `dir`/vtk and `dir`/pictures.
void remove_stale_temporaries(const std::filesystem::path& dir);

/// What summary.json records beside the system's own state.
struct RunFacts {
  std::string status;  // "completed", "failed" or "stopped"
  double wall_s = 0;   // s, set-up to end, this segment (this process)
  double timed_s = 0;  // s, the timed phase, this segment
  int threads = 0;
  std::int64_t timed_steps = 0;  // this segment
  Real mass_in = 0;              // kg at the start
  SegmentTotals earlier;         // the segments before this one (none for a fresh run)
};

/// The summary keys every run writes (status, steps, timing, energies, mass, timers, derived).
/// wall_time_s, timed_phase_s, timed_steps, particle_steps_per_s and timers_s cover all the
/// segments of the run (facts.earlier plus this one); segment_* and segments say what this
/// process did and how many processes the run took.
nlohmann::json run_summary(const System& sys, const DerivedQuantities& d, const RunFacts& facts);
/// The derived quantities (particles, contact times, time step) as JSON.
nlohmann::json derived_json(const DerivedQuantities& d);

/// Sets the OpenMP thread count (0 leaves the default) and returns the count in effect.
int apply_threads(int threads);

}  // namespace talus
