#pragma once
/// The progress line on stderr: stage, simulated time, steps, steps per second and the ETA. On a
/// terminal it rewrites itself every 2 s; into a log it is one line every 10 s. The same figures go
/// to a progress.json (atomically, when due) for whoever watches the run (`talus sweep`).
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "core/types.hpp"

namespace talus {

class ProgressLine {
 public:
  /// `enabled`: print on stderr; `json_path` (may be empty): where to keep progress.json.
  ProgressLine(bool enabled, std::filesystem::path json_path = {});
  /// Restarts the steps-per-second count at `step` (after a warm-up, at a new stage).
  void restart(std::int64_t step);
  /// Prints when due. `steps_left` sets the ETA (negative: unknown); `label` precedes the time
  /// (a stage name, or empty); `extra` follows the ETA.
  void update(std::string_view label, Real time, std::int64_t step, std::int64_t steps_total,
              std::int64_t steps_left, std::string_view extra = {});
  /// Ends a rewritten line.
  void finish();

 private:
  using Clock = std::chrono::steady_clock;
  bool enabled_;
  std::filesystem::path json_path_;
  bool tty_;
  Clock::duration every_;
  Clock::time_point from_, last_;
  std::int64_t from_step_ = 0;
};

/// h:mm:ss, or "?" for a negative or non-finite number of seconds.
std::string format_eta(double seconds);

}  // namespace talus
