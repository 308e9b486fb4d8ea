#pragma once
/// Particle data as a structure of arrays: owned particles occupy [0, n_owned), ghosts (periodic
/// images now, other ranks' particles once MPI arrives) occupy [n_owned, size()). Every per-particle
/// attribute is one array, so the force loop reads only what it needs and a domain-decomposed
/// exchange packs and unpacks arrays without touching the physics.
#include <cstddef>
#include <cstdint>
#include <new>
#include <span>
#include <vector>

#include "core/binary_io.hpp"
#include "core/types.hpp"
#include "core/vec3.hpp"

namespace talus {

/// The largest particle id talus accepts from a file or a checkpoint (2^24 - 1). Ids are kept as
/// given, and some arrays are indexed by id: the contact histories saved at each list rebuild
/// (PairList::save_history, 8 bytes an id) and the flume's mass ledger (analysis/overflow, 32
/// bytes an id), so one particle with id 4294967295 would cost tens of GB at the next rebuild.
/// talus numbers its particles from 1; this is far above any run here.
inline constexpr std::uint32_t kMaxParticleId = (1u << 24) - 1;

/// Allocates arrays on cache-line boundaries (64 bytes), for two reasons:
/// - the kick loads and stores eight particles' Vec3s at a time, 192 bytes: from a line boundary
///   these are three whole lines, where from anywhere else each of the three vectors spans two;
/// - with shares of the particles that begin at multiples of 64 (System::update_split), no line of
///   a per-particle array holds particles of two threads, so none passes between the cores because
///   both write it.
template <class T>
struct LineAligned {
  using value_type = T;
  static constexpr std::size_t kLine = 64;
  LineAligned() = default;
  template <class U>
  LineAligned(const LineAligned<U>&) noexcept {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new (n * sizeof(T), std::align_val_t{kLine}));
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete (p, std::align_val_t{kLine}); }
  template <class U>
  bool operator==(const LineAligned<U>&) const noexcept {
    return true;
  }
};
template <class T>
using LineArray = std::vector<T, LineAligned<T>>;

/// What a caller supplies to create one owned particle.
struct ParticleInit {
  ParticleId id;
  Vec3 position;          // m
  Vec3 velocity;          // m/s
  Vec3 angular_velocity;  // rad/s
  Real radius = 0;        // m
  Real density = 0;       // kg/m^3
  MaterialIndex material = 0;
  bool fixed = false;  // takes part in contacts, never moves
};

class ParticleStore {
 public:
  // Per-particle arrays (owned then ghosts).
  LineArray<ParticleId> id;
  LineArray<Vec3> x;            // position, m
  LineArray<Vec3> v;            // velocity, m/s
  LineArray<Vec3> omega;        // angular velocity, rad/s
  LineArray<Vec3> f;            // force, N
  LineArray<Vec3> torque;       // torque, N m
  LineArray<Real> radius;       // m
  LineArray<Real> mass;         // kg (true mass, also for fixed particles; against a fixed
                                // particle a contact takes the free one's mass as m*)
  LineArray<Real> inv_mass;     // 1/kg, 0 for fixed particles
  LineArray<Real> inv_inertia;  // 1/(kg m^2), 0 for fixed particles; I = 2/5 m R^2
  LineArray<MaterialIndex> material;
  LineArray<std::uint8_t> fixed;

  // Ghost bookkeeping, indexed by ghost number g = index - n_owned.
  // index of the owned particle it images (MpiComm: of the particle whose velocity, spin and
  // terms it shares, Comm::fold_images, which may be a ghost)
  std::vector<std::uint32_t> ghost_owner;
  std::vector<Vec3> ghost_shift;  // x_ghost = x_owner + shift
  // Owner -> its ghosts, built by index_ghosts(), which orders the ghosts by owner (creation
  // order among one owner's): owned i's are ghost numbers [images_offset[i], images_offset[i+1]).
  std::vector<std::uint32_t> images_offset;

  std::size_t n_owned() const { return n_owned_; }
  std::size_t n_ghost() const { return id.size() - n_owned_; }
  std::size_t size() const { return id.size(); }
  /// Whether every particle (ghosts too) has particle 0's material, radius and mass, and none is
  /// fixed: one sphere of one material, which the pair loop's lanes then read once
  /// (PairList::particles_alike). Bits are compared: -0 against 0 counts as different.
  bool alike() const;

