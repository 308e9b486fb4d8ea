#include "analysis/deadzone.hpp"

#include <algorithm>
#include <cmath>

namespace talus::analysis {

std::vector<SurfacePoint> deadzone_surface(const ParticleStore& ps, Real x_gate, Real x_foot, Real column,
                                           Real speed_threshold) {
  const auto n_col = static_cast<std::size_t>(std::max(1.0, std::ceil((x_foot - x_gate) / column)));
  std::vector<SurfacePoint> cols(n_col);
  for (std::size_t k = 0; k < n_col; ++k) cols[k].x = x_foot - (static_cast<Real>(k) + 0.5) * column;
  const Real v2 = speed_threshold * speed_threshold;
  for (std::size_t i = 0; i < ps.n_owned(); ++i) {
    const Vec3& x = ps.x[i];
    if (x.x > x_foot || x.x < x_gate || norm2(ps.v[i]) >= v2) continue;
    const auto k = std::min(n_col - 1, static_cast<std::size_t>((x_foot - x.x) / column));
    cols[k].z = std::max(cols[k].z, x.z + ps.radius[i]);
    ++cols[k].count;
  }
  std::size_t end = 0;
  while (end < n_col && cols[end].count > 0) ++end;
  cols.resize(end);
  return cols;
}

}  // namespace talus::analysis
