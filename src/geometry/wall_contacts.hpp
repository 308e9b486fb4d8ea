#pragma once
/// Candidate particle-wall contacts (per owned particle, the wall primitives within reach), with
/// their history, and the wall force loop.
#include <cstdint>
#include <vector>

#include "contact/contact_kernel.hpp"
#include "contact/contact_table.hpp"
#include "core/particle_store.hpp"
#include "geometry/wall.hpp"

namespace talus {

struct SavedWallContact {
  ParticleId id;
  std::uint16_t wall;
  std::uint32_t prim;
  ContactState state;
};

class WallContactList {
 public:
  /// Candidates for every owned, free particle: primitives of walls active at `time` within
  /// radius + skin of its centre.
  void build(const ParticleStore& ps, const std::vector<Wall>& walls, Real time, Real skin);
  std::vector<SavedWallContact> save_history(const ParticleStore& ps) const;
  void restore_history(const ParticleStore& ps, const std::vector<SavedWallContact>& saved);
  std::size_t size() const { return wall.size(); }

  std::vector<std::uint32_t> offset;  // particle i: entries [offset[i], offset[i+1])
  std::vector<std::uint16_t> wall;
  std::vector<std::uint32_t> prim;
  std::vector<ContactState> state;
  std::vector<Vec3> force;          // force on the particle at the last evaluation, per entry
  std::vector<std::uint32_t> near;  // the particles that have entries, in index order
};

/// Adds wall forces and torques to owned particles; `wall_force` (one per wall) receives the
/// total force each wall takes (minus the sum on particles), summed in entry order.
/// Returns the number of closed wall contacts.
std::size_t compute_wall_forces(ParticleStore& ps, WallContactList& wc, const std::vector<Wall>& walls,
                                const ContactTable& table, NormalKind normal, RollingKind rolling, Real dt,
                                std::vector<Vec3>& wall_force);
/// compute_wall_forces in two pieces, for callers that run the first inside a pass of their own:
/// the forces on the owned particles [begin, end) (called by the thread that owns that share;
/// returns the closed contacts among them), then, once every share is done, the total on each
/// wall (`wall_force` sized to the walls), summed particle by particle in id order (the same
/// total whatever the particles' order in memory).
std::size_t wall_forces_of(ParticleStore& ps, WallContactList& wc, const std::vector<Wall>& walls,
                           const ContactTable& table, NormalKind normal, RollingKind rolling, Real dt,
                           std::size_t begin, std::size_t end);
void sum_wall_forces(const ParticleStore& ps, const WallContactList& wc, std::vector<Vec3>& wall_force);

}  // namespace talus
