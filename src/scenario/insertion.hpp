#pragma once
/// Particle insertion: random non-overlapping spheres in a box (random sequential addition), a
/// dense lattice fill (face-centred cubic with a small random jitter: the fast way to a dense
/// initial packing of tens of thousands of spheres), or particles read from a CSV file.
#include <vector>

#include "core/particle_store.hpp"
#include "geometry/wall.hpp"
#include "io/config.hpp"

namespace talus {

/// Creates the particles of one [[insert]] entry. `existing` are the particles created so far
/// (never overlapped); `walls` active at t = 0 are avoided by generated particles, and a file
/// particle through a wall is an error. New ids start after the largest id in `existing`.
/// Throws ConfigError naming the insert when the request cannot be met.
std::vector<ParticleInit> insert_particles(const config::Insert& ins, MaterialIndex material, Real density,
                                           const std::vector<ParticleInit>& existing,
                                           const std::vector<Wall>& walls, std::uint64_t default_seed);

/// A small, portable pseudo-random generator (SplitMix64): the same draws on every platform.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  Real uniform() { return static_cast<Real>(next() >> 11) * 0x1.0p-53; }
  Real uniform(Real a, Real b) { return a + (b - a) * uniform(); }

 private:
  std::uint64_t s_;
};

}  // namespace talus
