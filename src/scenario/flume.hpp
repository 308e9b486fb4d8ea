#pragma once
/// The flume scenario planned from its [flume] keys: the geometry, the walls (bounded plates), the
/// two runs it is made of (fill and settle in the horizontal hopper with the fill friction; then
/// tilt, gate removal and flow with the configured friction, starting from the settled state), the
/// measurement regions, and every check that needs the derived geometry. Coordinates: see
/// flume_geometry.hpp and docs/flume.md.
#include <string>
#include <vector>

#include "analysis/pictures.hpp"
#include "analysis/regions.hpp"
#include "io/config.hpp"
#include "scenario/flume_geometry.hpp"

namespace talus {

struct FlumePlan {
  FlumeGeometry geometry;
  Real delta = 0;          // particle diameter, m
  Real hopper_volume = 0;  // m^3
  Real hopper_height = 0;  // m, hopper_volume / (hopper_length width)
  Real column_height = 0;  // m, where the particles are generated (solid fraction fill_solid_fraction)
  Real wall_height = 0;    // m, of the hopper back wall and the gate
  Real fill_time = 0;      // s, free fall of the column top to the base: sqrt(2 H / g)
  Real release_time = 0;   // s on the flow clock: tilt_duration + tilt_hold
  Real channel_end = 0;    // m, x where the channel base ends
  analysis::Slab region_u, region_d;
  std::vector<analysis::Slab> stations;  // one per [flume] stations entry, in its order
  config::RunConfig fill;                // random generation, fill friction, gravity normal to the base
  config::RunConfig flow;                // particles from the settled state (path set by the runner)
};

/// Plans the flume of `cfg.flume`. Throws ConfigError naming the keys, the values and what is
/// allowed (deflector beyond the gate, hopper too small, regions outside the channel, ...).
FlumePlan plan_flume(const config::RunConfig& cfg);

/// Reads a settled-state particle file and checks it belongs to this flume (particle count,
/// radius, every particle inside the hopper). Throws ConfigError with the reason.
void check_settled_state(const FlumePlan& plan, const config::Flume& f, const std::string& path);

/// The walls as side-view lines (pictures); the gate only while it exists (`with_gate`).
std::vector<analysis::SideSegment> side_segments(const FlumePlan& plan, bool with_gate);

}  // namespace talus
