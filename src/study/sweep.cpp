#include "study/sweep.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <deque>
#include <map>
#include <optional>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/timers.hpp"
#include "io/atomic_file.hpp"
#include "scenario/checkpoint.hpp"
#include "scenario/progress.hpp"
#include "study/case_files.hpp"

namespace talus::study {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {


std::string read_or_empty(const fs::path& p) {
  std::error_code ec;
  if (!fs::exists(p, ec)) return {};
  try {
    return io::read_file(p);
  } catch (const std::exception&) {
    return {};
  }
}


struct Job {
  std::size_t index;
  pid_t pid = -1;
  std::chrono::steady_clock::time_point started;
};

const char* state_name(CaseState s) {
  switch (s) {
    case CaseState::pending: return "pending";
    case CaseState::running: return "running";
    case CaseState::done: return "done";
    case CaseState::failed: return "failed";
    case CaseState::stopped: return "stopped";
  }
  return "?";
}

// Progress of a running case from the progress.json its runner keeps (simulated time, end, ETA).
std::string progress_of(const fs::path& dir) {
  const json p = read_json_or_null(dir / "progress.json");
  if (!p.is_object() || !p.contains("time_s") || !p.contains("end_time_s")) return "";
  const double t = p["time_s"].get<double>(), end = p["end_time_s"].get<double>();
  std::string out = fmt::format("t = {:.3f}/{:.3f} s", t, end);
  if (p.contains("stage")) out += fmt::format(" [{}]", p["stage"].get<std::string>());
  if (p.contains("eta_s")) out += " ETA " + format_eta(p["eta_s"].get<double>());
  return out;
}

// The last non-empty lines of a case's log: the error a failed case reports.
std::string log_tail(const fs::path& log, std::size_t lines) {
  const std::string text = read_or_empty(log);
  std::vector<std::string> all;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t nl = text.find('\n', at);
    const std::string line = text.substr(at, nl == std::string::npos ? std::string::npos : nl - at);
    if (!line.empty() && line.find('\r') == std::string::npos) all.push_back(line);
    if (nl == std::string::npos) break;
    at = nl + 1;
  }
  std::string out;
  for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i)
    out += (out.empty() ? "" : "\n") + all[i];
  return out;
}

// fork + exec rather than posix_spawn: the child asks to receive SIGTERM when the sweep dies (a
// kill -9 of the sweep must not leave orphans writing into case folders that the next sweep
// reuses); on SIGTERM a case checkpoints and stops, and the next sweep resumes it.
pid_t spawn_case(const fs::path& talus, const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> storage{talus.string()};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw Error(fmt::format("cannot start '{}': {}", talus.string(), std::strerror(errno)));
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);  // the sweep died before the request took effect
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// Whether a case ended by a signal from outside (SIGINT, SIGTERM, SIGHUP, SIGKILL: a user, the OOM
// killer; 130: it caught one and checkpointed): not the case's fault, the next sweep resumes it
// from its checkpoint or restarts it.
bool stopped_from_outside(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status) == 130;
  if (!WIFSIGNALED(status)) return false;
  const int sig = WTERMSIG(status);
  return sig == SIGKILL || sig == SIGTERM || sig == SIGINT || sig == SIGHUP;
}

// An exclusive lock on DIR/sweep.lock for as long as the sweep or any case it started lives: the
// descriptor is not close-on-exec, so every case inherits it. A second sweep of the folder waits
// for it: the cases of a killed sweep get SIGTERM and are still writing their checkpoints when the
// same command is given again at once, and must not find their folders half written.
class SweepLock {
 public:
  SweepLock(const fs::path& out, bool progress) {
    const fs::path file = out / "sweep.lock";
    fd_ = open(file.c_str(), O_RDWR | O_CREAT, 0644);  // NOLINT: inherited by the cases on purpose
    if (fd_ < 0) throw Error(fmt::format("cannot open {}: {}", file.string(), std::strerror(errno)));
    if (flock(fd_, LOCK_EX | LOCK_NB) == 0) return;
    if (errno != EWOULDBLOCK) fail(file);
    if (progress)
      fmt::print(stderr, "waiting for another sweep of {} (or the cases of one that was stopped) to end\n",
                 out.string());
    while (flock(fd_, LOCK_EX) != 0)
      if (errno != EINTR) fail(file);
  }
  ~SweepLock() { close(fd_); }
  SweepLock(const SweepLock&) = delete;
  SweepLock& operator=(const SweepLock&) = delete;

