#include "core/particle_store.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <numeric>
#include <type_traits>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/sphere.hpp"

namespace talus {

// Every per-particle array, in the checkpoint's order: one list for the const and the mutable
// visit.
template <typename Self, typename Fn>
void ParticleStore::for_each_array(Self& s, Fn&& fn) {
  fn(s.id), fn(s.x), fn(s.v), fn(s.omega), fn(s.f), fn(s.torque), fn(s.radius), fn(s.mass), fn(s.inv_mass);
  fn(s.inv_inertia), fn(s.material), fn(s.fixed);
}

void ParticleStore::save(BinaryWriter& w) const {
  w.value(static_cast<std::uint64_t>(n_owned_));
  for_each_array(*this, [&w](const auto& a) { w.vector(a); });
  w.vector(ghost_owner);
  w.vector(ghost_shift);
  w.vector(images_offset);
}

void ParticleStore::load(BinaryReader& r, std::size_t n_materials) {
  const auto n = r.value<std::uint64_t>();
  for_each_array(*this, [&r](auto& a) { r.vector(a); });
  r.vector(ghost_owner);
  r.vector(ghost_shift);
  r.vector(images_offset);
  bool ok = n <= id.size() && ghost_owner.size() == id.size() - n && ghost_shift.size() == ghost_owner.size();
  for_each_array(*this, [&](const auto& a) { ok = ok && a.size() == id.size(); });
  if (ok && !images_offset.empty())  // indexed: a run of ghosts per owner, covering them all
    ok = images_offset.size() == n + 1 && images_offset.front() == 0 &&
         images_offset.back() == ghost_owner.size() &&
         std::is_sorted(images_offset.begin(), images_offset.end());
  if (!ok) r.fail("particle arrays of different lengths");
  for (std::size_t k = 0; k < ghost_owner.size(); ++k)
    if (ghost_owner[k] >= n) r.fail(fmt::format("ghost {} images particle {} of {}", k, ghost_owner[k], n));
  // Ids key per-id arrays downstream (kMaxParticleId) and the pair list's orientation: each owned
  // particle's at most kMaxParticleId and given once, an image's its owner's. (Found by
  // fuzz_checkpoint: one bit flipped in an id made the next rebuild fill gigabytes.)
  std::vector<std::uint32_t> owned_ids(n);
  for (std::size_t i = 0; i < n; ++i) {
    owned_ids[i] = id[i].value;
    if (id[i].value > kMaxParticleId)
      r.fail(fmt::format("particle {} has id {} (expected at most {})", i, id[i].value, kMaxParticleId));
  }
  std::sort(owned_ids.begin(), owned_ids.end());
  if (const auto twice = std::adjacent_find(owned_ids.begin(), owned_ids.end()); twice != owned_ids.end())
    r.fail(fmt::format("two particles have id {} (expected each id once)", *twice));
  for (std::size_t k = 0; k < ghost_owner.size(); ++k)
    if (id[n + k] != id[ghost_owner[k]])
      r.fail(fmt::format("ghost {} has id {}, its owner {} (expected an image to carry its owner's id)", k,
                         id[n + k].value, id[ghost_owner[k]].value));
  for (std::size_t i = 0; i < id.size(); ++i) {
    if (material[i] >= n_materials)
      r.fail(fmt::format("particle id {} has material {} of {}", id[i].value, material[i], n_materials));
    if (!(radius[i] > 0 && std::isfinite(radius[i]) && mass[i] > 0 && std::isfinite(mass[i])) ||
        !is_finite(x[i]) || !is_finite(v[i]) || !is_finite(omega[i]) || fixed[i] > 1 ||
        !(inv_mass[i] >= 0 && std::isfinite(inv_mass[i]) && inv_inertia[i] >= 0 &&
          std::isfinite(inv_inertia[i])))
      r.fail(fmt::format("particle id {} has a radius, mass, position, velocity or spin that is not finite",
                         id[i].value));
  }
  n_owned_ = n;
}

void ParticleStore::add(const ParticleInit& p) {
  if (n_ghost() != 0) throw Error("ParticleStore::add called while ghosts are present");
  const Real m = sphere_mass(p.radius, p.density);
  id.push_back(p.id);
  x.push_back(p.position);
  v.push_back(p.fixed ? Vec3{} : p.velocity);
  omega.push_back(p.fixed ? Vec3{} : p.angular_velocity);
  f.push_back({});
  torque.push_back({});
  radius.push_back(p.radius);
  mass.push_back(m);
  inv_mass.push_back(p.fixed ? 0.0 : 1.0 / m);
  // solid sphere: I = 2/5 m R^2
  inv_inertia.push_back(p.fixed ? 0.0 : 1.0 / (0.4 * m * p.radius * p.radius));
  material.push_back(p.material);
  fixed.push_back(p.fixed ? 1 : 0);
  ++n_owned_;
}

bool ParticleStore::alike() const {
  const std::size_t all = size();
  if (all == 0) return false;
  // (loops of integer ors, each of which the compiler vectorises)
  MaterialIndex differ = 0;
  for (std::size_t q = 0; q < all; ++q) differ |= static_cast<MaterialIndex>(material[q] ^ material[0]);
  std::uint8_t any_fixed = 0;
  for (std::size_t q = 0; q < all; ++q) any_fixed |= fixed[q];
  std::uint64_t other = 0;
  const auto r0 = std::bit_cast<std::uint64_t>(radius[0]), m0 = std::bit_cast<std::uint64_t>(mass[0]);
  for (std::size_t q = 0; q < all; ++q)
    other |= (std::bit_cast<std::uint64_t>(radius[q]) ^ r0) | (std::bit_cast<std::uint64_t>(mass[q]) ^ m0);
  return differ == 0 && any_fixed == 0 && other == 0;
}

void ParticleStore::clear_ghosts() {
  for_each_array(*this, [this](auto& a) { a.resize(n_owned_); });
  ghost_owner.clear();
  ghost_shift.clear();
  images_offset.clear();
}

void ParticleStore::add_ghost(std::uint32_t owner, const Vec3& shift) {
  for_each_array(*this, [owner](auto& a) { a.push_back(a[owner]); });
  x.back() += shift;
  f.back() = Vec3{};  // a ghost gathers only the forces its pairs give it
  torque.back() = Vec3{};
  ghost_owner.push_back(owner);
  ghost_shift.push_back(shift);
}

void ParticleStore::add_ghosts(std::span<const std::uint32_t> owner, std::span<const Vec3> shift) {
  if (n_ghost() != 0) throw Error("ParticleStore::add_ghosts called while ghosts are present");
  // By owner, each owner's in creation order (a counting sort: the order index_ghosts makes).
  const std::size_t n = n_owned_, ng = owner.size();
  count_images(owner);
  std::vector<std::uint32_t> fill(images_offset.begin(), images_offset.end() - 1);
  ghost_owner.resize(ng);
  ghost_shift.resize(ng);
  for (std::size_t c = 0; c < ng; ++c) {
    const std::uint32_t g = fill[owner[c]]++;
    ghost_owner[g] = owner[c];
    ghost_shift[g] = shift[c];
  }
  for_each_array(*this, [&](auto& a) { a.resize(n + ng); });
  parallel_ranges(ng, [&](std::size_t begin, std::size_t end) {
    for_each_array(*this, [&](auto& a) {
      for (std::size_t g = begin; g < end; ++g) a[n + g] = a[ghost_owner[g]];
    });
    for (std::size_t g = begin; g < end; ++g) {
      x[n + g] += ghost_shift[g];
      f[n + g] = Vec3{};  // a ghost gathers only the forces its pairs give it
      torque[n + g] = Vec3{};
    }
  });
}

void ParticleStore::index_ghosts() {
  const std::size_t ng = ghost_owner.size();
  if (!std::is_sorted(ghost_owner.begin(), ghost_owner.end())) {
    std::vector<std::uint32_t> order(ng);
    for (std::size_t g = 0; g < ng; ++g) order[g] = static_cast<std::uint32_t>(g);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return ghost_owner[a] < ghost_owner[b]; });
    const std::size_t n = n_owned_;
    auto permute_tail = [&](auto& a, std::size_t base) {
      const auto old = a;
      for (std::size_t g = 0; g < ng; ++g) a[base + g] = old[base + order[g]];
    };
    for_each_array(*this, [&](auto& a) { permute_tail(a, n); });
    permute_tail(ghost_owner, 0);
    permute_tail(ghost_shift, 0);
  }
  count_images(ghost_owner);
}

