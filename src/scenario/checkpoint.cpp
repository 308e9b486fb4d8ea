#include "scenario/checkpoint.hpp"

#include <fmt/format.h>

#include "core/binary_io.hpp"
#include "core/error.hpp"
#include "core/input_file.hpp"
#include "io/atomic_file.hpp"

namespace talus {

void write_checkpoint(const std::filesystem::path& file, const System& sys, const nlohmann::json& runner,
                      const std::function<void(BinaryWriter&)>& scenario) {
  BinaryWriter w;
  w.section("runner");
  w.string(runner.dump());
  sys.save_state(w);
  if (scenario) scenario(w);
  // written whole to a temporary, synced and renamed over the last one: the last good checkpoint
  // stays until this one is complete on disk
  io::write_file_atomic(file, w.finish());
}

namespace {

nlohmann::json read_runner(BinaryReader& r) {
  r.section("runner");
  auto runner = nlohmann::json::parse(r.string(), nullptr, /*allow_exceptions=*/false);
  if (runner.is_discarded() || !runner.is_object()) r.fail("the runner state is not a JSON object");
  return runner;
}

// read_input_file refuses what is not a regular file or is larger than a data file may be.
BinaryReader open_checkpoint(const std::filesystem::path& file) {
  return BinaryReader(read_input_file(file, "checkpoint", kMaxDataInputBytes), file.string());
}

}  // namespace

nlohmann::json read_checkpoint(const std::filesystem::path& file, System& sys,
                               const std::function<void(BinaryReader&)>& scenario) {
  BinaryReader r = open_checkpoint(file);
  nlohmann::json runner = read_runner(r);
  sys.resume(r);
  if (scenario) scenario(r);
  r.finish();
  return runner;
}

nlohmann::json read_checkpoint_runner(const std::filesystem::path& file) {
  BinaryReader r = open_checkpoint(file);
  return read_runner(r);
}

std::filesystem::path checkpoint_to_resume(const std::filesystem::path& out_dir) {
  const std::filesystem::path file = out_dir / kCheckpointFile;
  if (std::filesystem::exists(file)) return file;
  std::string status = "no summary.json either";
  try {
    status = "its summary.json says status \"" +
             nlohmann::json::parse(io::read_file(out_dir / "summary.json")).value("status", "?") + "\"";
  } catch (const std::exception&) {
  }
  throw ConfigError(fmt::format("--resume {}: there is no {} to continue from ({})", out_dir.string(),
                                kCheckpointFile, status));
}

std::string stopped_message(std::int64_t step, double time, const std::filesystem::path& out_dir) {
  return fmt::format("stopped by signal {} at step {} (t = {:.6g} s); continue with: talus run --resume {}",
                     StopRequest::signal_number(), step, time, out_dir.string());
}

namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_stop(int sig) { g_signal = sig; }
struct sigaction g_old_int {
}, g_old_term{};
}  // namespace

StopRequest::StopRequest() {
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = on_stop;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

StopRequest::~StopRequest() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

bool StopRequest::requested() { return g_signal != 0; }
int StopRequest::signal_number() { return g_signal; }

}  // namespace talus