 private:
  [[noreturn]] void fail(const fs::path& file) {
    const int err = errno;
    close(fd_);
    throw Error(fmt::format("cannot lock {}: {}", file.string(), std::strerror(err)));
  }
  int fd_ = -1;
};

}  // namespace

CaseState case_state(const fs::path& dir, const std::string& case_toml) {
  if (read_or_empty(dir / "case.toml") != case_toml) return CaseState::pending;  // new or changed
  const json summary = read_json_or_null(dir / "summary.json");
  if (summary.is_object() && summary.value("status", "") == "completed") return CaseState::done;
  if (summary.is_object() && summary.value("status", "") == "failed") return CaseState::failed;
  if (fs::exists(dir / "failed.json")) return CaseState::failed;
  if (fs::exists(dir / "checkpoint.bin")) return CaseState::stopped;
  return CaseState::pending;
}

std::string fill_signature(const config::RunConfig& cfg) {
  config::RunConfig c = cfg;
  if (!c.flume) return {};
  const config::Flume defaults{};
  config::Flume& f = *c.flume;
  f.barrier_height = defaults.barrier_height;
  f.barrier_orientation = defaults.barrier_orientation;
  f.deflector_angle_deg.reset();
  f.deflector_length.reset();
  f.deflector_horizontal_length.reset();
  f.effective_height.reset();
  f.gate_to_barrier = defaults.gate_to_barrier;
  f.channel_after_barrier = defaults.channel_after_barrier;
  f.slope_deg = defaults.slope_deg;
  f.tilt_duration = defaults.tilt_duration;
  f.tilt_hold = defaults.tilt_hold;
  f.run_after_impact = defaults.run_after_impact;
  f.max_flow_time = defaults.max_flow_time;
  f.flow_duration.reset();
  f.region_u_length.reset();
  f.region_u_offset = defaults.region_u_offset;
  f.region_d_length.reset();
  f.region_d_offset = defaults.region_d_offset;
  f.front_fraction = defaults.front_fraction;
  f.depth_solid_fraction = defaults.depth_solid_fraction;
  f.deadzone_speed = defaults.deadzone_speed;
  f.deadzone_times.clear();
  f.picture_times.clear();
  f.plots = defaults.plots;
  c.output = config::Output{};
  return config::to_toml(c);
}

