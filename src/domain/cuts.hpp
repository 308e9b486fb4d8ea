#pragma once
/// Where the cuts between the ranks' slabs go (MpiComm::balance): the measured work binned along
/// x, then cuts at equal shares of it. Plain functions of numbers, so that one process tests
/// them (tests/domain/test_cuts.cpp) and every rank would place the same cuts from the same sums.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/types.hpp"
#include "core/vec3.hpp"

namespace talus {

/// The extent along x that the work is binned over, and how finely.
struct WorkBins {
  Real lo = 0, length = 1;
  std::size_t count = 1;
  /// Bins a fraction of the narrowest allowed slab wide: at least 16 a rank, at most 65,536.
  static WorkBins over(Real lo, Real length, Real min_width, int ranks);
  std::size_t bin_of(Real x) const;
};

/// Adds `work_s` seconds to `hist` (bins.count entries), shared among the particles at `x` in
/// proportion to `weight` (their estimated cost: engine/load_balance.hpp's particle_work); with
/// no weights, or all zero, in equal shares. The measured time sets the total; the weights only
/// say which particles spent it (a dense hopper's particle costs more than one in flight), so a
/// rank's work lands where its contacts are.
void add_work(std::span<double> hist, const WorkBins& bins, std::span<const Vec3> x,
              std::span<const std::uint32_t> weight, double work_s);

/// The ranks - 1 inner cuts that split the work of `hist` into equal shares (linearly within a
/// bin), then moved apart so that every slab of [lo, lo + length] is at least min_width wide.
/// Needs length >= ranks * min_width.
std::vector<Real> equal_work_cuts(std::span<const double> hist, const WorkBins& bins, int ranks,
                                  Real min_width);

}  // namespace talus
