#include "analysis/regions.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "analysis/energy.hpp"

namespace talus::analysis {

RegionStats region_stats(const ParticleStore& ps, const Slab& slab) {
  RegionStats r;
  Real speed_sum = 0;
  for (const std::uint32_t i : ps.by_id()) {
    if (ps.fixed[i] || !slab.contains(ps.x[i])) continue;
    ++r.count;
    r.ke_translational += translational_ke(ps, i);
    r.ke_rotational += rotational_ke(ps, i);
    const Real speed = norm(ps.v[i]);
    speed_sum += speed;
    r.max_speed = std::max(r.max_speed, speed);
  }
  if (r.count > 0) r.mean_speed = speed_sum / static_cast<Real>(r.count);
  return r;
}

Real bulk_density(const ParticleStore& ps, Real x0, Real x1, Real width, Real column) {
  const auto n_col = static_cast<std::size_t>(std::max(1.0, std::ceil((x1 - x0) / column)));
  const Real dx = (x1 - x0) / static_cast<Real>(n_col);
  std::vector<Real> top(n_col, 0.0);
  Real mass = 0;
  for (const std::uint32_t i : ps.by_id()) {
    const Vec3& x = ps.x[i];
    if (x.x < x0 || x.x > x1) continue;
    const auto k = std::min(n_col - 1, static_cast<std::size_t>((x.x - x0) / dx));
    top[k] = std::max(top[k], x.z + ps.radius[i]);
    mass += ps.mass[i];
  }
  Real volume = 0;
  for (const Real h : top) volume += width * dx * h;
  return volume > 0 ? mass / volume : 0.0;
}

}  // namespace talus::analysis
