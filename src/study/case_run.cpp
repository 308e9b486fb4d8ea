#include "study/case_run.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/log.hpp"
#include "domain/comm.hpp"
#include "io/atomic_file.hpp"
#include "scenario/runner.hpp"
#include "study/sweep_plan.hpp"

namespace talus::study {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// A lock held for the life of the case run: shared on DIR/sweep.lock (a local sweep of the folder
// holds it exclusively: the two must not run the same cases) and exclusive on the case's own
// DIR/locks/<name>.lock (two tasks of one case, a resubmission beside a requeue, must not write one
// folder). Never waits: a scheduler's task that cannot run says why and ends.
class FileLock {
 public:
  FileLock(const fs::path& file, int mode, const std::string& held_by) {
    fd_ = open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw Error(fmt::format("cannot open {}: {}", file.string(), std::strerror(errno)));
    if (flock(fd_, mode | LOCK_NB) == 0) return;
    const int err = errno;
    close(fd_);
    if (err == EWOULDBLOCK) throw InputError(fmt::format("{} is locked: {}", file.string(), held_by));
    throw Error(fmt::format("cannot lock {}: {}", file.string(), std::strerror(err)));
  }
  ~FileLock() { close(fd_); }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

int exit_code_of(const std::exception& e) {
  if (dynamic_cast<const InputError*>(&e)) return 2;
  if (dynamic_cast<const InstabilityError*>(&e)) return 3;
  return 1;
}

// Runs the case in its prepared folder as `talus run` would (the same configuration file, the
// same options), so the results are the local sweep's bytes; a failure leaves failed.json.
void run_case_here(const SweepPlan& plan, std::size_t i, CaseState state, const CaseRunOptions& opt) {
  const fs::path dir = plan.case_dir(i);
  RunOptions run;
  run.out_dir = dir;
  run.threads = opt.threads;
  run.progress = opt.progress && processes::rank() == 0;
  run.resume = state == CaseState::stopped;
  run.replace = true;  // the folder was emptied for a fresh start, or holds what a killed run left
  try {
    const auto cfg =
        config::load_config_file((dir / (run.resume ? "config.resolved.toml" : "case.toml")).string());
    run_simulation(cfg, run);
  } catch (const StoppedError& e) {  // the checkpoint is there: the same command resumes it
    throw StoppedError(fmt::format("case {} ({}): {}, or the same talus sweep --case {} again", i,
                                   plan.study.cases[i].name, e.what(), i));
  } catch (const std::exception& e) {
    if (io::writes_files())
      io::write_file_atomic(dir / "failed.json",
                            json{{"exit_code", exit_code_of(e)}, {"error", e.what()}}.dump(2) + "\n");
    throw;
  }
}

// The settled hopper that case i starts from must be there: a scheduler runs its case first.
void require_settled_hopper(const SweepPlan& plan, std::size_t i) {
  if (!plan.wait_for[i] || plan.settled(*plan.wait_for[i])) return;
  const std::size_t leader = *plan.wait_for[i];
  throw InputError(fmt::format(
      "case {} ({}) starts from the settled hopper of case {} ({}), which is not settled yet ({} has no "
      "settled_state.json): run case {} first (talus sweep --list shows what waits for what)",
      i, plan.study.cases[i].name, leader, plan.study.cases[leader].name, plan.case_dir(leader).string(),
      leader));
}

}  // namespace

CaseState run_study_case(Study study, long long index, const CaseRunOptions& opt) {
  const SweepPlan plan = plan_sweep(std::move(study), opt.out);  // refuses bad cases first
  const std::size_t i = checked_case_index(plan, index);
  const std::string& name = plan.study.cases[i].name;
  const bool writer = io::writes_files();  // over MPI ranks, rank 0 alone touches the folder
  CaseState state = CaseState::pending;
  std::optional<FileLock> sweep_lock, case_lock;
  if (writer) {
    fs::create_directories(plan.out / "locks");
    fs::create_directories(plan.out / "cases");
    check_study_folder(plan, true);
    sweep_lock.emplace(plan.out / "sweep.lock", LOCK_SH, "a local talus sweep runs this study folder");
    case_lock.emplace(plan.out / "locks" / (name + ".lock"), LOCK_EX,
                      fmt::format("another process runs case {} ({})", i, name));
    if (!fs::exists(plan.out / "study.json"))
      io::write_file_atomic(plan.out / "study.json", plan.plan_json());
    require_settled_hopper(plan, i);
    state = prepare_case_folder(plan, i, opt.retry_failed);
  }
  processes::barrier();  // the other ranks read the case.toml written above
  state = case_state(plan.case_dir(i), plan.tomls[i]);
  if (state == CaseState::failed && !opt.retry_failed) {
    log::warn(
        "case {} ({}) failed in an earlier run (its failed.json says why); --retry-failed runs it again", i,
        name);
    return state;
  }
  if (state == CaseState::done) {
    log::info("case {} ({}) is done", i, name);
    return state;
  }
  log::info("case {} ({}): {} in {}", i, name, state == CaseState::stopped ? "resumed" : "started",
            plan.case_dir(i).string());
  run_case_here(plan, i, state, opt);
  return CaseState::done;
}

}  // namespace talus::study
