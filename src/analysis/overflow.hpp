#pragma once
/// Where the mass of the flume is: upstream of the barrier (retained), downstream of it
/// (overflowed), removed at the open boundaries, and the discharge over the structure.
///
/// Every particle is followed by its id from one sample to the next, so each removal is
/// classified by where the particle was last seen (downstream of the barrier foot, or elsewhere),
/// and in = present + removed holds particle by particle. The overflow discharge is the mass whose
/// path between two samples crosses the bed-normal plane x = crest.x above the crest (z > crest.z),
/// the structure's highest point; a crossing back upstream counts negative.
#include <cstdint>
#include <vector>

#include "core/binary_io.hpp"
#include "core/particle_store.hpp"

namespace talus::analysis {

struct MassBalance {
  Real in = 0;                  // kg, every particle there has been
  Real present = 0;             // kg, now in the domain
  Real retained = 0;            // kg, present with x <= barrier foot
  Real downstream = 0;          // kg, present with x > barrier foot
  Real removed_downstream = 0;  // kg, removed after being last seen downstream of the foot
  Real removed_elsewhere = 0;   // kg, removed after being last seen upstream of it
  Real overflow = 0;            // kg, downstream + removed_downstream
  Real crossed = 0;             // kg, net mass over the crest since the previous sample
  Real crossed_total = 0;       // kg, net mass over the crest since the start
  std::size_t present_count = 0, removed_count = 0;
};

class MassLedger {
 public:
  /// Starts from the particles of `ps` (every one counts as "in").
  MassLedger(const ParticleStore& ps, Real x_foot, Real crest_x, Real crest_z);
  /// Compares `ps` with the previous sample and returns the balance now.
  MassBalance update(const ParticleStore& ps);
  /// Number of ids followed whose particle is neither present nor counted as removed (always 0
  /// unless a particle appeared from nowhere: tested).
  std::size_t unaccounted() const { return unaccounted_; }
  /// The tracks and totals, bit for bit, for a checkpoint; restore() replaces this ledger's with
  /// them (the geometry comes from the constructor).
  void save(BinaryWriter& w) const;
  void restore(BinaryReader& r);

 private:
  struct Track {
    Real mass = 0;
    Real x = 0, z = 0;       // last seen
    std::uint8_t state = 0;  // 0: unknown id, 1: present, 2: removed
  };
  Real x_foot_, crest_x_, crest_z_;
  std::vector<Track> tracks_;  // indexed by id
  std::vector<std::uint8_t> seen_;
  MassBalance total_;
  std::size_t unaccounted_ = 0;
  /// Signed mass crossing the crest plane on the straight path a -> b.
  Real crossing(Real mass, Real xa, Real za, Real xb, Real zb) const;
};

}  // namespace talus::analysis
