// talus command line: run, check, sweep. The only place that catches errors and turns them into exit
// codes (2: bad input, 3: unstable run, 130: stopped by a signal with a checkpoint written,
// 1: any other failure).
#include <fmt/core.h>
#include <fmt/ranges.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/simd.hpp"
#include "domain/comm.hpp"
#include "io/atomic_file.hpp"
#include "io/builtin_configs.hpp"
#include "io/config.hpp"
#include "scenario/build.hpp"
#include "scenario/flume_run.hpp"
#include "scenario/runner.hpp"
#include "study/case_run.hpp"
#include "study/report.hpp"
#include "study/slurm.hpp"
#include "study/study.hpp"
#include "study/sweep.hpp"
#include "study/sweep_plan.hpp"

namespace {

talus::config::RunConfig load(const std::string& path, const std::vector<std::string>& sets) {
  if (path.empty())
    return talus::config::load_config_string(talus::config::builtin_quick_look_config(),
                                             "<built-in quick look A90-L07-H07>", ".", sets);
  return talus::config::load_config_file(path, sets);
}

void print_check(const talus::config::RunConfig& cfg, const talus::DerivedQuantities& d, std::size_t walls) {
  fmt::print("config: {}\n", cfg.source);
  fmt::print("particles: {} ({} fixed)\n", d.particles, d.fixed_particles);
  fmt::print("total mass: {:.6g} kg\n", d.total_mass);
  fmt::print("radius: {:.6g} .. {:.6g} m\n", d.min_radius, d.max_radius);
  for (const auto& c : d.contact_times)
    fmt::print("contact time {}: {:.6g} s (max overlap {:.4g} m, restitution {:.4f} at {} m/s)\n", c.pair,
               c.duration, c.max_overlap, c.restitution, cfg.simulation.characteristic_velocity);
  fmt::print("shortest contact time: {:.6g} s\n", d.shortest_contact_time);
  fmt::print("time step: {:.6g} s (contact time / time step = {:.2f}; safe bound {:.6g} s)\n", d.time_step,
             d.contact_time_over_dt, cfg.simulation.max_time_step_fraction * d.shortest_contact_time);
  fmt::print("steps: {} (simulated time {:.6g} s)\n", d.steps, static_cast<double>(d.steps) * d.time_step);
  fmt::print("skin: {:.6g} m\n", d.skin);
  fmt::print("walls: {}\n", walls);
}

// CLI11's own range checks print the largest double in full (309 digits) and let `nan` through:
// these say what is allowed, in words.
CLI::Validator whole_number(long long max, const std::string& what) {
  return CLI::Validator(
      [max, what](std::string& text) -> std::string {
        std::size_t used = 0;
        long long n = -1;
        try {
          n = std::stoll(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != text.size() || text.empty() || n < 0 || n > max)
          return fmt::format("'{}' is not allowed: {} (a whole number from 0 to {})", text, what, max);
        return {};
      },
      fmt::format("0..{}", max));
}

CLI::Validator finite_seconds(const std::string& what) {
  return CLI::Validator(
      [what](std::string& text) -> std::string {
        std::size_t used = 0;
        double x = -1;
        try {
          x = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != text.size() || text.empty() || !std::isfinite(x) || x < 0)
          return fmt::format("'{}' is not allowed: {} (a finite number of seconds, 0 or more)", text, what);
        return {};
      },
      "SECONDS >= 0");
}

// 0 is all cores; more threads than cores wait on each other at every barrier (docs/performance.md).
int threads_for(int asked) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (asked == 0) {
    talus::log::info("--threads 0: all {} cores", cores);
    return cores;
  }
  if (asked > cores)
    talus::log::warn(
        "--threads {} is more than the {} cores of this machine: the threads will wait on each "
        "other (give at most {})",
        asked, cores, cores);
  return asked;
}

constexpr long long kMaxThreads = 4096;

constexpr const char* kExitCodes =
    "Exit codes: 0 success; 1 any other error; 2 bad input (the command line, a configuration, a particle, "
    "STL, checkpoint or study file: the message names the key or part, the value and what is allowed); "
    "3 the run became unstable (failure.json); 130 stopped by SIGINT/SIGTERM with a checkpoint written.";

/// `talus run [CONFIG] [--resume DIR]`: one case into one folder.
struct RunCommand {
  std::string config, out = "out", resume;
  std::vector<std::string> sets;
  int threads = 0;
  double checkpoint_every = 600;
  bool force = false;
  CLI::App* cmd = nullptr;

