#pragma once
/// Measurement regions of the flume: slabs between two planes parallel to the barrier (regions U
/// and D of Ng et al. 2017, Fig. 3, 5 particle diameters long), what they hold, and the bulk
/// density of a settled bed.
#include <cstddef>

#include "core/particle_store.hpp"

namespace talus::analysis {

/// Points whose signed distance s = (x - point) . normal lies in [s_min, s_max], at any height
/// (the full flow depth) and across the whole periodic width.
struct Slab {
  Vec3 point;      // m, a point of the reference plane (the barrier foot)
  Vec3 normal;     // unit, in the x-z plane, pointing downstream
  Real s_min = 0;  // m
  Real s_max = 0;  // m

  bool contains(const Vec3& x) const {
    const Real s = dot(x - point, normal);
    return s >= s_min && s <= s_max;
  }
  /// Extent along x at a fixed z (the slab is tilted when the barrier is), m.
  Real x_extent() const { return (s_max - s_min) / normal.x; }
  /// x of the slab's upstream and downstream edges on the base (z = 0), m.
  Real x_min_on_base() const { return point.x + s_min / normal.x; }
  Real x_max_on_base() const { return point.x + s_max / normal.x; }
};

/// What one region holds at one instant.
struct RegionStats {
  std::size_t count = 0;
  Real ke_translational = 0;  // J
  Real ke_rotational = 0;     // J
  Real mean_speed = 0;        // m/s (0 when empty)
  Real max_speed = 0;         // m/s
};

/// Owned, free particles whose centre lies in the slab; sums in id order.
RegionStats region_stats(const ParticleStore& ps, const Slab& slab);

/// Bulk density of a bed resting on z = 0 between x0 and x1 (periodic width `width`): its mass
/// over the volume under its free surface, the surface of each column of length `column` along x
/// being its highest particle top (z + r):  rho_b = M / (width * sum_k column * h_k).  kg/m^3
Real bulk_density(const ParticleStore& ps, Real x0, Real x1, Real width, Real column);

}  // namespace talus::analysis