SweepResult run_sweep(Study study, const SweepOptions& opt) {
  std::vector<config::RunConfig> configs = resolve_cases(study);  // refuses bad cases first
  const int cores = opt.cores > 0 ? opt.cores : std::max(1u, std::thread::hardware_concurrency());
  const int jobs = std::max(1, std::min<int>(opt.jobs > 0 ? opt.jobs : study.jobs,
                                             static_cast<int>(study.cases.size())));
  const int threads = std::max(1, cores / jobs);  // fill the machine, never oversubscribe it
  const std::size_t n = study.cases.size();

  // One settled hopper per fill signature: its first case settles, the rest wait and reuse it.
  std::vector<std::optional<std::size_t>> wait_for(n);
  if (study.share_settled_state) {
    std::map<std::string, std::size_t> leader;
    for (std::size_t i = 0; i < n; ++i) {
      if (!configs[i].flume || !configs[i].flume->settled_state.empty()) continue;
      const auto [it, first] = leader.emplace(fill_signature(configs[i]), i);
      if (first) continue;
      wait_for[i] = it->second;
      configs[i].flume->settled_state =
          fs::absolute(opt.out / "cases" / study.cases[it->second].name / "settled_state.csv").lexically_normal().string();
    }
  }
  auto settled = [&](std::size_t leader) {
    return fs::exists(opt.out / "cases" / study.cases[leader].name / "settled_state.json");
  };

  fs::create_directories(opt.out / "cases");
  const SweepLock lock(opt.out, opt.progress);  // before any case folder is read
  json plan = json::array();
  std::vector<std::string> tomls(n);
  std::vector<CaseState> state(n);
  std::vector<std::string> note(n);
  SweepResult result;
  for (std::size_t i = 0; i < n; ++i) {
    const Case& c = study.cases[i];
    tomls[i] = config::to_toml(configs[i]);
    const fs::path dir = opt.out / "cases" / c.name;
    state[i] = case_state(dir, tomls[i]);
    if (state[i] == CaseState::failed && opt.retry_failed) state[i] = CaseState::pending;
    if (state[i] == CaseState::pending) {
      // A fresh start: nothing of an older, unfinished or changed run may be mistaken for this one.
      std::error_code ec;
      fs::remove_all(dir, ec);
      fs::create_directories(dir);
      io::write_file_atomic(dir / "case.toml", tomls[i]);
    }
    if (state[i] == CaseState::done) ++result.skipped;
    plan.push_back({{"name", c.name}, {"role", c.role}, {"control_of", c.control_of}, {"controls", c.controls},
                    {"overrides", c.derived ? std::vector<std::string>{} : case_overrides(study, c)},
                    {"settled_state_from", wait_for[i] ? study.cases[*wait_for[i]].name : std::string()}});
  }
  io::write_file_atomic(opt.out / "study.json",
                        json{{"name", study.name}, {"source", study.source.string()},
                             {"base", study.base.string()}, {"cases", plan}}
                            .dump(2) + "\n");

  const StopRequest stop_request;  // SIGINT/SIGTERM: stop starting cases, ask the running ones to checkpoint

  std::deque<std::size_t> queue;
  for (std::size_t i = 0; i < n; ++i)
    if (state[i] == CaseState::pending || state[i] == CaseState::stopped) queue.push_back(i);
  std::vector<Job> running;
  bool signalled = false;
  const bool tty = isatty(STDERR_FILENO) != 0;
  auto last_table = std::chrono::steady_clock::now() - std::chrono::hours(1);
  auto print_table = [&](bool force) {
    if (!opt.progress) return;
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last_table < std::chrono::seconds(tty ? 5 : 60)) return;
    last_table = now;
    fmt::print(stderr, "\n{:<28} {:<8} {}\n", "case", "state", "progress");
    for (std::size_t i = 0; i < n; ++i) {
      const fs::path dir = opt.out / "cases" / study.cases[i].name;
      const std::string extra = state[i] == CaseState::running ? progress_of(dir) : note[i];
      fmt::print(stderr, "{:<28} {:<8} {}\n", study.cases[i].name, state_name(state[i]), extra);
    }
  };
  if (opt.progress)
    fmt::print(stderr, "study {}: {} cases ({} already done), {} at a time, {} thread(s) each\n", study.name, n,
               result.skipped, jobs, threads);

  while ((!queue.empty() && !StopRequest::requested()) || !running.empty()) {
    // Start what can start: a case that reuses a settled hopper waits for it (or fails with its
    // leader, or is left to the next sweep with its leader when that one was killed).
    for (auto q = queue.begin(); !StopRequest::requested() && static_cast<int>(running.size()) < jobs && q != queue.end();) {
      const std::size_t i = *q;
      if (wait_for[i] && !settled(*wait_for[i])) {
        const std::size_t leader = *wait_for[i];
        const CaseState ls = state[leader];
        if (ls == CaseState::running || std::find(queue.begin(), queue.end(), leader) != queue.end()) {
          ++q;
          continue;
        }
        if (ls == CaseState::pending || ls == CaseState::stopped) {  // stopped or killed from outside
          ++result.stopped;
          note[i] = fmt::format("not started: its settled hopper comes from {}, which was stopped",
                                study.cases[leader].name);
          q = queue.erase(q);
          continue;
        }
        state[i] = CaseState::failed;
        ++result.failed;
        note[i] = fmt::format("its settled hopper comes from {}, which ended {} without one",
                              study.cases[*wait_for[i]].name, state_name(ls));
        io::write_file_atomic(opt.out / "cases" / study.cases[i].name / "failed.json",
                              json{{"exit_code", nullptr}, {"error", note[i]}}.dump(2) + "\n");
        q = queue.erase(q);
        continue;
      }
      q = queue.erase(q);
      const fs::path dir = opt.out / "cases" / study.cases[i].name;
      std::vector<std::string> args{"-q", "run"};
      if (state[i] == CaseState::stopped)
        args.insert(args.end(), {"--resume", dir.string()});
      else
        // a fresh start into the folder emptied above (or left by a case killed before its first
        // checkpoint): whatever a killed run left there is replaced, not refused
        args.insert(args.end(), {(dir / "case.toml").string(), "--out", dir.string(), "--force"});
      args.insert(args.end(), {"--threads", std::to_string(threads)});
      running.push_back({i, spawn_case(opt.talus, args, dir / "log.txt"), std::chrono::steady_clock::now()});
      state[i] = CaseState::running;
      if (opt.progress) fmt::print(stderr, "started {}\n", study.cases[i].name);
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      for (std::size_t r = 0; r < running.size(); ++r) {
        if (running[r].pid != pid) continue;
        const std::size_t i = running[r].index;
        const fs::path dir = opt.out / "cases" / study.cases[i].name;
        const double secs = seconds_since(running[r].started);
        const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        state[i] = case_state(dir, tomls[i]);
        if (state[i] == CaseState::done) {  // its summary says completed, whatever came after it
          ++result.done;
          note[i] = fmt::format("{:.0f} s", secs);
        } else if (state[i] == CaseState::stopped && StopRequest::requested()) {
          ++result.stopped;
          note[i] = "stopped (checkpoint kept)";
        } else if (stopped_from_outside(status) &&
                   (state[i] == CaseState::stopped || state[i] == CaseState::pending)) {
          ++result.stopped;
          note[i] = fmt::format("{}: the next sweep {} it",
                                WIFSIGNALED(status) ? fmt::format("killed by signal {}", WTERMSIG(status))
                                                    : std::string("stopped by a signal"),
                                state[i] == CaseState::stopped ? "resumes" : "restarts");
        } else {
          state[i] = CaseState::failed;
          ++result.failed;
          const std::string why = log_tail(dir / "log.txt", 3);
          note[i] = fmt::format("exit {}: {}", code, why.substr(0, why.find('\n')));
          io::write_file_atomic(dir / "failed.json",
                                json{{"exit_code", code}, {"error", why}, {"wall_time_s", secs}}.dump(2) + "\n");
        }
        if (opt.progress) fmt::print(stderr, "{} {}: {}\n", study.cases[i].name, state_name(state[i]), note[i]);
        running.erase(running.begin() + static_cast<std::ptrdiff_t>(r));
        break;
      }
      continue;
    }
    if (StopRequest::requested() && !signalled) {
      // Ask every case to checkpoint and stop (the runner does on SIGTERM), then wait for them.
      for (const Job& j : running) kill(j.pid, SIGTERM);
      signalled = true;
    }
    print_table(false);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  for (const std::size_t i : queue) {  // stopped by a signal before they could start
    ++result.stopped;
    note[i] = "not started: the sweep was stopped";
  }
  for (std::size_t i = 0; i < n; ++i)
    if (state[i] == CaseState::failed && note[i].empty()) {
      ++result.failed;
      note[i] = "failed in an earlier sweep (--retry-failed runs it again)";
    }
  print_table(true);
  return result;
}

}  // namespace talus::study
