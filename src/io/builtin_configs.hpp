#pragma once
/// Configurations compiled into the binary, so a demo runs without any file.
#include <string_view>

namespace talus::config {

/// The built-in case (`talus run` with no file): a quick look at the flume run A90-L07-H07, the
/// text of examples/quick_look.toml, byte for byte (a test compares them). Parse it with
/// load_config_string(text, "<built-in>").
std::string_view builtin_quick_look_config();

}  // namespace talus::config
