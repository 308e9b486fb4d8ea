#include "study/slurm.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pwd.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <regex>
#include <set>

#include <fmt/chrono.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "study/case_files.hpp"
#include "study/program_args.hpp"
#include "study/sweep_plan.hpp"

namespace talus::study {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::optional<fs::path> find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  for (std::size_t at = 0; at <= dirs.size();) {
    const std::size_t colon = std::min(dirs.find(':', at), dirs.size());
    const fs::path candidate = fs::path(colon == at ? "." : dirs.substr(at, colon - at)) / name;
    struct stat st {};
    if (stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(candidate.c_str(), X_OK) == 0)
      return candidate;
    at = colon + 1;
  }
  return std::nullopt;
}

std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

namespace {

struct ProgramOutput {
  int status = -1;  // the exit status (128 + the signal that ended it)
  std::string out, err;
};

// Reads both pipes to their ends, whichever writes first (a full stderr pipe must not stall it).
void drain(int out_fd, int err_fd, ProgramOutput& r) {
  pollfd fds[2] = {{out_fd, POLLIN, 0}, {err_fd, POLLIN, 0}};
  std::string* into[2] = {&r.out, &r.err};
  int open_fds = 2;
  char buf[4096];
  while (open_fds > 0) {
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = read(fds[k].fd, buf, sizeof buf);
      if (n > 0) {
        into[k]->append(buf, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        close(fds[k].fd);
        fds[k].fd = -1;
        --open_fds;
      }
    }
  }
}

// Runs `program` with `args` as its argument vector (fork and exec: no shell reads them) and
// returns its exit status, stdout and stderr.
ProgramOutput run_program(const fs::path& program, const std::vector<std::string>& args) {
  ProgramArgs argv(program, args);
  int out_pipe[2], err_pipe[2];
  if (pipe2(out_pipe, O_CLOEXEC) != 0) throw Error(fmt::format("pipe: {}", std::strerror(errno)));
  if (pipe2(err_pipe, O_CLOEXEC) != 0) throw Error(fmt::format("pipe: {}", std::strerror(errno)));
  const pid_t pid = fork();
  if (pid < 0) throw Error(fmt::format("cannot start '{}': {}", program.string(), std::strerror(errno)));
  if (pid == 0) {
    const int null_fd = open("/dev/null", O_RDONLY);
    if (null_fd >= 0) dup2(null_fd, STDIN_FILENO);
    dup2(out_pipe[1], STDOUT_FILENO);
    dup2(err_pipe[1], STDERR_FILENO);
    execv(argv.argv()[0], argv.argv());
    _exit(127);
  }
  close(out_pipe[1]);
  close(err_pipe[1]);
  ProgramOutput r;
  drain(out_pipe[0], err_pipe[0], r);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t nl = std::min(text.find('\n', at), text.size());
    if (nl > at) out.push_back(text.substr(at, nl - at));
    at = nl + 1;
  }
  return out;
}

// What Slurm says of a job's task: its state ("RUNNING", "PENDING", "COMPLETED", ...) and why.
struct TaskState {
  std::string state, reason;
};

bool active(const std::string& state) {
  static const std::set<std::string> finished{"COMPLETED",     "CANCELLED", "FAILED",      "TIMEOUT",
                                              "NODE_FAIL",     "PREEMPTED", "BOOT_FAIL",   "DEADLINE",
                                              "OUT_OF_MEMORY", "REVOKED",   "SPECIAL_EXIT"};
  return !state.empty() && !finished.count(state.substr(0, state.find(' ')));
}

std::string user_name() {
  const passwd* pw = getpwuid(getuid());
  return pw ? pw->pw_name : std::to_string(getuid());
}

