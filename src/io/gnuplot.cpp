#include "io/gnuplot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <vector>

#include "core/log.hpp"
#include "io/atomic_file.hpp"

extern char** environ;

namespace talus::io {

namespace fs = std::filesystem;

std::string gnuplot_string(std::string_view text) {
  std::string out = "'";
  for (const char c : text) {
    if (c == '\'')
      out += "''";
    else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      out += ' ';
    else
      out += c;
  }
  return out + "'";
}

namespace {

/// gnuplot's path on PATH, or empty.
std::string find_gnuplot() {
  const char* path = std::getenv("PATH");
  std::string_view dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  while (true) {
    const auto colon = dirs.find(':');
    const std::string_view dir = dirs.substr(0, colon);
    const fs::path candidate = fs::path(dir.empty() ? "." : std::string(dir)) / "gnuplot";
    // (absolute: the child starts in the figures' folder, where a relative PATH entry means another place)
    if (::access(candidate.c_str(), X_OK) == 0 && fs::is_regular_file(candidate))
      return fs::absolute(candidate).string();
    if (colon == std::string_view::npos) return {};
    dirs.remove_prefix(colon + 1);
  }
}

/// Runs `program SCRIPT` in `dir`, its output and errors to `log` there; whether it exited with 0.
bool run_gnuplot(const std::string& program, const fs::path& dir, const std::string& script,
                 const std::string& log) {
  // (a script name that begins with '-' would be read as an option)
  std::string arg = script.starts_with('-') ? "./" + script : script;
  std::string name = "gnuplot";
  std::vector<char*> argv{name.data(), arg.data(), nullptr};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  // the child's own working directory (glibc 2.29 and later): the script's relative names
  // (data, output) are dir's, and this process's directory is left alone. The file actions run
  // in order, so the log opens after the chdir: by its name in dir, not by a path relative to
  // this process's directory (a relative `talus report runs/study` once lost every figure so).
  const std::string where = fs::absolute(dir).string();
  posix_spawn_file_actions_addchdir_np(&actions, where.c_str());
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return false;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

}  // namespace

bool gnuplot_available() { return !find_gnuplot().empty(); }

bool draw_with_gnuplot(const fs::path& dir, const std::string& stem, const std::string& script,
                       const std::vector<std::string>& outputs) {
  if (!writes_files()) return true;  // another rank draws them (over MPI ranks: rank 0)
  const std::string gp = stem + ".gp", log_name = stem + ".log";
  write_file_atomic(dir / gp, script);
  std::error_code ec;
  for (const std::string& o : outputs) fs::remove(dir / o, ec);
  const std::string program = find_gnuplot();
  if (program.empty()) {
    static std::atomic<bool> warned = false;
    if (!warned.exchange(true))
      log::warn(
          "gnuplot not found: pictures are not drawn; their data and scripts are in {} (install gnuplot-nox, "
          "then run `gnuplot {}` there)",
          dir.string(), gp);
    return false;
  }
  const bool ran = run_gnuplot(program, dir, gp, log_name);
  const bool made = std::all_of(outputs.begin(), outputs.end(),
                                [&](const std::string& o) { return fs::exists(dir / o, ec); });
  if (!ran || !made) {
    log::warn("gnuplot failed on {} (see {} there; the script and its data are kept)", (dir / gp).string(),
              log_name);
    return false;
  }
  fs::remove(dir / log_name, ec);
  return true;
}

}  // namespace talus::io
