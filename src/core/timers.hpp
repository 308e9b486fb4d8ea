#pragma once
/// Per-phase wall-clock timers of the step loop (reported at the end and in summary.json).
#include <array>
#include <chrono>
#include <string_view>

namespace talus {

enum class Phase { neighbor, pair_forces, wall_forces, integrate, output, count };

constexpr std::array<std::string_view, static_cast<int>(Phase::count)> kPhaseNames{
    "neighbor", "pair_forces", "wall_forces", "integrate", "output"};

/// Wall-clock seconds from `start` to now (steady clock).
inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

class Timers {
 public:
  void add(Phase p, double seconds) { t_[static_cast<int>(p)] += seconds; }
  double get(Phase p) const { return t_[static_cast<int>(p)]; }
  void reset() { t_.fill(0); }
  double total() const {
    double s = 0;
    for (double v : t_) s += v;
    return s;
  }

 private:
  std::array<double, static_cast<int>(Phase::count)> t_{};
};

/// Adds the lifetime of the guard to one phase.
class ScopedTimer {
 public:
  ScopedTimer(Timers& t, Phase p) : t_(t), p_(p), start_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() { t_.add(p_, seconds_since(start_)); }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  Timers& t_;
  Phase p_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace talus
