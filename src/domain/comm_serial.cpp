#include <algorithm>
#include <cmath>
#include <vector>

#include "domain/comm.hpp"

namespace talus {

void sort_by_id(IdRows& rows) {
  const std::size_t n = rows.size(), w = rows.width;
  std::vector<std::uint32_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = static_cast<std::uint32_t>(k);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return rows.id[a] < rows.id[b]; });
  IdRows sorted;
  sorted.width = w;
  sorted.id.resize(n);
  sorted.values.resize(n * w);
  for (std::size_t k = 0; k < n; ++k) {
    sorted.id[k] = rows.id[order[k]];
    std::copy_n(rows.values.begin() + static_cast<std::ptrdiff_t>(order[k] * w), w,
                sorted.values.begin() + static_cast<std::ptrdiff_t>(k * w));
  }
  rows = std::move(sorted);
}

std::vector<std::uint8_t> wrap_into_box(ParticleStore& ps, const Box& box) {
  const std::size_t n = ps.n_owned();
  std::vector<std::uint8_t> remove(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    Vec3& x = ps.x[i];
    for (int a = 0; a < 3; ++a) {
      if (box.periodic[a]) {
        const Real len = box.length(a);
        // floor keeps the result in [lo, hi) for any displacement, not only one box length
        if (x[a] < box.lo[a] || x[a] >= box.hi[a]) {
          x[a] -= len * std::floor((x[a] - box.lo[a]) / len);
          if (x[a] >= box.hi[a]) x[a] = box.lo[a];  // round-off at the upper face
        }
      } else if (!box.contains(x, a)) {
        remove[i] = 1;
      }
    }
  }
  return remove;
}

ExchangeResult SerialComm::exchange(ParticleStore& ps, const Box& box) {
  ExchangeResult res;
  const std::vector<std::uint8_t> remove = wrap_into_box(ps, box);
  // The removed mass summed in id order, as every sum over particles (ParticleStore::by_id);
  // only where some leave (the order costs a sort, at every rebuild otherwise).
  if (std::find(remove.begin(), remove.end(), 1) == remove.end()) return res;
  for (const std::uint32_t i : ps.by_id()) {
    if (!remove[i]) continue;
    ++res.removed;
    res.removed_mass += ps.mass[i];
  }
  ps.remove_owned(remove);
  return res;
}

void SerialComm::build_ghosts(ParticleStore& ps, const Box& box, Real cutoff) {
  ps.clear_ghosts();
  // Axis by axis, over owned particles and the images listed so far, so edge and corner images
  // appear too (an image of an image carries the summed shift and the original owner). Listed
  // first, then made at once: an image's position is its owner's plus its shift either way.
  const std::size_t n = ps.n_owned();
  std::vector<std::uint32_t> owners;
  std::vector<Vec3> shifts;
  for (int a = 0; a < 3; ++a) {
    if (!box.periodic[a]) continue;
    const Real len = box.length(a);
    const std::size_t upto = n + owners.size();
    for (std::size_t k = 0; k < upto; ++k) {
      const bool is_image = k >= n;
      const std::uint32_t owner = is_image ? owners[k - n] : static_cast<std::uint32_t>(k);
      const Vec3 base_shift = is_image ? shifts[k - n] : Vec3{};
      const Real xa = is_image ? (ps.x[owner] + base_shift)[a] : ps.x[k][a];
      for (const Real s : {len, -len}) {
        const Real image = xa + s;
        if (image >= box.lo[a] - cutoff && image <= box.hi[a] + cutoff) {
          Vec3 shift = base_shift;
          shift[a] += s;
          owners.push_back(owner);
          shifts.push_back(shift);
        }
      }
    }
  }
  ps.add_ghosts(owners, shifts);
}

}  // namespace talus
