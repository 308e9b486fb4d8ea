#pragma once
/// Everything that moves particles between "owners": periodic wrapping, removal at open
/// boundaries, ghost images, and ghost forces back to owners. Serial (periodic images as ghosts)
/// now; an MPI implementation replaces it without touching the force loops, which only ever see
/// owned particles first and ghosts after them in ParticleStore.
#include <cstddef>

#include "core/particle_store.hpp"
#include "domain/box.hpp"

namespace talus {

struct ExchangeResult {
  std::size_t removed = 0;  // particles whose centre left the box along a non-periodic axis
  Real removed_mass = 0;    // kg
};

class Comm {
 public:
  virtual ~Comm() = default;
  /// Wraps owned particles across periodic boundaries and removes those outside the box.
  /// Ghosts must have been cleared.
  virtual ExchangeResult exchange(ParticleStore& ps, const Box& box) = 0;
  /// Creates ghosts: every particle whose image lies within `cutoff` of the box, on periodic axes.
  virtual void build_ghosts(ParticleStore& ps, const Box& box, Real cutoff) = 0;
  /// Refreshes ghost positions and velocities from their owners (every step between rebuilds).
  virtual void update_ghosts(ParticleStore& ps) = 0;
  /// Adds forces and torques accumulated on ghosts to their owners.
  virtual void reverse_forces(ParticleStore& ps) = 0;
  /// Whether every ghost is an image of an owned particle of this process. Then no message is
  /// needed: System moves the images owner by owner inside its integration pass
  /// (ParticleStore::update_image_positions over a share of owners), and the pair loop reads an
  /// image's velocity and spin from its owner and adds the image's terms to the owner directly,
  /// which saves two passes over the particles, and their thread barriers, every step.
  virtual bool local_images() const { return false; }
};

/// Single-process communication: ghosts are periodic images of this process's own particles.
class SerialComm final : public Comm {
 public:
  ExchangeResult exchange(ParticleStore& ps, const Box& box) override;
  void build_ghosts(ParticleStore& ps, const Box& box, Real cutoff) override;
  void update_ghosts(ParticleStore& ps) override { ps.update_ghosts(); }
  /// Nothing to add: the images hold no force (their terms went to their owners, local_images).
  void reverse_forces(ParticleStore&) override {}
  bool local_images() const override { return true; }
};

}  // namespace talus
