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
#include <cstddef>
#include <cstring>
#include <deque>
#include <map>
#include <optional>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/field_count.hpp"
#include "core/log.hpp"
#include "core/timers.hpp"
#include "io/atomic_file.hpp"
#include "scenario/checkpoint.hpp"
#include "scenario/progress.hpp"
#include "study/case_files.hpp"
#include "study/program_args.hpp"
#include "study/sweep_plan.hpp"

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
  ProgramArgs argv(talus, args);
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
    execv(argv.argv()[0], argv.argv());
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

constexpr std::size_t listed_flume_fields() {
  std::size_t n = 0;
  for_each_flume_field([&](auto, FillRole) { ++n; });
  return n;
}

static_assert(aggregate_member_count<config::Flume>() == listed_flume_fields(),
              "config::Flume has a field that for_each_flume_field (src/study/sweep.hpp) does not list: "
              "add it there, saying whether it decides the settled hopper that cases share");

// A case folder's summary status: "completed", "failed", or empty where it has none.
std::string summary_status(const fs::path& dir) {
  const json summary = read_json_or_null(dir / "summary.json");
  return summary.is_object() ? summary.value("status", "") : std::string();
}

}  // namespace

CaseState case_state(const fs::path& dir, const std::string& case_toml) {
  if (read_or_empty(dir / "case.toml") != case_toml) return CaseState::pending;  // new or changed
  const std::string status = summary_status(dir);
  if (status == "completed") return CaseState::done;
  if (status == "failed") return CaseState::failed;
  if (fs::exists(dir / "failed.json")) return CaseState::failed;
  if (fs::exists(dir / "checkpoint.bin")) return CaseState::stopped;
  return CaseState::pending;
}

std::string fill_signature(const config::RunConfig& cfg) {
  if (!cfg.flume) return {};
  config::RunConfig c = cfg;
  const config::Flume defaults{};
  for_each_flume_field([&](auto field, FillRole role) {
    if (role == FillRole::ignored) (*c.flume).*field = defaults.*field;
  });
  c.output = config::Output{};
  return config::to_toml(c);
}

namespace {

// One sweep of a study: its cases with their configurations and states, the queue of cases to
// start and the jobs running. The steps of run_sweep, in order: the constructor (refuses bad cases
// first), share_settled_hoppers, prepare_case_folders (under the sweep's lock), run, finish.
class Sweep {
 public:
  Sweep(SweepPlan plan, const SweepOptions& opt)
      : plan_(std::move(plan)),
        study_(plan_.study),
        opt_(opt),
        n_(plan_.size()),
        jobs_(std::max(1, std::min<int>(opt.jobs > 0 ? opt.jobs : study_.jobs, static_cast<int>(n_)))),
        threads_(std::max(1, cores(opt) / jobs_)),  // fill the machine, never oversubscribe it
        state_(n_),
        note_(n_) {}

  void prepare_case_folders();
  void run();
  SweepResult finish();

 private:
  static int cores(const SweepOptions& opt) {
    return opt.cores > 0 ? opt.cores : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  }
  fs::path case_dir(std::size_t i) const { return plan_.case_dir(i); }
  bool settled(std::size_t leader) const { return plan_.settled(leader); }
  void print_table(bool force);
  void start_ready_cases();
  bool keeps_waiting(std::size_t i);
  void start_case(std::size_t i);
  void reap(pid_t pid, int status);
  void record_end(std::size_t i, int status, double secs);

