#include "core/log.hpp"

namespace talus::log {
namespace {
Level g_level = Level::info;
}
Level level() { return g_level; }
void set_level(Level l) { g_level = l; }
}  // namespace talus::log

#include <cstdlib>

#include "core/parallel.hpp"

namespace talus {
std::size_t& parallel_min_items() {
  // TALUS_PARALLEL_MIN_ITEMS tunes the threshold (results do not depend on it).
  static std::size_t n = [] {
    const char* env = std::getenv("TALUS_PARALLEL_MIN_ITEMS");
    return env ? static_cast<std::size_t>(std::strtoull(env, nullptr, 10)) : std::size_t{2048};
  }();
  return n;
}
}  // namespace talus
