#include "core/log.hpp"

namespace talus::log {
namespace {
Level g_level = Level::info;
}
Level level() { return g_level; }
void set_level(Level l) { g_level = l; }
}  // namespace talus::log
