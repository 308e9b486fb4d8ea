#pragma once
/// Checkpoints of a run: the System's whole dynamic state (System::save_state) followed by the
/// runner's own state as JSON (where each output file stood, snapshot counters, the scenario's
/// measurements so far). Written atomically to <out>/checkpoint.bin at an interval and when the
/// run is asked to stop (SIGINT, SIGTERM); `talus run --resume <out>` continues from it to the same
/// bytes an uninterrupted run writes.
#include <csignal>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "core/system.hpp"

namespace talus {

inline constexpr const char* kCheckpointFile = "checkpoint.bin";

void write_checkpoint(const std::filesystem::path& file, const System& sys, const nlohmann::json& runner);
/// Restores `sys` (built from the run's config.resolved.toml, not set up) and returns the runner
/// state. Throws Error naming the file and what is wrong with it.
nlohmann::json read_checkpoint(const std::filesystem::path& file, System& sys);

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
