// Fuzz target: the study file reader of `talus sweep` (study::load_study: [study], [[case]],
// [grid]); it takes a path, so each input is written to a scratch file first. The base case it
// names is not read here (resolve_cases does that).
#include "core/error.hpp"
#include "fuzz_common.hpp"
#include "study/study.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = talus::fuzz::scratch_file(talus::fuzz::as_text(data, size), "study.toml");
  try {
    const talus::study::Study s = talus::study::load_study(file.string());
    if (s.cases.empty()) talus::fuzz::broken("a study without cases");
  } catch (const talus::InputError& e) {
    talus::fuzz::refused(e);
  }
  return 0;
}
