#pragma once
/// The one place loops are threaded. Below a few thousand items the cost of waking the team and
/// its barrier exceeds the work, so small systems run a plain loop (an `omp parallel if(false)`
/// region would still cost a futex call per region). Results are the same either way: every body
/// writes per-item results, and the only reductions are integer sums and logical ORs.
#include <cstddef>

namespace talus {

/// Items from which a loop runs threaded (default 2048; tests set 0 to thread everything).
std::size_t& parallel_min_items();
inline bool threaded(std::size_t n) { return n >= parallel_min_items(); }

/// body(i) for every i in [0, n), static schedule.
template <class Body>
void parallel_for(std::size_t n, Body&& body) {
  if (!threaded(n)) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) body(i);
}

/// Sum over i of body(i) (a count: exact in any order).
template <class Body>
std::size_t parallel_count(std::size_t n, Body&& body) {
  std::size_t total = 0;
  if (!threaded(n)) {
    for (std::size_t i = 0; i < n; ++i) total += body(i);
    return total;
  }
#pragma omp parallel for schedule(static) reduction(+ : total)
  for (std::size_t i = 0; i < n; ++i) total += body(i);
  return total;
}

/// Whether body(i) holds for any i; body runs for every i (it may have side effects).
template <class Body>
bool parallel_any(std::size_t n, Body&& body) {
  bool any = false;
  if (!threaded(n)) {
    for (std::size_t i = 0; i < n; ++i) any = body(i) || any;
    return any;
  }
#pragma omp parallel for schedule(static) reduction(|| : any)
  for (std::size_t i = 0; i < n; ++i) any = body(i) || any;
  return any;
}

}  // namespace talus
