#pragma once
/// What a runner keeps in its checkpoint beside the System (the JSON "runner" section of
/// scenario/checkpoint.hpp). Each state is one aggregate whose members are listed once, in the
/// NLOHMANN_DEFINE_TYPE_INTRUSIVE line that both writing and reading use; tests/scenario checks
/// that every member is in that list (aggregate_member_count), so a member added to a state and
/// not to its list fails a test instead of being lost on --resume.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/timers.hpp"
#include "core/types.hpp"
#include "scenario/snapshots.hpp"

namespace talus {

/// Timing summed over the segments of a run (a fresh start, then each --resume), carried through
/// the checkpoints. A segment killed after its last checkpoint loses the time since then.
struct SegmentTotals {
  int segments = 0;    // segments counted
  double wall_s = 0;   // s, set-up to end (or to the checkpoint)
  double timed_s = 0;  // s, the timed phase (after the warm-up)
  std::int64_t timed_steps = 0;
  std::array<double, static_cast<int>(Phase::count)> timers_s{};  // per phase, timed phase only
  NLOHMANN_DEFINE_TYPE_INTRUSIVE(SegmentTotals, segments, wall_s, timed_s, timed_steps, timers_s)

  /// These segments and the running one so far (its timed phase counts only when `timed`: the
  /// warm-up is over).
  SegmentTotals plus(double wall, double timed_phase, std::int64_t steps, const Timers& timers,
                     bool timed) const {
    SegmentTotals t = *this;
    ++t.segments;
    t.wall_s += wall;
    if (!timed) return t;
    t.timed_s += timed_phase;
    t.timed_steps += steps;
    for (int p = 0; p < static_cast<int>(Phase::count); ++p)
      t.timers_s[p] += timers.get(static_cast<Phase>(p));
    return t;
  }
};

/// A plain run (no [flume]).
struct PlainRunState {
  Real mass_in_kg = 0;                  // kg at the start
  std::uintmax_t timeseries_bytes = 0;  // where timeseries.csv stood
  SnapshotSeries::State snapshots;
  SegmentTotals earlier_segments;  // every segment up to the checkpoint
  NLOHMANN_DEFINE_TYPE_INTRUSIVE(PlainRunState, mass_in_kg, timeseries_bytes, snapshots, earlier_segments)
};

/// The flume (scenario/flume_run.cpp): its recorder and mass ledger go to binary sections.
struct FlumeRunState {
  std::string phase;                                 // the System: "fill" (fill and settle) or "flow"
  std::string stage;                                 // the stage running
  nlohmann::json stages = nlohmann::json::object();  // the stage ends, for summary.json
  std::string settled_state;                         // the settled hopper's particle file
  Real bulk_density_kg_m3 = 0;
  Real mass_in_kg = 0;           // kg in the flow system at its start
  Real clock_offset_s = 0;       // s of fill and settle before the flow system's clock
  std::int64_t step_offset = 0;  // their steps
  bool in_flow = false;          // the flow system runs (times after release are defined)
  Real last_sample_time_s = 0;   // run clock of the last sample (the discharge's interval)
  SnapshotSeries::State snapshots;
  std::vector<std::string> pictures;  // written so far
  std::vector<bool> events_done;      // of the flow's pictures and dead-zone profiles
  SegmentTotals earlier_segments;
  NLOHMANN_DEFINE_TYPE_INTRUSIVE(FlumeRunState, phase, stage, stages, settled_state, bulk_density_kg_m3,
                                 mass_in_kg, clock_offset_s, step_offset, in_flow, last_sample_time_s,
                                 snapshots, pictures, events_done, earlier_segments)
};

/// The state a checkpoint's runner section holds; InputError naming the file and the key when it
/// is not one this version writes.
template <class State>
State runner_state_from(const nlohmann::json& runner, const std::filesystem::path& file) {
  try {
    return runner.get<State>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(
        fmt::format("checkpoint {}: the runner state is not one this version of talus writes ({}): "
                    "start the run again with --force",
                    file.string(), e.what()));
  }
}

}  // namespace talus
