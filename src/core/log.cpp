#include "core/log.hpp"

namespace talus::log {
namespace {
Level g_level = Level::info;
}
Level level() { return g_level; }
void set_level(Level l) { g_level = l; }
}  // namespace talus::log

#include "core/parallel.hpp"

namespace talus {
std::size_t& parallel_min_items() {
  static std::size_t n = 2048;
  return n;
}
}  // namespace talus