// The state of every task of this user's jobs that squeue still knows ("<array>_<index>" -> state),
// and, for the recorded ones it has forgotten, sacct's (where accounting is kept). Empty where
// neither program is on PATH or neither answers.
// `squeue_error` says why squeue gave nothing (not on PATH, or its own message), empty when it
// answered.
std::map<std::string, TaskState> slurm_states(const std::set<std::string>& wanted,
                                              std::string& squeue_error) {
  std::map<std::string, TaskState> out;
  squeue_error = "squeue is not on PATH";
  if (const auto squeue = find_on_path("squeue")) {
    const auto r = run_program(
        *squeue, {"--noheader", "--array", "--states=all", "--user=" + user_name(), "--format=%i|%T|%r"});
    squeue_error = r.status == 0 ? "" : fmt::format("squeue failed (exit {}): {}", r.status, trimmed(r.err));
    for (const auto& line : r.status == 0 ? lines_of(r.out) : std::vector<std::string>{}) {
      const auto a = line.find('|'), b = line.find('|', a + 1);
      if (a != std::string::npos && b != std::string::npos)
        out[line.substr(0, a)] = {line.substr(a + 1, b - a - 1), line.substr(b + 1)};
    }
  }
  std::set<std::string> arrays;
  for (const auto& task : wanted)
    if (!out.count(task)) arrays.insert(task.substr(0, task.find('_')));
  const auto sacct = arrays.empty() ? std::nullopt : find_on_path("sacct");
  if (!sacct) return out;
  std::string ids;
  for (const auto& a : arrays) ids += (ids.empty() ? "" : ",") + a;
  const auto r = run_program(*sacct, {"--noheader", "--parsable2", "--allocations", "--jobs=" + ids,
                                      "--format=JobID,State,ExitCode"});
  for (const auto& line : r.status == 0 ? lines_of(r.out) : std::vector<std::string>{}) {
    const auto a = line.find('|'), b = line.find('|', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string task = line.substr(0, a);
    if (!out.count(task)) out[task] = {line.substr(a + 1, b - a - 1), "exit " + line.substr(b + 1)};
  }
  return out;
}

// Case indices as Slurm's --array takes them: "0-3,5,7-9".
std::string array_list(const std::vector<std::size_t>& idx) {
  std::string out;
  for (std::size_t k = 0; k < idx.size();) {
    std::size_t e = k;
    while (e + 1 < idx.size() && idx[e + 1] == idx[e] + 1) ++e;
    if (!out.empty()) out += ',';
    out += e == k ? std::to_string(idx[k]) : fmt::format("{}-{}", idx[k], idx[e]);
    k = e + 1;
  }
  return out;
}

void check_options(const SlurmOptions& opt) {
  static const std::regex slurm_time(R"(^(\d+-)?\d+(:\d+){0,2}$)");
  if (!opt.time.empty() && !std::regex_match(opt.time, slurm_time))
    throw InputError(
        fmt::format("--time = '{}' is not a Slurm time limit (expected HH:MM:SS, MM:SS, MM or "
                    "D-HH:MM:SS)",
                    opt.time));
  if (opt.cpus_per_case < 1)
    throw InputError(fmt::format("--cpus-per-case = {} (expected 1 or more)", opt.cpus_per_case));
  if (opt.ranks_per_case < 1)
    throw InputError(fmt::format("--ranks-per-case = {} (expected 1 or more)", opt.ranks_per_case));
  if (opt.max_running < 0)
    throw InputError(fmt::format("--max-running = {} (expected 0, no limit, or more)", opt.max_running));
  for (const auto& a : opt.sbatch_args)
    if (a.empty() || a[0] != '-')
      throw InputError(
          fmt::format("--sbatch-arg = '{}' (expected one sbatch option, as --sbatch-arg=--qos=long)", a));
}

// DIR/slurm/case.sbatch: one array task runs one case; USR1 (the warning before the time limit or
// a preemption) makes the case checkpoint, and the task requeues itself to continue from it.
std::string batch_script(const SweepPlan& plan, const SlurmOptions& opt) {
  const std::string over_ranks =  // the case over R ranks: srun starts them and forwards the signals
      opt.ranks_per_case > 1 ? fmt::format("cmd=(srun --ntasks={} --cpus-per-task={} \"${{cmd[@]}}\")\n",
                                           opt.ranks_per_case, opt.cpus_per_case)
                             : std::string();
  return fmt::format(
      R"SH(#!/bin/bash
# Written by `talus sweep --scheduler slurm` for the study {name} (fingerprint {print}): task k of
# an array runs case k alone (`talus sweep STUDY --list` lists them). Slurm sends USR1 before the
# time limit or a preemption: the case writes a checkpoint and the task requeues itself, then
# continues from that checkpoint to the same results. On scancel the case checkpoints and stops;
# the next `talus sweep STUDY --out DIR --scheduler slurm` resubmits it and it resumes.
#SBATCH --requeue
#SBATCH --signal=B:USR1@120
#SBATCH --open-mode=append
set -u
talus={talus}
study={study}
out={out}
export OMP_NUM_THREADS="${{SLURM_CPUS_PER_TASK:-1}}"
cmd=("$talus" sweep "$study" --out "$out" --case "$SLURM_ARRAY_TASK_ID"{retry})
{over_ranks}task="${{SLURM_ARRAY_JOB_ID}}_$SLURM_ARRAY_TASK_ID (restart ${{SLURM_RESTART_COUNT:-0}})"
echo "talus: case $SLURM_ARRAY_TASK_ID, job $task on $(hostname) at $(date -u +%FT%TZ)"
requeue=0
trap 'requeue=1; kill -TERM "$child" 2>/dev/null' USR1
trap 'kill -TERM "$child" 2>/dev/null' TERM INT
"${{cmd[@]}}" &
child=$!
while kill -0 "$child" 2>/dev/null; do wait "$child"; done
wait "$child"
rc=$?
if ((requeue && rc == 130)); then
  echo "talus: case $SLURM_ARRAY_TASK_ID checkpointed before its time limit: requeued"
  scontrol requeue "$SLURM_JOB_ID" && exit 0
fi
echo "talus: case $SLURM_ARRAY_TASK_ID ended with exit $rc at $(date -u +%FT%TZ)"
exit "$rc"
)SH",
      fmt::arg("name", folder_name(plan.study.name)), fmt::arg("print", plan.fingerprint),
      fmt::arg("talus", shell_quote(fs::absolute(opt.talus).string())),
      fmt::arg("study", shell_quote(fs::absolute(plan.study.source).lexically_normal().string())),
      fmt::arg("out", shell_quote(fs::absolute(plan.out).lexically_normal().string())),
      fmt::arg("retry", opt.retry_failed ? " --retry-failed" : ""), fmt::arg("over_ranks", over_ranks));
}

