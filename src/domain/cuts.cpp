#include "domain/cuts.hpp"

#include <algorithm>
#include <numeric>

namespace talus {

WorkBins WorkBins::over(Real lo, Real length, Real min_width, int ranks) {
  const auto fine = static_cast<std::size_t>(length / (min_width / 8));
  return {lo, length, std::clamp<std::size_t>(fine, 16 * static_cast<std::size_t>(ranks), 1 << 16)};
}

std::size_t WorkBins::bin_of(Real x) const {
  const Real b = (x - lo) / length * static_cast<Real>(count);
  return static_cast<std::size_t>(std::clamp(b, Real{0}, static_cast<Real>(count - 1)));
}

void add_work(std::span<double> hist, const WorkBins& bins, std::span<const Vec3> x,
              std::span<const std::uint32_t> weight, double work_s) {
  if (x.empty()) return;
  const bool weighted = weight.size() == x.size();
  const double total = weighted ? std::accumulate(weight.begin(), weight.end(), 0.0) : 0.0;
  const double per_weight = total > 0 ? work_s / total : 0.0;
  const double each = work_s / static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    hist[bins.bin_of(x[i].x)] += total > 0 ? per_weight * weight[i] : each;
}

std::vector<Real> equal_work_cuts(std::span<const double> hist, const WorkBins& bins, int ranks,
                                  Real min_width) {
  const double total = std::accumulate(hist.begin(), hist.end(), 0.0);
  const Real width = bins.length / static_cast<Real>(bins.count);
  std::vector<Real> cuts(static_cast<std::size_t>(std::max(ranks - 1, 0)));
  // cut r where the running sum reaches r / ranks of the total (within its bin, linearly)
  double run = 0;
  std::size_t b = 0;
  for (int r = 1; r < ranks; ++r) {
    const double target = total * r / ranks;
    while (b < bins.count && run + hist[b] < target) run += hist[b++];
    const double in_bin = b < bins.count && hist[b] > 0 ? (target - run) / hist[b] : 0.0;
    cuts[static_cast<std::size_t>(r - 1)] = bins.lo + (static_cast<Real>(b) + in_bin) * width;
  }
  // each slab at least min_width wide: pushed up from the low end, then down from the high end
  const Real hi = bins.lo + bins.length;
  for (std::size_t k = 0; k < cuts.size(); ++k)
    cuts[k] = std::max(cuts[k], (k == 0 ? bins.lo : cuts[k - 1]) + min_width);
  for (std::size_t k = cuts.size(); k-- > 0;)
    cuts[k] = std::min(cuts[k], (k + 1 == cuts.size() ? hi : cuts[k + 1]) - min_width);
  return cuts;
}

}  // namespace talus
