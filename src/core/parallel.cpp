#include "core/parallel.hpp"

#include <cstdlib>

namespace talus {

std::size_t& parallel_min_items() {
  // TALUS_PARALLEL_MIN_ITEMS tunes the threshold (results do not depend on it).
  static std::size_t n = [] {
    const char* env = std::getenv("TALUS_PARALLEL_MIN_ITEMS");
    return env ? static_cast<std::size_t>(std::strtoull(env, nullptr, 10)) : std::size_t{2048};
  }();
  return n;
}

Split even_split(std::size_t n, int nt) {
  Split s;
  s.bounds.resize(static_cast<std::size_t>(nt) + 1);
  for (int t = 0; t <= nt; ++t) s.bounds[static_cast<std::size_t>(t)] = detail::share_begin(n, t, nt);
  return s;
}

Split weighted_split(const std::vector<std::uint32_t>& weight, int nt) {
  const std::size_t n = weight.size();
  double total = 0;
  for (const std::uint32_t w : weight) total += w;
  Split s;
  s.bounds.assign(static_cast<std::size_t>(nt) + 1, n);
  s.bounds[0] = 0;
  // Share t ends where the running sum first reaches t+1 nt-ths of the total.
  double sum = 0;
  int t = 1;
  for (std::size_t i = 0; i < n && t < nt; ++i) {
    sum += weight[i];
    while (t < nt && sum >= total * t / nt) s.bounds[static_cast<std::size_t>(t++)] = i + 1;
  }
  return s;
}

}  // namespace talus