void ParticleStore::count_images(std::span<const std::uint32_t> owners) {
  images_offset.assign(n_owned_ + 1, 0);
  for (const std::uint32_t o : owners) ++images_offset[o + 1];
  for (std::size_t i = 0; i < n_owned_; ++i) images_offset[i + 1] += images_offset[i];
}

void ParticleStore::update_ghosts() {
  ensure_indexed();
  parallel_ranges(n_owned_, [&](std::size_t b, std::size_t e) { update_ghosts(b, e); });
}

// The refresh takes the images of the owners [begin, end), one contiguous run of ghosts: each
// thread the images of its own share of [0, n_owned) (the split of every per-particle loop), so
// an owner's data stay with the core that integrates it and its images are written by that core.
// One flat loop over the run: no inner loop per owner, whose varying length a branch predictor
// misses.
void ParticleStore::update_ghosts(std::size_t begin, std::size_t end) {
  update_image_positions(begin, end);
  const std::size_t n = n_owned_;
  // Raw pointers: through the vectors each store would force the data pointers to be reloaded.
  Vec3* __restrict const pv = v.data();
  Vec3* __restrict const pw = omega.data();
  const std::uint32_t* __restrict const owner = ghost_owner.data();
  for (std::size_t g = images_offset[begin], g_end = images_offset[end]; g < g_end; ++g) {
    pv[n + g] = pv[owner[g]];
    pw[n + g] = pw[owner[g]];
  }
}

