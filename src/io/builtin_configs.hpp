#pragma once
/// Configurations compiled into the binary, so a demo runs without any file.
#include <string_view>

namespace talus::config {

/// The built-in demo (`talus run` with no file): the text of examples/pile.toml, byte for byte
/// (a test compares them). Parse it with load_config_string(text, "<built-in>").
std::string_view builtin_pile_config();

}  // namespace talus::config
