#pragma once
// What every fuzz target shares: the input as text, a scratch file for the readers that take a
// path, and the rule that a reader may refuse its input only with talus::InputError (the CLI's
// exit code 2); any other exception escapes LLVMFuzzerTestOneInput, and libFuzzer reports it as a
// crash (std::terminate -> abort) with the input that caused it.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace talus::fuzz {

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// A file of this process's own in $TMPDIR (or /tmp), rewritten with each input: for readers that
/// only take a path. `name` keeps the extension a reader may look at.
inline std::filesystem::path scratch_file(std::string_view bytes, const std::string& name) {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::filesystem::path d =
        std::filesystem::path(tmp && *tmp ? tmp : "/tmp") / ("talus_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::filesystem::path p = dir / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write the scratch file %s\n", p.c_str());
    std::abort();
  }
  return p;
}

/// A refusal, printed when TALUS_FUZZ_VERBOSE is set (to see why a seed does not get through).
inline void refused(const std::exception& e) {
  static const bool verbose = std::getenv("TALUS_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "refused: %s\n", e.what());
}

/// An invariant of what a reader accepted does not hold: a crash for libFuzzer, with why.
[[noreturn]] inline void broken(const std::string& why) {
  std::fprintf(stderr, "fuzz: accepted input breaks an invariant: %s\n", why.c_str());
  std::abort();
}

}  // namespace talus::fuzz
