// Fuzz target: the configuration loader (config::load_config_string: TOML text, then --set
// overrides, then validation). The input is TOML text, optionally followed by a NUL byte and
// overrides one a line ("simulation.duration=0.5"), so the override parser is fuzzed too.
// What it accepts must survive the round trip config.hpp promises: to_toml of it reloads to the
// same RunConfig.
#include <vector>

#include "core/error.hpp"
#include "fuzz_common.hpp"
#include "io/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes = talus::fuzz::as_text(data, size);
  const std::size_t nul = bytes.find('\0');
  std::vector<std::string> overrides;
  if (nul != std::string_view::npos) {
    std::string_view rest = bytes.substr(nul + 1);
    while (!rest.empty()) {
      const std::size_t eol = std::min(rest.find('\n'), rest.size());
      overrides.emplace_back(rest.substr(0, eol));
      rest.remove_prefix(std::min(eol + 1, rest.size()));
    }
  }
  // Relative file names (particle files, STL meshes) resolve as for a file in examples/; the
  // loader only checks that they exist (the build reads them).
  const std::string base = TALUS_SOURCE_DIR "/examples";
  talus::config::RunConfig cfg;
  try {
    cfg = talus::config::load_config_string(bytes.substr(0, nul), "fuzz.toml", base, overrides);
  } catch (const talus::InputError& e) {
    talus::fuzz::refused(e);
    return 0;
  }
  const std::string resolved = talus::config::to_toml(cfg);
  talus::config::RunConfig again;
  try {
    again = talus::config::load_config_string(resolved, "fuzz.toml", base);
  } catch (const talus::InputError& e) {
    talus::fuzz::broken(std::string("to_toml wrote a configuration that does not load: ") + e.what() +
                        "\n--- to_toml:\n" + resolved);
  }
  if (!(again == cfg)) talus::fuzz::broken("to_toml does not reload to the same configuration:\n" + resolved);
  return 0;
}
