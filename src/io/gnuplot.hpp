#pragma once
/// gnuplot, driven without a shell: the one place talus starts it (the flume's pictures,
/// analysis/pictures, and the study report's figures, study/report). Text from configurations, case names or
/// paths reaches it only inside gnuplot_string literals, where gnuplot substitutes no command and no macro,
/// and paths only as argument vectors, where no shell reads them.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace talus::io {

/// Any text as a gnuplot string literal: single-quoted (gnuplot runs back-quoted text as a shell
/// command and expands @macros outside single quotes only), a quote doubled (gnuplot's escape
/// inside single quotes), line breaks and other control characters as spaces (a line break would
/// end the command, and the rest would be read as another).
std::string gnuplot_string(std::string_view text);

/// Whether a `gnuplot` program is on PATH (looked up here, without a shell).
bool gnuplot_available();

/// Writes `<dir>/<stem>.gp` (atomically) and runs gnuplot on it in `dir`, started with an argument
/// vector (posix_spawn; no shell reads any name), its output and errors in `<stem>.log` (removed
/// again when the picture was made). The data the script reads must be in `dir` already; each of
/// `outputs` (file names in dir) is removed first, so an older one is never taken for new.
/// Without gnuplot it says once per process where the scripts are and how to draw them later;
/// when gnuplot fails or leaves an output out, it names the script and its log. Returns whether
/// every output exists afterwards.
bool draw_with_gnuplot(const std::filesystem::path& dir, const std::string& stem, const std::string& script,
                       const std::vector<std::string>& outputs);

}  // namespace talus::io
