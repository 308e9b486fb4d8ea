#pragma once
/// The thread shares of the step's loops: each particle weighted by its work, each thread by its
/// measured speed. The split changes no result (every sum runs in the same order for any split),
/// only the waits at the barriers.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/parallel.hpp"
#include "geometry/wall_contacts.hpp"
#include "neighbor/pair_list.hpp"

namespace talus {

/// A particle's weight: its pass through the kick and the list scan, its list entries, and its
/// closed pairs and wall contacts (a closed contact costs about ten open entries). Needs the
/// lists built over the n owned particles.
std::vector<std::uint32_t> particle_work(const PairList& pairs, const WallContactList& walls, std::size_t n);

class ThreadBalance {
 public:
  /// The split of the particles of `weight` into nt shares, each thread's part set by its speed
  /// over the steps since the last split; starts the next measurement.
  Split split(const std::vector<std::uint32_t>& weight, int nt);
  /// Adds thread t's own working time (barrier waits excluded) since the split; a thread of a
  /// team the split was not made for adds nothing. Threads may call it concurrently, each for
  /// its own t.
  void add_busy(int t, double seconds) {
    if (static_cast<std::size_t>(t) < busy_.size()) busy_[static_cast<std::size_t>(t)] += seconds;
  }

 private:
  void update_capacity(int nt);
  std::vector<double> capacity_;      // relative speed of each thread
  std::vector<double> share_weight_;  // the weight each share of the last split was given
  std::vector<double> busy_;          // seconds each thread has worked on its share since the split
};

}  // namespace talus
