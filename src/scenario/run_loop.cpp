#include "scenario/run_loop.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/particle_csv.hpp"

namespace talus {

std::int64_t steps_for(double interval, double dt) {
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(interval / dt)));
}

RunLoop::RunLoop(System& sys, StageHooks& hooks, RunClocks& clocks, double sample_interval,
                 double vtk_interval, SnapshotSeries& snapshots)
    : sys_(sys),
      hooks_(hooks),
      clocks_(clocks),
      sample_every_(steps_for(sample_interval, sys.dt())),
      vtk_every_(vtk_interval > 0 ? steps_for(vtk_interval, sys.dt()) : 0),
      snapshots_(snapshots),
      last_good_(sys.pack_owned()),
      last_good_time_(hooks.run_time(sys)) {}

void RunLoop::sample() {
  ScopedTimer timer(sys_.timers(), Phase::output);
  hooks_.sample(sys_);
  sys_.pack_owned(last_good_);
  last_good_time_ = hooks_.run_time(sys_);
}

std::int64_t RunLoop::vtk_offset() const { return hooks_.run_step(sys_) - sys_.step_count(); }

std::int64_t RunLoop::next_stop(std::int64_t s, std::int64_t last) const {
  std::int64_t next = last;
  for (const std::int64_t period : {sample_every_, kProgressEvery})
    next = std::min(next, (s / period + 1) * period);
  if (vtk_every_ > 0) {
    const std::int64_t off = vtk_offset();
    next = std::min(next, ((s + off) / vtk_every_ + 1) * vtk_every_ - off);
  }
  for (const StepEvent& e : events_)
    if (e.step > s) next = std::min(next, e.step);
  return next;
}

void RunLoop::outputs_at(std::int64_t step, const Stage& stage, bool sampled) {
  if (vtk_every_ &&
      ((step + vtk_offset()) % vtk_every_ == 0 || (stage.snapshot_at_end && step == stage.last))) {
    ScopedTimer timer(sys_.timers(), Phase::output);
    snapshots_.write(sys_, hooks_.run_time(sys_));
  }
  for (StepEvent& e : events_)
    if (e.step == step) {
      e.fire(sys_);
      e.done = true;
    }
  if (sampled) sample();
  if (step % kProgressEvery == 0)
    clocks_.progress.update(stage.name.empty() ? "" : fmt::format("[{}]", stage.name), hooks_.run_time(sys_),
                            step, stage.last, stage.last - step,
                            // over ranks: the busiest rank's work over the mean, and the cut moves
                            sys_.comm().size() > 1 ? fmt::format("  balance {:.2f} ({} moves)",
                                                                 sys_.load_imbalance(), sys_.rebalances())
                                                   : std::string());
}

std::int64_t RunLoop::run(const Stage& stage) {
  stage_ = stage.name;
  clocks_.progress.restart(sys_.step_count());
  try {
    while (sys_.step_count() < stage.last) {
      const std::int64_t next = next_stop(sys_.step_count(), stage.last);
      sys_.advance(next - sys_.step_count());
      const bool sampled = next % sample_every_ == 0 || (stage.sample_at_end && next == stage.last);
      outputs_at(next, stage, sampled);
      if (sampled && stage.done && stage.done()) break;
      // Only where the stage goes on: a resumed stage re-enters here and re-evaluates nothing
      // that ended it.
      // (every rank stops at the same step: any rank's signal stops all)
      if (next < stage.last && sys_.comm().any(StopRequest::requested())) {
        hooks_.checkpoint(sys_);
        throw StoppedError(stopped_message(hooks_.run_step(sys_), hooks_.run_time(sys_), clocks_.out_dir));
      }
      // (the wall clock is each rank's own: the ranks checkpoint together when any is due)
      if (next < stage.last && next % kProgressEvery == 0 && sys_.comm().any(clocks_.checkpoints.due())) {
        ScopedTimer timer(sys_.timers(), Phase::output);
        hooks_.checkpoint(sys_);
        clocks_.checkpoints.reset();
      }
    }
  } catch (const InstabilityError& e) {
    clocks_.progress.finish();
    write_failure(e.what());
    throw;
  }
  return sys_.step_count();
}

void RunLoop::write_failure(const std::string& error) const {
  // (every rank is here: all find an instability at once, System::report_instability)
  io::write_particles_csv(clocks_.out_dir / "last_good_state.csv", sys_.writer_particles(last_good_));
  const nlohmann::json failure{{"error", error},
                               {"stage", stage_},
                               {"step", hooks_.run_step(sys_)},
                               {"time_s", hooks_.run_time(sys_)},
                               {"last_good_time_s", last_good_time_},
                               {"last_good_state", "last_good_state.csv"}};
  io::write_file_atomic(clocks_.out_dir / "failure.json", failure.dump(2));
}

}  // namespace talus