void ParticleStore::update_image_positions(std::size_t begin, std::size_t end) {
  const std::size_t n = n_owned_;
  Vec3* __restrict const px = x.data();
  const std::uint32_t* __restrict const owner = ghost_owner.data();
  const Vec3* __restrict const shift = ghost_shift.data();
  for (std::size_t g = images_offset[begin], g_end = images_offset[end]; g < g_end; ++g)
    px[n + g] = px[owner[g]] + shift[g];
}

void ParticleStore::permute_owned(std::span<const std::uint32_t> perm) {
  if (n_ghost() != 0) throw Error("ParticleStore::permute_owned called while ghosts are present");
  // Serial: threaded, each thread would gather from a copy that another thread had just written,
  // moving every line of it between cores.
  for_each_array(*this, [&perm](auto& a) {
    const auto old = a;
    for (std::size_t k = 0; k < perm.size(); ++k) a[k] = old[perm[k]];
  });
}

std::size_t ParticleStore::remove_owned(std::span<const std::uint8_t> remove) {
  if (n_ghost() != 0) throw Error("ParticleStore::remove_owned called while ghosts are present");
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n_owned_; ++i) {
    if (remove[i]) continue;
    if (kept != i) for_each_array(*this, [i, kept](auto& a) { a[kept] = a[i]; });
    ++kept;
  }
  const std::size_t removed = n_owned_ - kept;
  n_owned_ = kept;
  for_each_array(*this, [kept](auto& a) { a.resize(kept); });
  return removed;
}

void ParticleStore::pack(std::size_t i, std::vector<std::byte>& out) const {
  for_each_array(*this, [&](const auto& a) {
    const auto* b = reinterpret_cast<const std::byte*>(&a[i]);
    out.insert(out.end(), b, b + sizeof(a[i]));
  });
}

std::size_t ParticleStore::packed_size() {
  std::size_t bytes = 0;
  const ParticleStore none;
  for_each_array(none,
                 [&](const auto& a) { bytes += sizeof(typename std::decay_t<decltype(a)>::value_type); });
  return bytes;
}

void ParticleStore::unpack(const std::byte* in, bool ghost) {
  if (!ghost && n_ghost() != 0)
    throw Error("ParticleStore::unpack of an owned particle while ghosts are present");
  for_each_array(*this, [&](auto& a) {
    typename std::decay_t<decltype(a)>::value_type value;
    std::memcpy(&value, in, sizeof(value));
    in += sizeof(value);
    a.push_back(value);
  });
  if (ghost) {
    f.back() = torque.back() = Vec3{};
    ghost_owner.push_back(0);
    ghost_shift.push_back(Vec3{});
  } else {
    ++n_owned_;
  }
}

std::vector<std::uint32_t> ParticleStore::by_id() const {
  std::vector<std::uint32_t> order(n_owned_);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [this](std::uint32_t a, std::uint32_t b) { return id[a] < id[b]; });
  return order;
}

Real ParticleStore::owned_mass() const {
  Real m = 0;
  for (const std::uint32_t i : by_id()) m += mass[i];
  return m;
}

}  // namespace talus