  void add(CLI::App& app) {
    cmd = app.add_subcommand(
        "run", "run a simulation (no CONFIG: the built-in quick look at flume run A90-L07-H07)");
    cmd->add_option("config", config, "configuration file (TOML)");
    cmd->add_option("--out", out, "output folder")->capture_default_str();
    cmd->add_option("--threads", threads,
                    "OpenMP threads (0: all cores; default: OMP_NUM_THREADS or all cores)")
        ->check(whole_number(kMaxThreads, "--threads is a count of threads, 0 for all cores"));
    cmd->add_option("--set", sets, "override a config key: --set simulation.duration=0.5");
    cmd->add_flag(
        "--force", force,
        "--out may hold an earlier run: delete its results (checkpoint, summary, time series, final "
        "state, snapshots) and start over");
    cmd->add_option("--resume", resume,
                    "continue the stopped run in this output folder from its checkpoint (same results as an "
                    "uninterrupted run)");
    cmd->add_option("--checkpoint-every", checkpoint_every,
                    "wall-clock seconds between checkpoints (0: only when stopped by SIGINT/SIGTERM)")
        ->capture_default_str()
        ->check(finite_seconds("--checkpoint-every is the wall-clock time between checkpoints"));
  }

  int execute(bool quiet) {
    if (!resume.empty() && (!config.empty() || !sets.empty()))
      throw talus::ConfigError(
          "--resume DIR continues the run stored in DIR: give no CONFIG and no --set with it");
    if (!resume.empty() && force)
      throw talus::InputError(
          "--force starts the run in --out over, --resume continues it: give one of them");
    if (!resume.empty()) out = resume;
    const auto cfg = resume.empty() ? load(config, sets)
                                    : talus::config::load_config_file(
                                          (std::filesystem::path(resume) / "config.resolved.toml").string());
    talus::RunOptions opt;
    opt.resume = !resume.empty();
    opt.replace = force;  // without it, an --out holding a run is refused
    opt.checkpoint_every_s = checkpoint_every;
    opt.out_dir = out;
    opt.threads = cmd->count("--threads") ? threads_for(threads) : 0;
    opt.progress = !quiet && talus::processes::rank() == 0;  // one progress line, not one a rank
    const auto summary = talus::run_simulation(cfg, opt);
    if (!quiet && talus::processes::rank() == 0) print_results(cfg, summary);  // (one report, not one a rank)
    return 0;
  }

  void print_results(const talus::config::RunConfig& cfg, const nlohmann::json& summary) const {
    fmt::print(
        "{} particles, {} steps, {:.4g} s simulated in {:.3g} s ({:.3g} particle-steps/s, {} threads)\n",
        summary["particles"].get<std::size_t>(), summary["steps"].get<long long>(),
        summary["simulated_time_s"].get<double>(), summary["wall_time_s"].get<double>(),
        summary["particle_steps_per_s"].get<double>(), summary["threads"].get<int>());
    std::string phases;
    for (const auto& [name, seconds] : summary["timers_s"].items())
      phases += fmt::format("{}{} {:.3g} s", phases.empty() ? "" : ", ", name, seconds.get<double>());
    fmt::print("time by phase: {}\n", phases);
    const char* pvd = cfg.output.vtk_interval ? ", particles.pvd for ParaView" : "";
    if (!cfg.flume) {
      fmt::print("results in {}/ (summary.json, timeseries.csv{})\n", out, pvd);
      return;
    }
    fmt::print("results in {}/ (summary.json, timeseries.csv, wall_forces.csv, settled_state.csv{})\n", out,
               pvd);
    const auto& pictures = summary["pictures"];
    if (pictures.empty())
      fmt::print("pictures: none drawn (gnuplot missing?); scripts in {}/pictures/\n", out);
    for (const auto& p : pictures) fmt::print("picture: {}\n", p.get<std::string>());
  }
};

/// `talus check CONFIG`: validate and print what the run would be.
struct CheckCommand {
  std::string config;
  std::vector<std::string> sets;
  CLI::App* cmd = nullptr;

  void add(CLI::App& app) {
    cmd = app.add_subcommand("check", "validate a configuration and print derived quantities");
    cmd->add_option("config", config, "configuration file (TOML)")->required();
    cmd->add_option("--set", sets, "override a config key");
  }

