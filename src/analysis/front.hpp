#pragma once
/// The flow front and the flow depth.
///
/// Front: the `fraction` of the particles upstream of `x_limit` that lie farthest downstream (at
/// least one particle); its position is their mean x and its velocity their mean x-velocity, so a
/// lone bouncing grain ahead of the flow moves it little.
///
/// Depth: the region is cut into layers of thickness `layer` along z; a layer's solid fraction is
/// (particles whose centre is in it) x (sphere volume) / (layer volume). The flow surface is the top
/// of the highest layer, counting up from the base without a gap, whose solid fraction reaches
/// `solid_fraction`.
#include "analysis/regions.hpp"
#include "core/particle_store.hpp"

namespace talus::analysis {

struct Front {
  Real position = 0;      // m, along x
  Real velocity = 0;      // m/s, along x
  std::size_t count = 0;  // particles averaged (0: no particle upstream of the limit)
};

Front flow_front(const ParticleStore& ps, Real x_limit, Real fraction);

/// Flow depth in `slab` of the periodic width `width`, m (0 when the lowest layer is too sparse).
Real flow_depth(const ParticleStore& ps, const Slab& slab, Real width, Real layer, Real solid_fraction);

/// The flow at a station, as a depth-averaged (shallow-flow) model sees it.
struct StationStats {
  std::size_t count = 0;  // free particles under the surface
  Real depth = 0;         // m, flow_depth over the station's slab
  Real velocity = 0;      // m/s, depth-averaged velocity along the base (0 without depth)
};

/// Depth h as flow_depth gives it, and the depth-averaged velocity
///   u = (1/h) int_0^h u_x dz  ~  sum_i m_i v_x,i / sum_i m_i
/// over the free particles whose centre lies under the surface (0 <= z < h): at a uniform solid
/// fraction the mass-weighted mean of the grains in the column is its depth average (Savage and
/// Hutter 1989, the velocity of the Froude number Fr = u / sqrt(g h cos theta)). Sums in id order.
StationStats flow_station(const ParticleStore& ps, const Slab& slab, Real width, Real layer,
                          Real solid_fraction);

}  // namespace talus::analysis