  SweepPlan plan_;
  const Study& study_;
  const SweepOptions& opt_;
  std::size_t n_;
  int jobs_;
  int threads_;
  std::vector<CaseState> state_;
  std::vector<std::string> note_;  // what the table and the messages say of it
  SweepResult result_;
  std::deque<std::size_t> queue_;
  std::vector<Job> running_;
  bool signalled_ = false;
  const bool tty_ = isatty(STDERR_FILENO) != 0;
  std::chrono::steady_clock::time_point last_table_ =
      std::chrono::steady_clock::now() - std::chrono::hours(1);
};

// Each case's state from its folder (a pending one starts over in an emptied folder), the queue
// of cases to run, and study.json.
void Sweep::prepare_case_folders() {
  for (std::size_t i = 0; i < n_; ++i) {
    state_[i] = prepare_case_folder(plan_, i, opt_.retry_failed);
    if (state_[i] == CaseState::done) ++result_.skipped;
  }
  io::write_file_atomic(opt_.out / "study.json", plan_.plan_json());
  for (std::size_t i = 0; i < n_; ++i)
    if (state_[i] == CaseState::pending || state_[i] == CaseState::stopped) queue_.push_back(i);
}

// The status table on stderr, at most every 5 s on a terminal (60 s otherwise) unless forced.
void Sweep::print_table(bool force) {
  if (!opt_.progress) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_table_ < std::chrono::seconds(tty_ ? 5 : 60)) return;
  last_table_ = now;
  fmt::print(stderr, "\n{:<28} {:<8} {}\n", "case", "state", "progress");
  for (std::size_t i = 0; i < n_; ++i) {
    const std::string extra = state_[i] == CaseState::running ? case_progress(case_dir(i)) : note_[i];
    fmt::print(stderr, "{:<28} {:<8} {}\n", study_.cases[i].name, state_name(state_[i]), extra);
  }
}

// Runs the queue until it is empty (or a stop is requested) and no case runs any more.
void Sweep::run() {
  if (opt_.progress)
    fmt::print(stderr, "study {}: {} cases ({} already done), {} at a time, {} thread(s) each\n", study_.name,
               n_, result_.skipped, jobs_, threads_);
  while ((!queue_.empty() && !StopRequest::requested()) || !running_.empty()) {
    start_ready_cases();
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      reap(pid, status);
      continue;
    }
    if (StopRequest::requested() && !signalled_) {
      // Ask every case to checkpoint and stop (the runner does on SIGTERM), then wait for them.
      for (const Job& j : running_) kill(j.pid, SIGTERM);
      signalled_ = true;
    }
    print_table(false);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
}

// Starts what can start: a case that reuses a settled hopper waits for it (or fails with its
// leader, or is left to the next sweep with its leader when that one was killed).
void Sweep::start_ready_cases() {
  for (auto q = queue_.begin();
       !StopRequest::requested() && static_cast<int>(running_.size()) < jobs_ && q != queue_.end();) {
    const std::size_t i = *q;
    if (plan_.wait_for[i] && !settled(*plan_.wait_for[i])) {
      if (keeps_waiting(i))
        ++q;
      else
        q = queue_.erase(q);
      continue;
    }
    q = queue_.erase(q);
    start_case(i);
  }
}

// Whether case i, whose leader has not settled its hopper yet, stays queued for it; if not, the
// case is noted as stopped (its leader was) or failed (its leader ended without a hopper).
bool Sweep::keeps_waiting(std::size_t i) {
  const std::size_t leader = *plan_.wait_for[i];
  const CaseState ls = state_[leader];
  if (ls == CaseState::running || std::find(queue_.begin(), queue_.end(), leader) != queue_.end())
    return true;
  if (ls == CaseState::pending || ls == CaseState::stopped) {  // stopped or killed from outside
    ++result_.stopped;
    note_[i] = fmt::format("not started: its settled hopper comes from {}, which was stopped",
                           study_.cases[leader].name);
    return false;
  }
  state_[i] = CaseState::failed;
  ++result_.failed;
  note_[i] = fmt::format("its settled hopper comes from {}, which ended {} without one",
                         study_.cases[leader].name, state_name(ls));
  io::write_file_atomic(case_dir(i) / "failed.json",
                        json{{"exit_code", nullptr}, {"error", note_[i]}}.dump(2) + "\n");
  return false;
}