std::string now_utc() {
  return fmt::format("{:%FT%TZ}",
                     fmt::gmtime(std::chrono::system_clock::to_time_t(std::chrono::system_clock::now())));
}

}  // namespace

std::map<std::string, std::string> recorded_jobs(const fs::path& dir) {
  std::map<std::string, std::string> out;
  const json j = read_json_or_null(dir / "slurm" / "jobs.json");
  if (!j.is_object() || !j.contains("cases") || !j["cases"].is_object()) return out;
  for (const auto& [name, c] : j["cases"].items())
    if (c.is_object() && c.contains("job") && c["job"].is_string()) out[name] = c["job"].get<std::string>();
  return out;
}

namespace {

// One submission: the plan, each case's state, the record of jobs (DIR/slurm/jobs.json) and what
// Slurm says of the recorded ones. The steps of submit_to_slurm, in order: classify, prepare, submit.
class Submitter {
 public:
  Submitter(SweepPlan plan, const SlurmOptions& opt, fs::path sbatch)
      : plan_(std::move(plan)), opt_(opt), sbatch_(std::move(sbatch)), dir_(plan_.out / "slurm") {}

  void classify();
  void prepare();
  void submit();
  const SlurmSubmission& result() const { return result_; }

 private:
  std::string task_of(std::size_t i) const;
  std::string submit_array(const std::vector<std::size_t>& cases, const std::string& dependency);
  void record(const std::string& job, const std::vector<std::size_t>& cases, const std::string& dependency);

