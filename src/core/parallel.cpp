#include "core/parallel.hpp"

#include <algorithm>
#include <cstdlib>

#include <fmt/format.h>

#include "core/error.hpp"

namespace talus {

std::size_t& parallel_min_items() {
  // TALUS_PARALLEL_MIN_ITEMS tunes the threshold (results do not depend on it).
  static std::size_t n = [] {
    const char* env = std::getenv("TALUS_PARALLEL_MIN_ITEMS");
    return env ? static_cast<std::size_t>(std::strtoull(env, nullptr, 10)) : std::size_t{2048};
  }();
  return n;
}

int threads_granted(int requested) {
  int got = 1;
#pragma omp parallel num_threads(requested)
  {
#pragma omp single
    got = omp_get_num_threads();
  }
  return got;
}

void throw_short_team(int shares, int threads) {
  throw Error(
      fmt::format("a parallel region of {} threads got {} (a thread limit such as OMP_THREAD_LIMIT, or "
                  "threads the machine could not start); run with --threads {}",
                  shares, threads, threads));
}

Split even_split(std::size_t n, int nt) {
  Split s;
  s.bounds.resize(static_cast<std::size_t>(nt) + 1);
  for (int t = 0; t <= nt; ++t) s.bounds[static_cast<std::size_t>(t)] = detail::share_begin(n, t, nt);
  return s;
}

Split weighted_split(const std::vector<std::uint32_t>& weight, int nt) {
  return weighted_split(weight, std::vector<double>(static_cast<std::size_t>(nt), 1.0));
}

Split weighted_split(const std::vector<std::uint32_t>& weight, const std::vector<double>& capacity,
                     std::size_t grain) {
  const std::size_t n = weight.size(), nt = capacity.size();
  double total = 0, total_capacity = 0;
  for (const std::uint32_t w : weight) total += w;
  for (const double c : capacity) total_capacity += c;
  // the running sum of weight at which share t ends: the total times shares 0..t's capacity
  std::vector<double> ends(nt);
  double c = 0;
  for (std::size_t t = 0; t < nt; ++t) ends[t] = total * ((c += capacity[t]) / total_capacity);
  Split s;
  s.bounds.assign(nt + 1, n);
  s.bounds[0] = 0;
  // Share t ends where the running sum first reaches its end.
  double sum = 0;
  std::size_t t = 0;
  for (std::size_t i = 0; i < n && t + 1 < nt; ++i) {
    sum += weight[i];
    while (t + 1 < nt && sum >= ends[t]) s.bounds[++t] = i + 1;
  }
  if (grain > 1)
    for (std::size_t q = 1; q < nt; ++q)
      s.bounds[q] = std::clamp((s.bounds[q] + grain / 2) / grain * grain, s.bounds[q - 1], n);
  return s;
}

}  // namespace talus