// Starts case i as its own `talus run` process: resumed from its checkpoint, or fresh.
void Sweep::start_case(std::size_t i) {
  const fs::path dir = case_dir(i);
  std::vector<std::string> args{"-q", "run"};
  if (state_[i] == CaseState::stopped)
    args.insert(args.end(), {"--resume", dir.string()});
  else
    // a fresh start into the folder emptied above (or left by a case killed before its first
    // checkpoint): whatever a killed run left there is replaced, not refused
    args.insert(args.end(), {(dir / "case.toml").string(), "--out", dir.string(), "--force"});
  args.insert(args.end(), {"--threads", std::to_string(threads_)});
  running_.push_back({i, spawn_case(opt_.talus, args, dir / "log.txt"), std::chrono::steady_clock::now()});
  state_[i] = CaseState::running;
  if (opt_.progress) fmt::print(stderr, "started {}\n", study_.cases[i].name);
}

// A child process ended: records the end of the case it ran and drops its job.
void Sweep::reap(pid_t pid, int status) {
  for (std::size_t r = 0; r < running_.size(); ++r) {
    if (running_[r].pid != pid) continue;
    const std::size_t i = running_[r].index;
    record_end(i, status, seconds_since(running_[r].started));
    if (opt_.progress)
      fmt::print(stderr, "{} {}: {}\n", study_.cases[i].name, state_name(state_[i]), note_[i]);
    running_.erase(running_.begin() + static_cast<std::ptrdiff_t>(r));
    break;
  }
}

// How case i ended, from its folder and its exit status: done, stopped (the next sweep resumes or
// restarts it) or failed (failed.json says why, from the end of its log).
void Sweep::record_end(std::size_t i, int status, double secs) {
  const fs::path dir = case_dir(i);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  state_[i] = case_state(dir, plan_.tomls[i]);
  if (state_[i] == CaseState::done) {  // its summary says completed, whatever came after it
    ++result_.done;
    note_[i] = fmt::format("{:.0f} s", secs);
  } else if (state_[i] == CaseState::stopped && StopRequest::requested()) {
    ++result_.stopped;
    note_[i] = "stopped (checkpoint kept)";
  } else if (stopped_from_outside(status) &&
             (state_[i] == CaseState::stopped || state_[i] == CaseState::pending)) {
    ++result_.stopped;
    note_[i] = fmt::format("{}: the next sweep {} it",
                           WIFSIGNALED(status) ? fmt::format("killed by signal {}", WTERMSIG(status))
                                               : std::string("stopped by a signal"),
                           state_[i] == CaseState::stopped ? "resumes" : "restarts");
  } else {
    state_[i] = CaseState::failed;
    ++result_.failed;
    const std::string why = log_tail(dir / "log.txt", 3);
    note_[i] = fmt::format("exit {}: {}", code, why.substr(0, why.find('\n')));
    io::write_file_atomic(dir / "failed.json",
                          json{{"exit_code", code}, {"error", why}, {"wall_time_s", secs}}.dump(2) + "\n");
  }
}

// Counts what this sweep did not run (left in the queue by a stop, or failed in an earlier sweep)
// and prints the final table.
SweepResult Sweep::finish() {
  for (const std::size_t i : queue_) {  // stopped by a signal before they could start
    ++result_.stopped;
    note_[i] = "not started: the sweep was stopped";
  }
  for (std::size_t i = 0; i < n_; ++i)
    if (state_[i] == CaseState::failed && note_[i].empty()) {
      ++result_.failed;
      note_[i] = "failed in an earlier sweep (--retry-failed runs it again)";
    }
  print_table(true);
  return result_;
}

}  // namespace

SweepResult run_sweep(Study study, const SweepOptions& opt) {
  SweepPlan plan = plan_sweep(std::move(study), opt.out);  // refuses bad cases first
  check_study_folder(plan, false);  // another study's folder; a changed version of this one is rerun
  Sweep sweep(std::move(plan), opt);
  fs::create_directories(opt.out / "cases");
  const SweepLock lock(opt.out, opt.progress);  // before any case folder is read
  sweep.prepare_case_folders();
  const StopRequest stop_request;  // SIGINT/SIGTERM: stop starting cases, ask the running ones to checkpoint
  sweep.run();
  return sweep.finish();
}

}  // namespace talus::study