  SweepPlan plan_;
  const SlurmOptions& opt_;
  fs::path sbatch_, dir_;
  json record_;
  std::map<std::string, TaskState> slurm_;
  std::vector<CaseState> state_;
  std::vector<bool> active_;                                   // queued or running in Slurm now
  std::vector<std::size_t> ready_;                             // to submit, free to start
  std::map<std::string, std::vector<std::size_t>> after_;      // to submit, held: "afterok:<task>" -> cases
  std::map<std::size_t, std::vector<std::size_t>> after_new_;  // held for a case submitted now
  SlurmSubmission result_;
};

std::string Submitter::task_of(std::size_t i) const {
  const auto& cases = record_["cases"];
  const auto it = cases.find(plan_.study.cases[i].name);
  return it != cases.end() && it->is_object() ? it->value("job", std::string()) : std::string();
}

// Each case's state: done, failed, queued or running in Slurm (left alone), or to submit (now, or
// held until the case that settles its hopper has ended well).
void Submitter::classify() {
  record_ = read_json_or_null(dir_ / "jobs.json");
  if (!record_.is_object()) record_ = json::object();  // none yet (or unreadable: started afresh)
  if (!record_.contains("cases") || !record_["cases"].is_object()) record_["cases"] = json::object();
  if (!record_.contains("submissions") || !record_["submissions"].is_array())
    record_["submissions"] = json::array();
  std::set<std::string> tasks;
  for (std::size_t i = 0; i < plan_.size(); ++i)
    if (const auto t = task_of(i); !t.empty()) tasks.insert(t);
  std::string squeue_error;
  if (!tasks.empty()) slurm_ = slurm_states(tasks, squeue_error);
  if (!tasks.empty() && !squeue_error.empty())  // a recorded job may still run: never submit it twice
    throw Error(
        fmt::format("{}: cannot tell which of the jobs recorded in {} are still queued or running; "
                    "nothing submitted",
                    squeue_error, (dir_ / "jobs.json").string()));
  const std::size_t n = plan_.size();
  state_.resize(n);
  active_.assign(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    state_[i] = case_state(plan_.case_dir(i), plan_.tomls[i]);
    if (state_[i] == CaseState::failed && opt_.retry_failed) state_[i] = CaseState::pending;
    const auto st = slurm_.find(task_of(i));
    active_[i] = st != slurm_.end() && active(st->second.state) && state_[i] != CaseState::done;
  }
  if (record_.value("fingerprint", plan_.fingerprint) != plan_.fingerprint)
    for (std::size_t i = 0; i < n; ++i)
      if (active_[i])
        throw InputError(fmt::format(
            "{}: the study changed since its jobs were submitted, and job {} (case {}) is still {}: wait for "
            "the earlier jobs or scancel them, then submit again",
            (dir_ / "jobs.json").string(), task_of(i), plan_.study.cases[i].name, slurm_[task_of(i)].state));
  for (std::size_t i = 0; i < n; ++i) {
    if (state_[i] == CaseState::done) ++result_.done;
    if (state_[i] == CaseState::failed) ++result_.failed;
    if (active_[i]) ++result_.active;
    if (state_[i] == CaseState::done || state_[i] == CaseState::failed || active_[i]) continue;
    const auto leader = plan_.wait_for[i];
    if (!leader || (plan_.settled(*leader) && state_[*leader] != CaseState::pending))
      ready_.push_back(i);
    else if (active_[*leader])
      after_["afterok:" + task_of(*leader)].push_back(i);
    else if (state_[*leader] == CaseState::pending || state_[*leader] == CaseState::stopped)
      after_new_[*leader].push_back(i);
    else
      ++result_.held_back;  // its hopper's case failed without settling: it cannot start
  }
}

// study.json (the plan the tasks check their index against), the batch script and the log folder.
void Submitter::prepare() {
  fs::create_directories(dir_ / "logs");
  io::write_file_atomic(plan_.out / "study.json", plan_.plan_json());
  io::write_file_atomic(dir_ / "case.sbatch", batch_script(plan_, opt_));
  fs::permissions(dir_ / "case.sbatch", fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
}

std::string Submitter::submit_array(const std::vector<std::size_t>& cases, const std::string& dependency) {
  std::string logs = (fs::absolute(dir_) / "logs").lexically_normal().string();
  logs = std::regex_replace(logs, std::regex("%"), "%%");  // sbatch reads %A, %a in --output
  std::vector<std::string> args{
      "--parsable",
      "--job-name=talus-" + folder_name(plan_.study.name),
      "--array=" + array_list(cases) + (opt_.max_running > 0 ? fmt::format("%{}", opt_.max_running) : ""),
      "--output=" + logs + "/%A_%a.out",
      fmt::format("--ntasks={}", opt_.ranks_per_case),
      fmt::format("--cpus-per-task={}", opt_.cpus_per_case)};
  if (!opt_.partition.empty()) args.push_back("--partition=" + opt_.partition);
  if (!opt_.time.empty()) args.push_back("--time=" + opt_.time);
  if (!dependency.empty())
    args.insert(args.end(), {"--dependency=" + dependency, "--kill-on-invalid-dep=yes"});
  args.insert(args.end(), opt_.sbatch_args.begin(), opt_.sbatch_args.end());
  args.push_back((fs::absolute(dir_) / "case.sbatch").lexically_normal().string());
  const ProgramOutput r = run_program(sbatch_, args);
  const std::string out = trimmed(r.out), job = out.substr(0, out.find(';'));
  if (r.status != 0 || job.empty() || job.find_first_not_of("0123456789") != std::string::npos)
    throw Error(fmt::format("sbatch refused the array of cases {} (exit {}): {}{}", array_list(cases),
                            r.status, trimmed(r.err).empty() ? out : trimmed(r.err),
                            result_.arrays.empty() ? ""
                                                   : "; the arrays submitted before it are recorded in " +
                                                         (dir_ / "jobs.json").string()));
  record(job, cases, dependency);
  return job;
}

// Into jobs.json, at once (atomically): a later failure must not lose the ids of arrays already
// queued.
void Submitter::record(const std::string& job, const std::vector<std::size_t>& cases,
                       const std::string& dependency) {
  const std::string when = now_utc();
  for (const std::size_t i : cases)
    record_["cases"][plan_.study.cases[i].name] = {{"index", i},
                                                   {"job", fmt::format("{}_{}", job, i)},
                                                   {"array", job},
                                                   {"dependency", dependency},
                                                   {"submitted", when}};
  record_["submissions"].push_back(
      {{"array", job}, {"cases", array_list(cases)}, {"dependency", dependency}, {"submitted", when}});
  record_["study"] = plan_.study.name;
  record_["fingerprint"] = plan_.fingerprint;
  io::write_file_atomic(dir_ / "jobs.json", record_.dump(2) + "\n");
  result_.arrays.push_back(job);
  result_.submitted += static_cast<int>(cases.size());
  if (opt_.progress)
    fmt::print(stderr, "submitted job array {}: cases {}{}\n", job, array_list(cases),
               dependency.empty() ? "" : " (held until " + dependency + ")");
}

void Submitter::submit() {
  std::map<std::size_t, std::string> array_of;  // a case submitted now -> its array job
  if (!ready_.empty()) {
    const std::string job = submit_array(ready_, "");
    for (const std::size_t i : ready_) array_of[i] = job;
  }
  for (const auto& [leader, cases] : after_new_)
    submit_array(cases, fmt::format("afterok:{}_{}", array_of.at(leader), leader));
  for (const auto& [dependency, cases] : after_) submit_array(cases, dependency);
}

}  // namespace

SlurmSubmission submit_to_slurm(Study study, const SlurmOptions& opt) {
  check_options(opt);
  const auto sbatch = find_on_path("sbatch");
  if (!sbatch)
    throw Error(fmt::format(
        "--scheduler slurm: sbatch is not on PATH ({}): submit from a machine with Slurm's commands (a login "
        "node), or run the cases one by one with --case under another scheduler (docs/cluster.md)",
        std::getenv("PATH") ? std::getenv("PATH") : "PATH is not set"));
  SweepPlan plan = plan_sweep(std::move(study), opt.out);  // refuses bad cases first
  fs::create_directories(opt.out / "cases");
  check_study_folder(plan, false);
  Submitter s(std::move(plan), opt, *sbatch);
  s.classify();
  s.prepare();
  s.submit();
  return s.result();
}

namespace {

// Whether another process holds `file` locked against `mode` (LOCK_EX: any lock on it; LOCK_SH: an
// exclusive one). A case run by --case holds DIR/locks/<name>.lock exclusively and DIR/sweep.lock
// shared; a local `talus sweep` holds DIR/sweep.lock exclusively (study/case_run.cpp, sweep.cpp).
bool lock_held(const fs::path& file, int mode) {
  const int fd = open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = flock(fd, mode | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  close(fd);
  return held;
}

// One row of the status table: the state and what follows it (progress, the job, why it failed).
std::pair<std::string, std::string> status_row(const SweepPlan& plan, std::size_t i, const std::string& task,
                                               const std::map<std::string, TaskState>& slurm) {
  const fs::path dir = plan.case_dir(i);
  const CaseState s = case_state(dir, plan.tomls[i]);
  const auto st = slurm.find(task);
  const std::string job = task.empty() ? std::string()
                          : st == slurm.end()
                              ? "job " + task
                              : fmt::format("job {} {}{}", task, st->second.state,
                                            st->second.reason.empty() || st->second.reason == "None"
                                                ? std::string()
                                                : " (" + st->second.reason + ")");
  const auto with_progress = [&] {
    const std::string p = case_progress(dir);
    return p.empty() ? job : p + (job.empty() ? "" : "; " + job);
  };
  if (s != CaseState::done && st != slurm.end() && st->second.state == "RUNNING")
    return {"running", with_progress()};
  if (s != CaseState::done && st != slurm.end() && active(st->second.state)) return {"queued", job};
  if (s != CaseState::done && lock_held(plan.out / "locks" / (plan.study.cases[i].name + ".lock"), LOCK_EX))
    return {"running", with_progress()};
  std::string note = job;
  if (s == CaseState::failed) {
    const json f = read_json_or_null(dir / "failed.json");
    const std::string why = f.is_object() ? f.value("error", std::string()) : std::string();
    note = why.substr(0, why.find('\n')) + (note.empty() ? "" : "; " + note);
  }
  return {state_name(s), note};
}

}  // namespace

std::string study_status(Study study, const fs::path& out) {
  const SweepPlan plan = plan_sweep(std::move(study), out);
  check_study_folder(plan, false);
  const auto jobs = recorded_jobs(out);
  std::set<std::string> tasks;
  for (const auto& [name, task] : jobs) tasks.insert(task);
  std::string squeue_error;  // Slurm is asked only about a folder submitted to it
  const auto slurm = tasks.empty() ? std::map<std::string, TaskState>{} : slurm_states(tasks, squeue_error);
  std::map<std::string, int> counts;
  std::string table = fmt::format("{:<5} {:<28} {:<8} {}\n", "index", "case", "state", "progress");
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const std::string& name = plan.study.cases[i].name;
    const auto it = jobs.find(name);
    const auto [state, note] = status_row(plan, i, it == jobs.end() ? std::string() : it->second, slurm);
    ++counts[state];
    table += trimmed(fmt::format("{:<5} {:<28} {:<8} {}", i, name, state, note)) + "\n";
  }
  std::string tally;
  for (const auto& [state, n] : counts) tally += fmt::format("{}{} {}", tally.empty() ? "" : ", ", n, state);
  std::string local =
      lock_held(out / "sweep.lock", LOCK_SH) ? "a local talus sweep runs in this folder now\n" : "";
  if (!tasks.empty() && !squeue_error.empty()) local += squeue_error + ": the jobs' states are not shown\n";
  return fmt::format("study {}: {} cases ({}) in {}\n", plan.study.name, plan.size(), tally, out.string()) +
         local + table;
}

}  // namespace talus::study
