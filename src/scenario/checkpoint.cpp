#include "scenario/checkpoint.hpp"

#include <fstream>
#include <sstream>

#include "core/binary_io.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace talus {

void write_checkpoint(const std::filesystem::path& file, const System& sys, const nlohmann::json& runner) {
  std::ostringstream out(std::ios::binary);
  BinaryWriter w(out);
  sys.save_state(w);
  w.string(runner.dump());
  io::write_file_atomic(file, out.str());
}

nlohmann::json read_checkpoint(const std::filesystem::path& file, System& sys) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error("cannot read checkpoint " + file.string() + " (expected the file a stopped run wrote)");
  BinaryReader r(in, file.string());
  sys.resume(r);
  auto runner = nlohmann::json::parse(r.string(), nullptr, /*allow_exceptions=*/false);
  if (runner.is_discarded() || !runner.is_object()) r.fail("the runner state is not a JSON object");
  return runner;
}

namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_stop(int sig) { g_signal = sig; }
struct sigaction g_old_int {}, g_old_term {};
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
