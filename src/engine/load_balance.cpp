#include "engine/load_balance.hpp"

#include <algorithm>

namespace talus {

namespace {
// The particles a share's bounds are multiples of: a line of the one-byte arrays, so also whole
// lines of every wider LineArray (no line of a particle array is written by two cores).
constexpr std::size_t kShareGrain = LineAligned<std::uint8_t>::kLine / sizeof(std::uint8_t);
}  // namespace

std::vector<std::uint32_t> particle_work(const PairList& pairs, const WallContactList& walls, std::size_t n) {
  std::vector<std::uint32_t> weight(n);
  parallel_for(n, [&](std::size_t i) {
    std::uint32_t w = 4;
    for (std::uint32_t p = pairs.offset[i]; p < pairs.offset[i + 1]; ++p) w += pairs.touching[p] ? 10 : 1;
    w += 10 * (walls.offset[i + 1] - walls.offset[i]);
    weight[i] = w;
  });
  return weight;
}

Split ThreadBalance::split(const std::vector<std::uint32_t>& weight, int nt) {
  update_capacity(nt);
  Split s = weighted_split(weight, capacity_, kShareGrain);
  share_weight_.assign(static_cast<std::size_t>(nt), 0);
  for (int t = 0; t < nt; ++t)
    for (std::size_t i = s.begin(t); i < s.end(t); ++i)
      share_weight_[static_cast<std::size_t>(t)] += weight[i];
  busy_.assign(static_cast<std::size_t>(nt), 0);
  return s;
}

void ThreadBalance::update_capacity(int nt) {
  // The cores of a shared machine do not run equally fast (a host's other work lands on one
  // more than the other): each thread's speed, in weight per second of its own work over the
  // steps since the last split, sets its part of the next one.
  const auto team = static_cast<std::size_t>(nt);
  if (capacity_.size() != team) capacity_.assign(team, 1.0);
  if (busy_.size() != team || share_weight_.size() != team) return;
  std::vector<double> speed(team);
  double mean = 0;
  for (std::size_t t = 0; t < team; ++t) {
    if (!(busy_[t] > 1e-4) || !(share_weight_[t] > 0)) return;  // too little measured
    speed[t] = share_weight_[t] / busy_[t];
    mean += speed[t] / static_cast<double>(team);
  }
  // halfway to the measured speeds, within a factor of three of the mean: one noisy interval
  // moves the split only so far
  for (std::size_t t = 0; t < team; ++t)
    capacity_[t] = std::clamp(0.5 * capacity_[t] + 0.5 * speed[t] / mean, 1.0 / 3.0, 3.0);
}

}  // namespace talus
