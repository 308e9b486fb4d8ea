#pragma once
/// When a loop is worth threading. Below a few thousand items the cost of waking the team and
/// its barriers exceeds the work (several barriers a step), so small systems stay serial; results
/// are the same either way, since every loop writes per-item results and sums in a fixed order.
#include <cstddef>

namespace talus {

/// Items from which a loop runs threaded (default 2048; tests set 0 to thread everything).
std::size_t& parallel_min_items();
inline bool threaded(std::size_t n) { return n >= parallel_min_items(); }

}  // namespace talus
