#include "analysis/front.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/sphere.hpp"

namespace talus::analysis {

Front flow_front(const ParticleStore& ps, Real x_limit, Real fraction) {
  struct Lead {
    Real x;
    ParticleId id;
    std::uint32_t index;
  };
  std::vector<Lead> xs;
  for (std::size_t i = 0; i < ps.n_owned(); ++i)
    if (!ps.fixed[i] && ps.x[i].x <= x_limit)
      xs.push_back({ps.x[i].x, ps.id[i], static_cast<std::uint32_t>(i)});
  Front f;
  if (xs.empty()) return f;
  const auto k = std::clamp<std::size_t>(
      static_cast<std::size_t>(std::llround(fraction * static_cast<Real>(xs.size()))), 1, xs.size());
  // The k largest x (equal x by id), then in id order: which particles lead, and the order of the
  // sums, depend on neither nth_element's arrangement nor where the particles are stored.
  std::nth_element(xs.begin(), xs.begin() + static_cast<std::ptrdiff_t>(k - 1), xs.end(),
                   [](const Lead& a, const Lead& b) { return a.x > b.x || (a.x == b.x && a.id < b.id); });
  std::sort(xs.begin(), xs.begin() + static_cast<std::ptrdiff_t>(k),
            [](const Lead& a, const Lead& b) { return a.id < b.id; });
  for (std::size_t j = 0; j < k; ++j) {
    f.position += xs[j].x;
    f.velocity += ps.v[xs[j].index].x;
  }
  f.count = k;
  f.position /= static_cast<Real>(k);
  f.velocity /= static_cast<Real>(k);
  return f;
}

namespace {

// The free particles whose centre lies in the slab above the base (z >= 0), in id order.
std::vector<std::uint32_t> in_column(const ParticleStore& ps, const Slab& slab) {
  std::vector<std::uint32_t> in;
  for (const std::uint32_t i : ps.by_id())
    if (!ps.fixed[i] && slab.contains(ps.x[i]) && ps.x[i].z >= 0) in.push_back(i);
  return in;
}

// flow_depth over the particles `in` of the column.
Real depth_of(const ParticleStore& ps, const std::vector<std::uint32_t>& in, const Slab& slab, Real width,
              Real layer, Real solid_fraction) {
  std::vector<Real> solid;  // solid volume per layer, m^3
  for (const std::uint32_t i : in) {
    const auto k = static_cast<std::size_t>(ps.x[i].z / layer);
    if (k >= solid.size()) solid.resize(k + 1, 0.0);
    solid[k] += sphere_volume(ps.radius[i]);
  }
  const Real layer_volume = slab.x_extent() * width * layer;
  std::size_t k = 0;
  while (k < solid.size() && solid[k] / layer_volume >= solid_fraction) ++k;
  return static_cast<Real>(k) * layer;
}

}  // namespace

Real flow_depth(const ParticleStore& ps, const Slab& slab, Real width, Real layer, Real solid_fraction) {
  return depth_of(ps, in_column(ps, slab), slab, width, layer, solid_fraction);
}

StationStats flow_station(const ParticleStore& ps, const Slab& slab, Real width, Real layer,
                          Real solid_fraction) {
  StationStats s;
  const std::vector<std::uint32_t> in = in_column(ps, slab);  // one id order for both sums
  s.depth = depth_of(ps, in, slab, width, layer, solid_fraction);
  Real mass = 0, momentum = 0;
  for (const std::uint32_t i : in) {
    if (ps.x[i].z >= s.depth) continue;
    ++s.count;
    mass += ps.mass[i];
    momentum += ps.mass[i] * ps.v[i].x;
  }
  if (mass > 0) s.velocity = momentum / mass;
  return s;
}

}  // namespace talus::analysis
