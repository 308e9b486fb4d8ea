#pragma once
/// gnuplot, driven without a shell: the one place talus starts it (the flume's pictures, the
/// study report's figures). Text from configurations, case names or paths reaches it only inside
/// gnuplot_string literals, where gnuplot substitutes no command and no macro, and paths only as
/// argument vectors, where no shell reads them.
#include <filesystem>
#include <string>
#include <string_view>

namespace talus::io {

/// Any text as a gnuplot string literal: single-quoted (gnuplot runs back-quoted text as a shell
/// command and expands @macros outside single quotes only), a quote doubled (gnuplot's escape
/// inside single quotes), line breaks and other control characters as spaces (a line break would
/// end the command, and the rest would be read as another).
std::string gnuplot_string(std::string_view text);

/// Whether a `gnuplot` program is on PATH (looked up here, without a shell).
bool gnuplot_available();

/// Runs `gnuplot SCRIPT` with `dir` as its working directory, started with an argument vector
/// (posix_spawn; no shell reads any name). Its output and errors go to `log` in dir (none: to
/// /dev/null). Returns whether it ran and exited with 0.
bool run_gnuplot(const std::filesystem::path& dir, const std::string& script, const std::string& log = {});

}  // namespace talus::io
