#include "scenario/progress.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "io/atomic_file.hpp"

namespace talus {

std::string format_eta(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const auto s = static_cast<long>(seconds);
  return fmt::format("{}:{:02d}:{:02d}", s / 3600, (s / 60) % 60, s % 60);
}

ProgressLine::ProgressLine(bool enabled, std::filesystem::path json_path)
    : enabled_(enabled),
      json_path_(std::move(json_path)),
      tty_(isatty(STDERR_FILENO) != 0),
      every_(tty_ ? std::chrono::seconds(2) : std::chrono::seconds(10)),
      from_(Clock::now()),
      last_(from_) {}

void ProgressLine::restart(std::int64_t step) {
  from_ = Clock::now();
  from_step_ = step;
}

void ProgressLine::update(std::string_view label, Real time, std::int64_t step, std::int64_t steps_total,
                          std::int64_t steps_left, std::string_view extra) {
  if (!enabled_ && json_path_.empty()) return;
  const auto now = Clock::now();
  if (now - last_ <= every_) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - from_).count();
  const double rate = static_cast<double>(step - from_step_) / elapsed;
  const double left = steps_left < 0 ? -1.0 : static_cast<double>(steps_left) / rate;
  const std::string eta = format_eta(left);
  if (!json_path_.empty()) {
    const Real end_time = steps_left < 0 ? time
                                         : time * static_cast<double>(step + steps_left) /
                                               static_cast<double>(std::max<std::int64_t>(step, 1));
    nlohmann::json j{{"stage", std::string(label)},
                     {"time_s", time},
                     {"step", step},
                     {"steps", steps_total},
                     {"steps_per_s", std::isfinite(rate) ? rate : 0.0},
                     {"end_time_s", end_time}};
    if (std::isfinite(left) && left >= 0) j["eta_s"] = left;
    io::write_file_atomic(json_path_, j.dump() + "\n");
  }
  if (!enabled_) return;
  fmt::print(stderr, "{}{}{}t = {:.4f} s  step {}/{}  {:.0f} steps/s  ETA {}{}{}", tty_ ? "\r" : "", label,
             label.empty() ? "  " : "  ", time, step, steps_total, rate, eta, extra, tty_ ? "   " : "\n");
}

void ProgressLine::finish() {
  if (enabled_ && tty_) fmt::print(stderr, "\n");
}

}  // namespace talus
