// Fuzz target: the checkpoint reader (core/binary_io's BinaryReader, System::resume and the
// loaders it calls, through scenario/checkpoint's read_checkpoint) into a System built from
// tests/data/pour.toml made small (kOverrides), as `talus run --resume` builds one from the run's
// config.resolved.toml. The seed corpus holds a real checkpoint of that run (fuzz/README.md).
//
// Every section carries an XXH3 checksum, so nearly every mutation would be refused at the first
// section; the target first recomputes the checksum of each section it can frame, so that the
// mutations reach the loaders behind it (a refused checksum is a one-line test of its own,
// tests/engine/test_system_state.cpp). A state the reader accepts must be one the step can run
// from: the target then advances it a few steps, where a bad index the loaders let through would
// show (ASan, UBSan), and where only talus errors (InstabilityError: a state that blows up) may
// stop it.
#include <omp.h>

#include <cstring>
#include <memory>

#include "core/binary_io.hpp"
#include "core/error.hpp"
#include "fuzz_common.hpp"
#include "io/config.hpp"
#include "scenario/build.hpp"
#include "scenario/checkpoint.hpp"

namespace {

const std::vector<std::string> kOverrides = {"insert.bed.count=24", "insert.cloud.count=8"};

// The System of that configuration, built once: build_system's contact-time estimates take most
// of a build. Each input resumes a fresh System made of its parts (box, contact table, walls,
// gravity, settings: all that resume does not replace), so that nothing of one input's state can
// reach the next one's.
const talus::System& prototype() {
  static const std::unique_ptr<talus::System> sys =
      talus::build_system(
          talus::config::load_config_file(TALUS_SOURCE_DIR "/tests/data/pour.toml", kOverrides))
          .system;
  return *sys;
}

// The frame of binary_io.hpp: "TALUSCKP", u32 version, then [u32 name length][name][u64 payload
// length][u64 checksum][payload] per section. Stops at the first frame that does not fit.
void fix_checksums(std::string& bytes) {
  std::size_t at = 8 + 4;
  auto fits = [&](std::size_t n) { return at <= bytes.size() && bytes.size() - at >= n; };
  while (fits(4)) {
    std::uint32_t name_size = 0;
    std::memcpy(&name_size, bytes.data() + at, 4);
    at += 4;
    if (!fits(name_size)) return;
    at += name_size;
    if (!fits(16)) return;
    std::uint64_t size = 0;
    std::memcpy(&size, bytes.data() + at, 8);
    if (bytes.size() - at - 16 < size) return;
    const std::uint64_t sum = talus::checksum64(std::string_view(bytes).substr(at + 16, size));
    std::memcpy(bytes.data() + at + 8, &sum, 8);
    at += 16 + size;
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  omp_set_num_threads(1);  // one thread: the same path each run, and no thread pool under ASan
  prototype();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(talus::fuzz::as_text(data, size));
  fix_checksums(bytes);
  const auto file = talus::fuzz::scratch_file(bytes, "checkpoint.bin");
  const talus::System& p = prototype();
  talus::System sys(p.box(), p.contacts(), p.walls(), p.gravity(), p.settings());
  try {
    talus::read_checkpoint(file, sys);
  } catch (const talus::InputError& e) {
    talus::fuzz::refused(e);
    return 0;
  }
  try {
    sys.advance(3);
  } catch (const talus::InstabilityError&) {
  }
  return 0;
}
