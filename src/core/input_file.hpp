#pragma once
/// Reading a file a user named (a configuration, a particle or STL file, a study): only regular
/// files, and none larger than a stated limit, so that a directory, a device (/dev/zero) or a
/// mistyped huge file is refused at once with the path and the reason instead of read for ever.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace talus {

/// Size limits of the files read whole into memory (bytes).
inline constexpr std::uintmax_t kMaxTextInputBytes = 64ull << 20;  // configurations, studies, JSON
inline constexpr std::uintmax_t kMaxDataInputBytes = 8ull << 30;   // particle CSV, STL

/// The bytes of `path`; throws InputError naming `what` (e.g. "config file") and the path when it
/// is missing, not a regular file, larger than `max_bytes` or unreadable.
std::string read_input_file(const std::filesystem::path& path, std::string_view what,
                            std::uintmax_t max_bytes);

/// Text of an input file as a message shows it: at most `max` bytes, control and non-ASCII bytes
/// as \xNN, "... (N bytes)" after a longer text, so that a binary or huge line cannot flood or
/// garble the terminal.
std::string input_excerpt(std::string_view text, std::size_t max);

}  // namespace talus
