#include "engine/travel_bound.hpp"

#include <algorithm>
#include <cmath>

namespace talus {

TravelMargins travel_margins(std::span<const Vec3> x, Real skin, Real cutoff) {
  // Positions within L of the origin round by at most half an ulp, <= 1.2e-16 L, per coordinate:
  // a drift x + v dt may move a sphere by up to sqrt(3) of that beyond |v| dt; a gap computed
  // from two positions (one an image, shifted afresh every step) is off by a few such units and
  // a few ulps of the pair's distance. Margins of 4e-16 L a step and 1e-14 (L + cutoff) on a gap
  // cover this twice over. L: the farthest coordinate at the build, plus the skin (no sphere
  // moves farther than about half of it before the next build).
  return travel_margins(position_extent(x), skin, cutoff);
}

Real position_extent(std::span<const Vec3> x) {
  Real extent = 0;
  for (const Vec3& p : x) extent = std::max({extent, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
  return extent;
}

TravelMargins travel_margins(Real extent, Real skin, Real cutoff) {
  extent += skin;
  TravelMargins m;
  m.drift = 4e-16 * extent;
  // The skin test reads the build's positions in single precision, each coordinate within
  // 2^-24 of its value: the sphere's true displacement is within 2^-23 sqrt(3) L of the one
  // tested, so the test stops that much short of skin / 2.
  const Real limit = std::max(Real{0}, 0.5 * skin - 0x1p-23 * std::sqrt(3.0) * extent);
  m.skin_limit2 = limit * limit;
  m.recheck = 1e-14 * (extent + cutoff) + kTravelQuantum;
  return m;
}

Real next_travel(Real travel, const KickFlags& k, Real dt, Real drift_margin) {
  // Two spheres approach at |v_i - v_j| <= |v_i - c| + |v_j - c| for any c: with c the centre of
  // the box that holds every velocity of the drift, at most twice its half-diagonal. The step's
  // bound is half-diagonal * dt, rounded up: sqrt and the products are within a few ulps, far
  // inside 1e-12. (The bulk motion of a flow does not count, only the spread of velocities.)
  if (!(k.vlo.x <= k.vhi.x)) return travel;  // no particle
  const Real step = dt * 0.5 * norm(k.vhi - k.vlo) * (1 + 1e-12) + drift_margin;
  return travel + std::ceil(step / kTravelQuantum) * kTravelQuantum;
}

}  // namespace talus