  int execute() const {
    const auto cfg = load(config, sets);
    if (cfg.flume) {
      talus::DerivedQuantities derived;
      const std::string flume = talus::check_flume(cfg, derived);
      print_check(cfg, derived, derived.walls);
      fmt::print("{}", flume);
    } else {
      const auto built = talus::build_system(cfg);
      built.system->setup();  // catches problems that appear only with the lists (periodic size)
      print_check(cfg, built.derived, cfg.walls.size());
    }
    return 0;
  }
};

/// `talus sweep STUDY`: every case of a study, resumable; here, or one case by its index (any
/// scheduler), or as Slurm job arrays.
struct SweepCommand {
  std::string file, out = "study", scheduler, partition, time;
  int jobs = 0, threads = 0, cpus_per_case = 1, ranks_per_case = 1, max_running = 0;
  long long case_index = 0;
  std::vector<std::string> sbatch_args;
  bool retry = false, list = false, status = false;
  CLI::App* cmd = nullptr;

  void add(CLI::App& app) {
    cmd = app.add_subcommand("sweep", "run (or resume) every case of a study, several at once");
    cmd->add_option("study", file, "study file (TOML); with --status also the study folder")->required();
    cmd->add_option("--out", out, "study output folder")->capture_default_str();
    cmd->add_option("--jobs", jobs, "cases at once (0: the study's `jobs`); threads per case fill the cores")
        ->check(
            whole_number(kMaxThreads, "--jobs is a count of cases run at once, 0 for the study's `jobs`"));
    cmd->add_flag("--retry-failed", retry, "run cases that failed in an earlier sweep again");
    cmd->add_option("--case", case_index,
                    "run case I alone, in this process (under mpirun/srun over its ranks), resuming it "
                    "from its checkpoint: the building block for any scheduler (docs/cluster.md)");
    cmd->add_option("--threads", threads, "with --case: OpenMP threads (0: OMP_NUM_THREADS or all cores)")
        ->check(whole_number(kMaxThreads, "--threads is a count of threads, 0 for the default"));
    cmd->add_flag("--list", list, "print the cases with their indices and what each waits for, run nothing");
    cmd->add_flag("--status", status,
                  "print the state of every case of the study folder (and its Slurm jobs), run nothing");
    add_slurm_options();
  }

  void add_slurm_options() {
    cmd->add_option("--scheduler", scheduler,
                    "submit the cases to a scheduler instead of running them: slurm");
    cmd->add_option("--partition", partition, "slurm: the partition (default: the cluster's)");
    cmd->add_option("--time", time, "slurm: each case's time limit, HH:MM:SS (default: the partition's)");
    cmd->add_option("--cpus-per-case", cpus_per_case, "slurm: threads of each case (each rank)")
        ->capture_default_str()
        ->check(whole_number(kMaxThreads, "--cpus-per-case is a count of cores"));
    cmd->add_option("--ranks-per-case", ranks_per_case, "slurm: MPI ranks of each case (srun -n R)")
        ->capture_default_str()
        ->check(whole_number(kMaxThreads, "--ranks-per-case is a count of MPI ranks"));
    cmd->add_option("--max-running", max_running, "slurm: cases of one array at once (0: no limit)")
        ->check(whole_number(1 << 20, "--max-running is a count of array tasks, 0 for no limit"));
    cmd->add_option("--sbatch-arg", sbatch_args,
                    "slurm: an option for sbatch as it is (--sbatch-arg=--qos=long)")
        ->expected(1)  // one value each time: a study file after it stays the study file
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  }

  // Options of one way of running given with another: refused, naming them.
  void check_combination() const {
    const bool one_case = cmd->count("--case") > 0;
    const int modes = one_case + list + status + !scheduler.empty();
    if (modes > 1)
      throw talus::InputError(
          "--case, --list, --status and --scheduler are different uses of talus sweep: give one");
    if (!scheduler.empty() && scheduler != "slurm")
      throw talus::InputError(fmt::format(
          "--scheduler = '{}' (expected slurm; other schedulers run the cases one by one with --list and "
          "--case: docs/cluster.md)",
          scheduler));
    for (const char* o :
         {"--partition", "--time", "--cpus-per-case", "--ranks-per-case", "--max-running", "--sbatch-arg"})
      if (cmd->count(o) && scheduler.empty())
        throw talus::InputError(fmt::format("{} is an option of --scheduler slurm", o));
    if (cmd->count("--threads") && !one_case)
      throw talus::InputError("--threads is an option of --case (a sweep shares the cores among its cases)");
  }

