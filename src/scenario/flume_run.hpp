#pragma once
/// Runs the flume's stages and writes its measurements (docs/flume.md):
///   fill    random generation in the hopper column, falling under gravity normal to the base
///           (fill friction), until the free-fall time of the column top has passed
///   settle  until the mean kinetic energy per particle falls below settle_ke_per_particle
///           (or settle_max_time); the state is saved as settled_state.csv
///   tilt    from the settled state with the configured friction: gravity turns to the slope over
///           tilt_duration, then tilt_hold at the slope, the gate still closed
///   flow    the gate is removed; until the front reaches the barrier (impact) or max_flow_time
///   after_impact  run_after_impact more seconds
/// Each stage's end condition goes to the log. With flume.settled_state, fill and settle are
/// skipped and the given state is used.
/// Checkpoints and --resume work in every stage (docs/flume.md, "Stopping and resuming"): the
/// checkpoint names the System (fill or flow) and stage, and a resumed run re-enters that stage.
#include <nlohmann/json.hpp>

#include "io/config.hpp"
#include "scenario/runner.hpp"

namespace talus {

nlohmann::json run_flume(const config::RunConfig& cfg, const RunOptions& opt);

/// `talus check` of a flume: plans it, builds and sets up its first system (the fill, or the flow
/// from flume.settled_state), stores that system's derived quantities in `derived` and returns the
/// lines to print: B, l, L, R_c, the highest point, the hopper, the regions, the stages.
std::string check_flume(const config::RunConfig& cfg, DerivedQuantities& derived);

}  // namespace talus
