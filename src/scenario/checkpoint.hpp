#pragma once
/// Checkpoints of a run: the runner's own state as JSON (where each output file stood, snapshot
/// counters, the scenario's measurements so far), the System's whole dynamic state
/// (System::save_state), then the scenario's sections for what JSON does not carry exactly (NaN,
/// per-particle arrays; none for a plain run). Every section is checksummed and every index
/// checked on reading (core/binary_io.hpp): a damaged file is refused (InputError, exit code 2)
/// naming the section. The runner's JSON comes first so that a runner with several systems (the
/// flume) can read it and build the right System before restoring it. Written whole to a
/// temporary, synced and renamed onto <out>/checkpoint.bin (the last one stays until then) at an
/// interval and when the run is asked to stop (SIGINT, SIGTERM); `talus run --resume <out>`
/// continues from it to the same bytes an uninterrupted run writes.
#include <chrono>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "core/binary_io.hpp"
#include "engine/system.hpp"

namespace talus {

inline constexpr const char* kCheckpointFile = "checkpoint.bin";

/// Writes the checkpoint; `scenario` (when given) writes the scenario's own sections, after the
/// System's.
void write_checkpoint(const std::filesystem::path& file, const System& sys, const nlohmann::json& runner,
                      const std::function<void(BinaryWriter&)>& scenario = {});
/// Restores `sys` (built from the run's config.resolved.toml, not set up) and returns the runner
/// state; `scenario` (when given) reads the scenario's sections, with `sys` restored. Throws
/// InputError naming the file, the section and what is wrong with it.
nlohmann::json read_checkpoint(const std::filesystem::path& file, System& sys,
                               const std::function<void(BinaryReader&)>& scenario = {});
/// The runner state alone, to learn which System to build before read_checkpoint.
nlohmann::json read_checkpoint_runner(const std::filesystem::path& file);

/// <out_dir>/checkpoint.bin for `talus run --resume`; throws ConfigError when there is none,
/// saying what summary.json says of the run instead.
std::filesystem::path checkpoint_to_resume(const std::filesystem::path& out_dir);
/// Whether a periodic checkpoint is due: more than `every_s` wall seconds (0: never) since the
/// last one (or since construction).
class CheckpointClock {
 public:
  explicit CheckpointClock(double every_s) : every_s_(every_s), last_(std::chrono::steady_clock::now()) {}
  bool due() const {
    return every_s_ > 0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - last_).count() > every_s_;
  }
  void reset() { last_ = std::chrono::steady_clock::now(); }

 private:
  double every_s_;
  std::chrono::steady_clock::time_point last_;
};
/// The message of a run stopped by a signal: where, and the command that continues it.
std::string stopped_message(std::int64_t step, double time, const std::filesystem::path& out_dir);

/// SIGINT and SIGTERM set a flag instead of killing the process while a run is in progress; the
/// runner checks it between chunks of steps, checkpoints and stops. Restores the old handlers
/// when destroyed.
class StopRequest {
 public:
  StopRequest();
  ~StopRequest();
  StopRequest(const StopRequest&) = delete;
  StopRequest& operator=(const StopRequest&) = delete;
  static bool requested();
  static int signal_number();
};

}  // namespace talus