  int execute(bool quiet) const {
    check_combination();
    if (status) return print_status();
    const auto study = talus::study::load_study(file);
    if (list) {
      fmt::print("{}", talus::study::list_cases(talus::study::plan_sweep(study, out)));
      return 0;
    }
    if (cmd->count("--case")) return run_case(study, quiet);
    if (!scheduler.empty()) return submit(study, quiet);
    talus::study::SweepOptions opt;
    opt.out = out;
    opt.jobs = jobs;
    opt.retry_failed = retry;
    opt.progress = !quiet;
    opt.talus = std::filesystem::read_symlink("/proc/self/exe");
    const auto r = talus::study::run_sweep(study, opt);
    if (!quiet)
      fmt::print("study {}: {} cases run, {} already done, {} failed, {} stopped; results in {}/cases/\n",
                 study.name, r.done, r.skipped, r.failed, r.stopped, out);
    if (r.stopped) return 130;
    return r.failed ? 1 : 0;
  }

  int run_case(const talus::study::Study& study, bool quiet) const {
    talus::study::CaseRunOptions opt;
    opt.out = out;
    opt.threads = cmd->count("--threads") ? threads_for(threads) : 0;
    opt.retry_failed = retry;
    opt.progress = !quiet;
    const auto state = talus::study::run_study_case(study, case_index, opt);
    return state == talus::study::CaseState::done ? 0 : 1;
  }

  int submit(const talus::study::Study& study, bool quiet) const {
    talus::study::SlurmOptions opt;
    opt.out = out;
    opt.talus = std::filesystem::read_symlink("/proc/self/exe");
    opt.partition = partition;
    opt.time = time;
    opt.cpus_per_case = cpus_per_case;
    opt.ranks_per_case = ranks_per_case;
    opt.max_running = max_running;
    opt.sbatch_args = sbatch_args;
    opt.retry_failed = retry;
    opt.progress = !quiet;
    const auto r = talus::study::submit_to_slurm(study, opt);
    if (!quiet)
      fmt::print(
          "study {}: {} cases submitted in {} array(s), {} queued or running already, {} done, {} failed, {} "
          "held "
          "back (their hopper's case failed); talus sweep {} --status shows them\n",
          study.name, r.submitted, r.arrays.size(), r.active, r.done, r.failed, r.held_back, out);
    return 0;
  }

  // `talus sweep DIR --status` (the study from DIR/study.json) or `talus sweep STUDY --out DIR --status`.
  int print_status() const {
    std::string study_file = file, dir = out;
    if (std::filesystem::is_directory(file)) {
      dir = file;
      study_file = talus::study::planned_study_file(file);
    }
    fmt::print("{}", talus::study::study_status(talus::study::load_study(study_file), dir));
    return 0;
  }
};

/// `talus report DIR`: figures and tables of a sweep's folder.
struct ReportCommand {
  std::string dir;
  CLI::App* cmd = nullptr;

  void add(CLI::App& app) {
    cmd = app.add_subcommand("report", "figures, tables and a report (Markdown, HTML) from a sweep's folder");
    cmd->add_option("dir", dir, "the sweep's output folder (talus sweep --out)")->required();
  }

