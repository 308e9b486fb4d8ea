#include "neighbor/pair_list.hpp"

#include <algorithm>
#include "core/parallel.hpp"

namespace talus {

void PairList::build(const ParticleStore& ps, const CellGrid& grid, Real skin) {
  const std::size_t n = ps.n_owned();
  const auto dims = grid.dims();
  auto for_candidates = [&](std::size_t i, auto&& emit) {
    const Vec3 xi = ps.x[i];
    const Real ri = ps.radius[i];
    const ParticleId idi = ps.id[i];
    const auto c = grid.coords_of(xi);
    for (int dz = -1; dz <= 1; ++dz) {
      const int cz = c[2] + dz;
      if (cz < 0 || cz >= dims[2]) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int cy = c[1] + dy;
        if (cy < 0 || cy >= dims[1]) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int cx = c[0] + dx;
          if (cx < 0 || cx >= dims[0]) continue;
          for (const std::uint32_t k : grid.cell(grid.linear(cx, cy, cz))) {
            if (!(idi < ps.id[k])) continue;
            const Real reach = ri + ps.radius[k] + skin;
            if (norm2(ps.x[k] - xi) < reach * reach) emit(k);
          }
        }
      }
    }
  };
  // Two passes (count, fill) keep each row in cell order whatever the thread count.
  offset.assign(n + 1, 0);
  parallel_for(n, [&](std::size_t i) {
    std::uint32_t count = 0;
    for_candidates(i, [&](std::uint32_t) { ++count; });
    offset[i + 1] = count;
  });
  for (std::size_t i = 0; i < n; ++i) offset[i + 1] += offset[i];
  const std::size_t np = offset[n];
  j.resize(np);
  parallel_for(n, [&](std::size_t i) {
    std::uint32_t at = offset[i];
    for_candidates(i, [&](std::uint32_t k) { j[at++] = k; });
  });
  state.assign(np, ContactState{});
  touching.assign(np, 0);
}

std::vector<SavedContact> PairList::save_history(const ParticleStore& ps) const {
  std::vector<SavedContact> saved;
  for (std::size_t i = 0; i < n_rows(); ++i)
    for (std::uint32_t p = offset[i]; p < offset[i + 1]; ++p)
      if (state[p].active()) saved.push_back({ps.id[i], ps.id[j[p]], state[p]});
  std::sort(saved.begin(), saved.end(), [](const SavedContact& x, const SavedContact& y) {
    return x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  return saved;
}

void PairList::restore_history(const ParticleStore& ps, const std::vector<SavedContact>& saved) {
  if (saved.empty()) return;
  const std::size_t n = n_rows();
  parallel_for(n, [&](std::size_t i) {
    const ParticleId a = ps.id[i];
    auto first = std::lower_bound(saved.begin(), saved.end(), a,
                                  [](const SavedContact& s, ParticleId v) { return s.a < v; });
    if (first == saved.end() || first->a != a) return;
    auto last = first;
    while (last != saved.end() && last->a == a) ++last;
    for (std::uint32_t p = offset[i]; p < offset[i + 1]; ++p) {
      const ParticleId b = ps.id[j[p]];
      auto it = std::lower_bound(first, last, b,
                                 [](const SavedContact& s, ParticleId v) { return s.b < v; });
      if (it != last && it->b == b) {
        state[p] = it->state;
        touching[p] = 1;  // so that the force loop clears it if the pair has opened
      }
    }
  });
}

}  // namespace talus
