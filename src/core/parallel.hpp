#pragma once
/// The one place loops are threaded. Every per-particle loop splits [0, n) the same way, one
/// contiguous share per thread (thread t of T takes [n t / T, n (t+1) / T)), so a particle's data
/// stay in one core's cache from loop to loop: moving a cache line between the cores of this
/// kind of machine costs more than the arithmetic done on it. Below a few thousand items the team's
/// wake-up and barrier cost more than the work, so small loops run plainly (an `omp parallel
/// if(false)` region would still cost a futex call). Results are the same either way: bodies write
/// per-item results, and the only reductions are integer sums and logical ORs.
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <thread>
#include <vector>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace talus {

/// Items from which a loop runs threaded (default 2048; tests set 0 to thread everything).
std::size_t& parallel_min_items();
inline bool threaded(std::size_t n) { return n >= parallel_min_items(); }

namespace detail {
inline std::size_t share_begin(std::size_t n, int t, int nt) {
  return n * static_cast<std::size_t>(t) / static_cast<std::size_t>(nt);
}
}  // namespace detail

/// body(begin, end) once per thread over its share of [0, n).
template <class Body>
void parallel_ranges(std::size_t n, Body&& body) {
  if (!threaded(n)) {
    body(std::size_t{0}, n);
    return;
  }
#pragma omp parallel
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    body(detail::share_begin(n, t, nt), detail::share_begin(n, t + 1, nt));
  }
}

/// body(i) for every i in [0, n).
template <class Body>
void parallel_for(std::size_t n, Body&& body) {
  parallel_ranges(n, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) body(i);
  });
}

/// Sum over i of body(i) (a count: exact in any order).
template <class Body>
std::size_t parallel_count(std::size_t n, Body&& body) {
  std::size_t total = 0;
  if (!threaded(n)) {
    for (std::size_t i = 0; i < n; ++i) total += body(i);
    return total;
  }
#pragma omp parallel reduction(+ : total)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const std::size_t e = detail::share_begin(n, t + 1, nt);
    for (std::size_t i = detail::share_begin(n, t, nt); i < e; ++i) total += body(i);
  }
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
#pragma omp parallel reduction(|| : any)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const std::size_t e = detail::share_begin(n, t + 1, nt);
    for (std::size_t i = detail::share_begin(n, t, nt); i < e; ++i) any = body(i) || any;
  }
  return any;
}

/// The shares of a team as explicit boundaries: share t is [bounds[t], bounds[t+1]). The step's
/// loops use a split weighted by each particle's work (System), so that a dense pile and a dilute
/// front on two threads take equal time, not equal counts; each share is still one contiguous
/// stretch, the same for every loop of the step.
struct Split {
  std::vector<std::size_t> bounds{0, 0};
  int shares() const { return static_cast<int>(bounds.size()) - 1; }
  std::size_t begin(int t) const { return bounds[static_cast<std::size_t>(t)]; }
  std::size_t end(int t) const { return bounds[static_cast<std::size_t>(t) + 1]; }
  /// The share that holds item i.
  int share_of(std::size_t i) const {
    return static_cast<int>(std::upper_bound(bounds.begin() + 1, bounds.end() - 1, i) - (bounds.begin() + 1));
  }
};

/// nt shares of [0, n) of equal count (those of parallel_ranges).
Split even_split(std::size_t n, int nt);
/// nt shares of [0, weight.size()) of about equal total weight.
Split weighted_split(const std::vector<std::uint32_t>& weight, int nt);
/// capacity.size() shares of [0, weight.size()), share t with about capacity[t] / sum(capacity)
/// of the total weight (threads that run at different speeds). With a grain, each bound between
/// two shares moves to the nearest multiple of it (the end of the range stays): shares that begin
/// on cache lines (System: 64 particles, LineArray).
Split weighted_split(const std::vector<std::uint32_t>& weight, const std::vector<double>& capacity,
                     std::size_t grain = 1);

/// The threads a parallel region of `requested` threads gets (OpenMP may give fewer: a thread
/// limit, OMP_THREAD_LIMIT, or a machine that cannot start them), found by starting one.
int threads_granted(int requested);
/// Thrown where a team of one thread per share got fewer threads than shares: no share is
/// computed, rather than some left out (or a barrier of the team waiting for ever).
[[noreturn]] void throw_short_team(int shares, int threads);

/// body(begin, end, t, nt) once per share of `split`, on thread t of a team of split.shares()
/// (plainly, on this thread, for a single share).
template <class Body>
void parallel_shares(const Split& split, Body&& body) {
  const int nt = split.shares();
  if (nt == 1) {
    body(split.begin(0), split.end(0), 0, 1);
    return;
  }
  int got = nt;
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num();
    if (omp_get_num_threads() == nt) {
      body(split.begin(t), split.end(t), t, nt);
    } else if (t == 0) {
      got = omp_get_num_threads();  // every thread sees the same count: none runs the body
    }
  }
  if (got != nt) throw_short_team(nt, got);
}

/// A barrier for a team that meets many times in one parallel region (System::run_fused, two
/// meetings a step): each thread counts its arrivals on a cache line of its own and waits until
/// every other thread's count has caught up. A meeting then costs one pass of each thread's line
/// to the others, where a shared arrival counter and a generation flag pass two lines one after
/// the other. After a while of spinning a waiter yields its core, so that a
/// team larger than the machine still moves (and such a team yields without spinning).
/// Everything a thread wrote before wait() is seen by every thread after it: each arrival is a
/// release store, which every other thread reads (acquire) before it leaves.
class SpinBarrier {
 public:
  // A team larger than the machine yields at once: its threads share cores, and a spinning one
  // would hold up the one it waits for.
  explicit SpinBarrier(int threads)
      : arrivals_(static_cast<std::size_t>(threads)),
        spins_before_yield_(static_cast<unsigned>(threads) <= std::thread::hardware_concurrency() ? 1 << 10
                                                                                                  : 0) {}
  /// Thread t of the team (0 <= t < threads) arrives; returns once every thread has arrived as
  /// often.
  void wait(int t) {
    const auto me = static_cast<std::size_t>(t);
    const std::uint64_t round = arrivals_[me].count.load(std::memory_order_relaxed) + 1;
    arrivals_[me].count.store(round, std::memory_order_release);
    for (std::size_t u = 0; u < arrivals_.size(); ++u) {
      if (u == me) continue;
      for (int spins = 0; arrivals_[u].count.load(std::memory_order_acquire) < round; ++spins) {
        if (spins < spins_before_yield_) {
#if defined(__x86_64__)
          _mm_pause();
#endif
        } else {
          std::this_thread::yield();
        }
      }
    }
  }

 private:
  struct alignas(64) Arrival {
    std::atomic<std::uint64_t> count{0};
  };
  std::vector<Arrival> arrivals_;
  int spins_before_yield_;  // pauses before yielding (2^10)
};

}  // namespace talus