  int execute(bool quiet) const {
    const auto r = talus::study::write_report(dir);
    if (quiet) return 0;
    fmt::print("report: {}/report.html and report.md, cases.csv; figures: {}\n", r.dir.string(),
               r.figures.empty() ? std::string("none") : fmt::format("{}", fmt::join(r.figures, ", ")));
    for (const auto& n : r.not_drawn) fmt::print("not drawn: {}\n", n);
    for (const auto& m : r.missing) fmt::print("missing case: {}\n", m);
    return 0;
  }
};

/// Runs `body`, turning each kind of error into its exit code and message.
template <class Body>
int with_exit_codes(Body&& body) {
  try {
    return body();
  } catch (const talus::InputError& e) {  // a ConfigError too
    fmt::print(stderr, "{}\n", e.what());
    return 2;
  } catch (const talus::StoppedError& e) {
    fmt::print(stderr, "{}\n", e.what());
    return 130;
  } catch (const talus::InstabilityError& e) {
    fmt::print(stderr, "run stopped: {}\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 1;
  }
}

}  // namespace

int run_command(int argc, char** argv);

int main(int argc, char** argv) {
  // Under mpirun each rank starts here. `talus run` runs over the ranks (domain/comm_mpi.hpp: the
  // same bits as one process), rank 0 writing every file and the others computing the same and
  // writing none; the other commands run on one process: on more than one rank they stop at once,
  // every rank alike. On one rank MPI is finished before
  // anything is built, and the command runs as without mpirun.
  talus::processes::start(argc, argv);
  const int ranks = talus::processes::count(), rank = talus::processes::rank();
  if (ranks == 1) {
    talus::processes::finish();
    return run_command(argc, argv);
  }
  // `talus sweep ... --case I` runs one case of a study over the ranks as `talus run` does.
  const auto given = [&](std::string_view word) {
    return std::find_if(argv + 1, argv + argc, [&](const char* a) {
             const std::string_view arg(a);
             return arg == word || arg.starts_with(std::string(word) + "=");
           }) != argv + argc;
  };
  if (!given("run") && !(given("sweep") && given("--case"))) {
    if (rank == 0)
      fmt::print(
          stderr,
          "talus on {} MPI ranks: only `talus run CONFIG` and `talus sweep STUDY --case I` run over ranks "
          "(expected `mpirun -np N talus run ...`; the other commands run on one process, without mpirun)\n",
          ranks);
    talus::processes::finish();
    return 2;
  }
  talus::io::set_writes_files(rank == 0);
  if (rank != 0) talus::log::set_level(talus::log::Level::quiet);
  const int rc = run_command(argc, argv);
  // A failure may have come on some ranks only (the others then wait in a collective for ever):
  // it ends them all. A run that ends well, or fails alike everywhere, finishes normally.
  if (rc != 0 && rc != 3 && rc != 130) talus::processes::abort_all(rc);
  talus::processes::finish();
  return rc;
}

int run_command(int argc, char** argv) {
  CLI::App app{"talus: discrete element simulation of dry granular flows and the barriers that stop them"};
  app.set_version_flag(
      "--version", fmt::format("talus {}\nSIMD target: {} (this CPU runs: {}; compiled: {})\nmpi: {}",
                               TALUS_VERSION, talus::simd::active(), fmt::join(talus::simd::available(), " "),
                               fmt::join(talus::simd::compiled(), " "),
                               talus::processes::built_with_mpi() ? "yes (mpirun -np N talus run ...)"
                                                                  : "no (built without TALUS_MPI)"));
  app.require_subcommand(1);
  app.footer(kExitCodes);
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "print only errors");
  // The vector loops' target: the widest this CPU has unless asked (benchmarks of a narrower one;
  // every target gives the same bits). A sweep's cases inherit it through TALUS_SIMD.
  std::string simd_target = std::getenv("TALUS_SIMD") ? std::getenv("TALUS_SIMD") : "best";
  app.add_option("--simd", simd_target,
                 fmt::format("SIMD target of the vector loops: best or one of {} (same results, other speed; "
                             "default: $TALUS_SIMD or best)",
                             fmt::join(talus::simd::available(), ", ")));
  RunCommand run;
  CheckCommand check;
  SweepCommand sweep;
  ReportCommand report;
  run.add(app);
  check.add(app);
  sweep.add(app);
  report.add(app);

  // Every command-line mistake is bad input (exit 2), whatever CLI11's own code for it.
  const auto known = [&](const std::string& name) {
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      if (sub->get_name() == name) return true;
    return false;
  };
  if (argc > 1 && argv[1][0] != '-' && !known(argv[1])) {
    fmt::print(stderr, "unknown command '{}': talus run, check, sweep or report (talus --help)\n", argv[1]);
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  // (-q lowers the level to warnings, never raises it: ranks other than 0 stay quiet)
  if (quiet && talus::log::level() > talus::log::Level::warn) talus::log::set_level(talus::log::Level::warn);
  return with_exit_codes([&] {
    talus::simd::use(simd_target);
    ::setenv("TALUS_SIMD", simd_target.c_str(), 1);
    if (*run.cmd) return run.execute(quiet);
    if (*sweep.cmd) return sweep.execute(quiet);
    if (*report.cmd) return report.execute(quiet);
    return check.execute();
  });
}
