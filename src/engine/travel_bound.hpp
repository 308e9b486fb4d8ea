#pragma once
/// The travel bound of the pair loop's skip of open pairs (PairList::recheck): T, a bound on how
/// far any sphere has moved since the last build relative to a frame that moves with the centre
/// of each step's velocity box, and the rounding margins that make the skip exact. Numerics only:
/// System keeps T and calls these at each build and each drift.
#include <span>

#include "core/kick.hpp"
#include "core/types.hpp"
#include "core/vec3.hpp"

namespace talus {

/// T is a sum of multiples of 2^-50 m (about 9e-16 m): exact in a double up to 2^53 of them
/// (8 m); it restarts at kTravelLimit, long before.
inline constexpr Real kTravelQuantum = 0x1p-50;
inline constexpr Real kTravelLimit = 1.0;

/// The rounding allowances of a build, from the extent of its positions.
struct TravelMargins {
  Real drift = 0;        // m a step: the rounding of x + v dt
  Real skin_limit2 = 0;  // the kick's skin test on single-precision positions (KickParams::limit2)
  Real recheck = 0;      // m on a gap (PairList::recheck_margin)
};
/// The margins for positions `x` (owned and ghosts) at a build with `skin` and list `cutoff`.
TravelMargins travel_margins(std::span<const Vec3> x, Real skin, Real cutoff);
/// The farthest coordinate of `x` from the origin, m (zero without positions).
Real position_extent(std::span<const Vec3> x);
/// The margins for positions whose farthest coordinate is `extent` (position_extent, or its
/// largest over every process).
TravelMargins travel_margins(Real extent, Real skin, Real cutoff);

/// T after a drift of dt with the velocities that KickFlags `k` bounds (unchanged without
/// particles): the step's half-diagonal of the velocity box times dt, plus the drift margin,
/// rounded up to whole kTravelQuantum.
Real next_travel(Real travel, const KickFlags& k, Real dt, Real drift_margin);

}  // namespace talus