  /// Appends an owned particle. Ghosts must have been cleared first.
  void add(const ParticleInit& p);
  /// Drops every ghost.
  void clear_ghosts();
  /// Appends a ghost image of owned particle `owner`, displaced by `shift`.
  void add_ghost(std::uint32_t owner, const Vec3& shift);
  /// The same for many at once, given in creation order, then indexed: the result of add_ghost
  /// for each and index_ghosts(), the arrays filled by the threads.
  void add_ghosts(std::span<const std::uint32_t> owner, std::span<const Vec3> shift);
  /// Reorders the ghosts by owner index, each owner's in creation order, and indexes them by
  /// owner; call once all ghosts are made (Comm::build_ghosts). The images of one thread's share
  /// of the owners are then one stretch of memory, which only that thread writes (interleaved,
  /// two cores writing neighbouring images would pass cache lines back and forth every step).
  void index_ghosts();
  /// Copies state (x, v, omega) from owners into their ghosts, keeping the shifts (threaded over
  /// owners like every other per-particle loop). Images take no force: the pair loop adds their
  /// terms to their owners (pair_i_sides, fold_images), so their forces stay zero.
  void update_ghosts();
  /// The same for the owners in [begin, end) only (update_ghosts' share of one thread). Call
  /// ensure_indexed() first, outside the threads.
  void update_ghosts(std::size_t begin, std::size_t end);
  /// The positions alone of the images of owners [begin, end): System's kick calls it for its
  /// share (the thread that has just moved the owners), and its pair loop reads an image's
  /// velocity and spin from the owner (pair_i_sides with fold_images), so the images' own keep
  /// the values of their making. Call ensure_indexed() first, outside the threads.
  void update_image_positions(std::size_t begin, std::size_t end);
  void ensure_indexed() {
    if (images_offset.size() != n_owned_ + 1) index_ghosts();
  }
  /// Reorders owned particles: new index k holds old index perm[k]. Ghosts must be cleared.
  void permute_owned(std::span<const std::uint32_t> perm);
  /// Removes owned particles whose flag is set, keeping the order of the rest. Ghosts must be
  /// cleared. Returns how many were removed.
  std::size_t remove_owned(std::span<const std::uint8_t> remove);
  /// Appends particle i's every attribute to `out` as raw bytes (a distributed Comm's migration
  /// and ghost messages; read back by unpack on a process of the same build).
  void pack(std::size_t i, std::vector<std::byte>& out) const;
  /// Bytes one packed particle takes.
  static std::size_t packed_size();
  /// Appends the particle packed at `in` (packed_size() bytes): as owned (ghosts must have been
  /// cleared), or as a ghost from another process, whose owner index is 0 and shift zero (such a
  /// ghost has no owner here; the Comm that made it keeps where it came from).
  void unpack(const std::byte* in, bool ghost);
  /// The owned particles' indices in increasing id. Every sum over particles runs in this
  /// order, so that its value does not depend on where the particles are stored (the cell sort,
  /// the order they came in; one day the share each rank holds). Ids are distinct among owned
  /// particles (the loaders refuse repeats, the builders number from one up).
  std::vector<std::uint32_t> by_id() const;
  /// Total mass of owned particles, summed in id order.
  Real owned_mass() const;
  /// Every array, owned and ghosts, and the ghost bookkeeping, exactly (checkpoints).
  void save(BinaryWriter& w) const;
  /// Loads what save wrote; refuses (BinaryReader::fail) arrays of unequal lengths, an owner or
  /// material out of range, and a radius, mass or position that is not a finite positive value.
  void load(BinaryReader& r, std::size_t n_materials);

 private:
  /// images_offset from the owners of the ghosts (in any order): each owner's count, summed.
  void count_images(std::span<const std::uint32_t> owners);
  std::size_t n_owned_ = 0;
  /// fn(array) for every per-particle array of `s` (const or not).
  template <typename Self, typename Fn>
  static void for_each_array(Self& s, Fn&& fn);
};

}  // namespace talus
