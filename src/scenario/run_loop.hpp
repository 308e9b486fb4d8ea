#pragma once
/// The one run loop of every scenario: it advances a System through a list of stages, stopping
/// only at the steps where something is due (a time-series sample, a VTK snapshot, a one-off
/// event, a progress line, a checkpoint), so that System::advance fuses the half-kicks between
/// them. A plain run is one stage (after its warm-up); the flume is its stages fill, settle,
/// tilt, flow and after_impact (scenario/flume_run.cpp). What a sample or a checkpoint holds is
/// the scenario's (StageHooks); when they happen, and what a failure or a stop writes, is here.
///
/// On an instability the loop writes last_good_state.csv (the particles at the last sample) and
/// failure.json (the error, the stage, the step and time, the time of the last good state), then
/// rethrows. On SIGINT/SIGTERM it writes a checkpoint and throws StoppedError saying how to go on.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/particle_store.hpp"
#include "engine/system.hpp"
#include "scenario/checkpoint.hpp"
#include "scenario/progress.hpp"
#include "scenario/snapshots.hpp"

namespace talus {

/// What a scenario does when the loop stops at a step.
class StageHooks {
 public:
  virtual ~StageHooks() = default;
  /// One row of the time series.
  virtual void sample(System& sys) = 0;
  /// The checkpoint of the whole run (the System and the scenario's state).
  virtual void checkpoint(const System& sys) = 0;
  /// The run's clock and step count where they differ from the System's (the flume's flow
  /// system starts at zero after the fill's).
  virtual double run_time(const System& sys) const { return sys.time(); }
  virtual std::int64_t run_step(const System& sys) const { return sys.step_count(); }
};

struct Stage {
  std::string name;                 // in the progress line and failure.json ("" for none)
  std::int64_t last = 0;            // the step it ends at
  std::function<bool()> done = {};  // after each sample: true ends the stage there
  bool sample_at_end = true;        // a sample at `last` also off the sampling period
  bool snapshot_at_end = false;     // likewise a VTK snapshot
};

/// A one-off output at a given step (a picture, a dead-zone profile); `done` travels in the
/// checkpoint.
struct StepEvent {
  std::int64_t step = 0;
  std::string name;  // for the warning when the run ends before it
  std::function<void(const System&)> fire;
  bool done = false;
};

/// Where and how often: shared by the loops of one run (the flume builds two systems).
struct RunClocks {
  std::filesystem::path out_dir;
  ProgressLine progress;
  CheckpointClock checkpoints;
};

class RunLoop {
 public:
  /// Samples every `sample_interval` s of simulated time, snapshots every `vtk_interval` s into
  /// `snapshots` (0: none). The last good state starts as `sys`'s particles now.
  RunLoop(System& sys, StageHooks& hooks, RunClocks& clocks, double sample_interval, double vtk_interval,
          SnapshotSeries& snapshots);

  /// Runs `stage` from the System's step: returns the step it ended at (`stage.last`, or the
  /// sample where `stage.done` held). Throws StoppedError after the checkpoint when asked to
  /// stop, rethrows InstabilityError after the failure files.
  std::int64_t run(const Stage& stage);
  /// Writes a sample now (a stage's first row) and keeps its state as the last good one.
  void sample();

  std::vector<StepEvent>& events() { return events_; }
  static constexpr std::int64_t kProgressEvery = 256;

 private:
  std::int64_t next_stop(std::int64_t s, std::int64_t last) const;
  /// The run's steps before this System's first (StageHooks::run_step): VTK snapshots fall on
  /// the run's clock, every vtk_interval of it, also after the flume's flow system takes over
  /// from the fill's at a settle time off that grid.
  std::int64_t vtk_offset() const;
  void outputs_at(std::int64_t step, const Stage& stage, bool sampled);
  void write_failure(const std::string& error) const;

  System& sys_;
  StageHooks& hooks_;
  RunClocks& clocks_;
  std::int64_t sample_every_, vtk_every_;
  SnapshotSeries& snapshots_;
  std::vector<StepEvent> events_;
  std::string stage_;
  std::vector<std::byte> last_good_;  // this rank's owned particles at the last sample, packed
  double last_good_time_;
};

/// The step count nearest to `interval` / dt, at least 1.
std::int64_t steps_for(double interval, double dt);

}  // namespace talus
