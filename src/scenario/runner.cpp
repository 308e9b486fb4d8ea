#include "scenario/runner.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/parallel.hpp"
#include "core/simd.hpp"
#include "domain/comm.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_writer.hpp"
#include "io/particle_csv.hpp"
#include "io/vtk.hpp"
#include "scenario/build.hpp"
#include "scenario/checkpoint.hpp"
#include "scenario/flume_run.hpp"
#include "scenario/progress.hpp"
#include "scenario/run_loop.hpp"

namespace talus {

namespace fs = std::filesystem;
using json = nlohmann::json;

int apply_threads(int threads) {
  if (threads > 0) omp_set_num_threads(threads);
  const int asked = omp_get_max_threads(), got = threads_granted(asked);
  if (got < asked) {  // a thread limit: shares for threads that never start would be left undone
    log::warn("OpenMP gives {} threads of the {} asked (OMP_THREAD_LIMIT?): running on {}", got, asked, got);
    omp_set_num_threads(got);
  }
  return got;
}

json derived_json(const DerivedQuantities& d) {
  json ct = json::array();
  for (const auto& c : d.contact_times)
    ct.push_back({{"pair", c.pair},
                  {"duration_s", c.duration},
                  {"max_overlap_m", c.max_overlap},
                  {"restitution", c.restitution}});
  return {{"particles", d.particles},
          {"fixed_particles", d.fixed_particles},
          {"total_mass_kg", d.total_mass},
          {"min_radius_m", d.min_radius},
          {"max_radius_m", d.max_radius},
          {"contact_times", ct},
          {"shortest_contact_time_s", d.shortest_contact_time},
          {"time_step_s", d.time_step},
          {"contact_time_over_time_step", d.contact_time_over_dt},
          {"skin_m", d.skin},
          {"steps", d.steps}};
}

namespace {

/// "<name>.tmp.<digits>": a write_file_atomic temporary.
bool is_atomic_temporary(const std::string& name) {
  const auto at = name.rfind(".tmp.");
  if (at == std::string::npos || at == 0 || at + 5 == name.size()) return false;
  return std::all_of(name.begin() + static_cast<std::ptrdiff_t>(at + 5), name.end(),
                     [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace

void remove_stale_temporaries(const fs::path& dir) {
  const std::string mine = io::atomic_temp_path("x").filename().string().substr(1);  // ".tmp.<pid>"
  std::error_code ec;
  std::vector<fs::path> stale;
  for (const fs::path& d : {dir, dir / "vtk", dir / "pictures"}) {
    if (!fs::is_directory(d, ec)) continue;
    for (const auto& e : fs::directory_iterator(d, ec)) {
      const std::string name = e.path().filename().string();
      if (is_atomic_temporary(name) && !name.ends_with(mine) && e.is_regular_file(ec))
        stale.push_back(e.path());
    }
  }
  for (const auto& p : stale) fs::remove(p, ec);
}

void claim_out_dir(const fs::path& dir, bool replace) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec)) throw InputError(fmt::format("--out {}: not a folder", dir.string()));
  std::vector<std::string> found;
  for (const char* f : kRunMarkers)
    if (fs::exists(dir / f, ec)) found.emplace_back(f);
  if (found.empty()) {
    remove_stale_temporaries(dir);
    return;
  }
  if (!replace) {
    const std::string d = dir.string();
    std::string status;
    try {
      status = json::parse(io::read_file(dir / "summary.json")).value("status", "");
    } catch (const std::exception&) {
    }
    if (fs::exists(dir / kCheckpointFile, ec))
      throw InputError(
          fmt::format("--out {} already holds a run that can be resumed ({}{}): continue it with `talus run "
                      "--resume {}`, "
                      "or start over with --force (deletes its results)",
                      d, kCheckpointFile, status.empty() ? "" : ", summary.json says \"" + status + "\"", d));
    if (!status.empty())
      throw InputError(
          fmt::format("--out {} already holds a {} run (summary.json says status \"{}\"): choose "
                      "another --out, or pass --force to replace it (deletes its results)",
                      d, status == "completed" ? "finished" : status, status));
    throw InputError(
        fmt::format("--out {} already holds the files of a run that has no checkpoint to resume "
                    "from ({}): choose another --out, or pass --force to start over (deletes them)",
                    d, fmt::join(found, ", ")));
  }
  // The earlier run's results, so that nothing of it is taken for the new run's.
  for (const char* f : kRunMarkers) fs::remove(dir / f, ec);
  for (const char* f : {"particles.pvd", "walls.pvd"}) fs::remove(dir / f, ec);
  std::vector<fs::path> snapshots;
  for (const auto& e : fs::directory_iterator(dir / "vtk", ec)) {
    const std::string name = e.path().filename().string();
    if ((name.starts_with("particles_") || name.starts_with("walls_")) && name.ends_with(".vtp"))
      snapshots.push_back(e.path());
  }
  for (const auto& p : snapshots) fs::remove(p, ec);
  remove_stale_temporaries(dir);
}

namespace {

// Over MPI ranks: each rank's particles, and what it sent and waited per step (docs/scaling.md).
json rank_traffic(const System& sys) {
  const auto ranks = sys.traffic_by_rank();
  const double steps = static_cast<double>(std::max<std::int64_t>(1, sys.step_count()));
  json out = json::array();
  for (std::size_t r = 0; r < ranks.size(); ++r) {
    const CommTraffic& t = ranks[r].traffic;
    out.push_back({{"rank", r},
                   {"particles", ranks[r].owned},
                   {"messages_per_step", static_cast<double>(t.messages) / steps},
                   {"bytes_per_step", static_cast<double>(t.bytes) / steps},
                   {"collectives_per_step", static_cast<double>(t.collectives) / steps},
                   {"slab_x_m", {ranks[r].slab[0], ranks[r].slab[1]}},
                   {"mpi_s", t.mpi_s},
                   {"mpi_s_step_flags", ranks[r].waits.flags_s},
                   {"mpi_s_ghost_update", ranks[r].waits.ghosts_s},
                   {"mpi_s_force_records", ranks[r].waits.records_s}});
  }
  return out;
}

}  // namespace

json run_summary(const System& sys, const DerivedQuantities& d, const RunFacts& f) {
  const json ranks = sys.comm().size() > 1 ? rank_traffic(sys) : json();
  const Energy e = sys.kinetic_energy();
  const ParticleStore& ps = sys.writer_particles();  // (the sums are rank 0's, which writes them)
  Real vx = 0;
  for (const std::uint32_t i : ps.by_id()) vx += ps.v[i].x;
  // Every segment's timing but this one's comes from the checkpoint (facts.earlier).
  const SegmentTotals all = f.earlier.plus(f.wall_s, f.timed_s, f.timed_steps, sys.timers(), true);
  const auto per_s = [&](std::int64_t steps, double s) {
    return s > 0 ? static_cast<double>(d.particles) * static_cast<double>(steps) / s : 0.0;
  };
  json timers = json::object();
  for (int p = 0; p < static_cast<int>(Phase::count); ++p)
    timers[std::string(kPhaseNames[p])] = all.timers_s[p];
  return {
      {"status", f.status},
      {"talus_version", TALUS_VERSION},
      {"simd_target", simd::active()},
      {"particles", sys.n_particles()},
      {"steps", sys.step_count()},
      {"timed_steps", all.timed_steps},
      {"simulated_time_s", sys.time()},
      {"wall_time_s", all.wall_s},
      {"timed_phase_s", all.timed_s},
      {"particle_steps_per_s", per_s(all.timed_steps, all.timed_s)},
      {"threads", f.threads},
      {"neighbor_builds", sys.n_builds()},
      {"ke_translational_J", e.translational},
      {"ke_rotational_J", e.rotational},
      {"mean_vx_m_s", ps.n_owned() ? vx / static_cast<Real>(ps.n_owned()) : 0.0},
      {"mass_in_kg", f.mass_in},
      {"mass_present_kg", ps.owned_mass()},
      {"removed", sys.removed_count()},
      {"removed_mass_kg", sys.removed_mass()},
      {"timers_s", std::move(timers)},
      {"derived", derived_json(d)},
      {"segments", all.segments},
      {"segment_wall_time_s", f.wall_s},
      {"segment_timed_phase_s", f.timed_s},
      {"segment_timed_steps", f.timed_steps},
      {"segment_particle_steps_per_s", per_s(f.timed_steps, f.timed_s)},
      {"mpi_ranks", sys.comm().size()},
      {"mpi_traffic", ranks},
      {"mpi_balance", sys.comm().size() > 1 ? json{{"imbalance", sys.load_imbalance()},
                                                   {"cut_moves", sys.rebalances()},
                                                   {"moves_between_builds", sys.rebalances_between_builds()}}
                                            : json()}};
}

namespace {

/// A run without [flume]: one stage after the warm-up (the timed phase), writing
/// timeseries.csv, VTK snapshots and final_state.csv.
class PlainRun final : public StageHooks {
 public:
  PlainRun(const config::RunConfig& cfg, const RunOptions& opt)
      : cfg_(cfg),
        opt_(opt),
        wall_start_(std::chrono::steady_clock::now()),
        threads_(apply_threads(opt.threads)),
        built_(build_system(cfg)),
        sys_(*built_.system),
        clocks_{opt.out_dir, ProgressLine(opt.progress, opt.out_dir / "progress.json"),
                CheckpointClock(opt.checkpoint_every_s)} {}

  json run();

 private:
  static const std::vector<std::string>& columns();
  void start();
  void sample(System& sys) override;
  void checkpoint(const System& sys) override;
  std::int64_t segment_timed_steps() const;
  json finish(const std::string& status, const std::string& error);

  const config::RunConfig& cfg_;
  const RunOptions& opt_;
  std::chrono::steady_clock::time_point wall_start_, loop_start_;
  int threads_;
  BuiltSystem built_;
  System& sys_;
  RunClocks clocks_;
  PlainRunState state_;
  std::optional<io::CsvWriter> timeseries_;
  std::optional<SnapshotSeries> snapshots_;
  std::int64_t first_step_ = 0;
};

const std::vector<std::string>& PlainRun::columns() {
  static const std::vector<std::string> c{
      "time_s",    "step",    "ke_translational_J", "ke_rotational_J", "contacts", "wall_contacts",
      "particles", "removed", "removed_mass_kg",    "mass_present_kg"};
  return c;
}

// A fresh run sets up (which may still refuse the input: insertion, periodic sizes) before it
// claims and writes the folder; a resumed one restores the System and where each file stood.
void PlainRun::start() {
  const fs::path ts = opt_.out_dir / "timeseries.csv";
  if (opt_.resume) {
    const fs::path file = checkpoint_to_resume(opt_.out_dir);
    state_ = runner_state_from<PlainRunState>(read_checkpoint(file, sys_), file);
    if (io::writes_files()) remove_stale_temporaries(opt_.out_dir);  // (rank 0 alone over MPI ranks)
    timeseries_.emplace(io::CsvWriter::resume(ts, columns(), state_.timeseries_bytes));
  } else {
    sys_.setup();
    if (io::writes_files()) {  // (over MPI ranks rank 0 alone touches the folder)
      claim_out_dir(opt_.out_dir, opt_.replace);
      fs::create_directories(opt_.out_dir);
    }
    sys_.comm().any(false);  // the other ranks wait for the claim (an error there ends them all)
    io::write_file_atomic(opt_.out_dir / "config.resolved.toml", config::to_toml(cfg_));
    state_.mass_in_kg = sys_.writer_particles().owned_mass();
    timeseries_.emplace(ts, columns());
  }
  snapshots_.emplace(opt_.out_dir, state_.snapshots);
  first_step_ = sys_.step_count();
}

void PlainRun::sample(System& sys) {
  const Energy e = sys.kinetic_energy();
  const double contacts = static_cast<double>(sys.pair_contacts());
  const double wall_contacts = static_cast<double>(sys.wall_contacts());
  const ParticleStore& ps = sys.writer_particles();  // (rank 0 writes the row)
  const double row[] = {sys.time(),
                        static_cast<double>(sys.step_count()),
                        e.translational,
                        e.rotational,
                        contacts,
                        wall_contacts,
                        static_cast<double>(ps.n_owned()),
                        static_cast<double>(sys.removed_count()),
                        sys.removed_mass(),
                        ps.owned_mass()};
  timeseries_->row(row);
}

// Steps timed by this process: after the warm-up, and after the checkpoint when resuming.
std::int64_t PlainRun::segment_timed_steps() const {
  const std::int64_t warmup = cfg_.simulation.warmup_steps;
  return sys_.step_count() - std::max(std::min(warmup, sys_.step_count()), first_step_);
}

void PlainRun::checkpoint(const System& sys) {
  PlainRunState s = state_;
  s.timeseries_bytes = timeseries_->size();
  s.snapshots = snapshots_->state();
  s.earlier_segments = state_.earlier_segments.plus(seconds_since(wall_start_), seconds_since(loop_start_),
                                                    segment_timed_steps(), sys.timers(),
                                                    sys.step_count() >= cfg_.simulation.warmup_steps);
  write_checkpoint(opt_.out_dir / kCheckpointFile, sys, json(s));
}

json PlainRun::run() {
  start();
  const DerivedQuantities& d = built_.derived;
  RunLoop loop(sys_, *this, clocks_, cfg_.output.interval, cfg_.output.vtk_interval.value_or(0.0),
               *snapshots_);
  const StopRequest stop_request;  // SIGINT/SIGTERM: checkpoint and stop at the next chunk's end
  std::string status = "completed", error;
  try {
    if (!opt_.resume) {
      loop.sample();
      if (cfg_.output.vtk_interval.value_or(0.0) > 0) snapshots_->write(sys_, sys_.time());
    }
    const std::int64_t warmup = cfg_.simulation.warmup_steps;
    loop_start_ = std::chrono::steady_clock::now();
    if (sys_.step_count() < warmup && warmup < d.steps) {
      loop.run({"", warmup, {}, false, false});
      loop_start_ = std::chrono::steady_clock::now();  // the timed phase starts here (timers too)
      sys_.timers().reset();
    }
    loop.run({"", d.steps, {}, true, true});
  } catch (const InstabilityError& e) {
    status = "failed";
    error = e.what();
  } catch (const StoppedError& e) {
    status = "stopped";
    error = e.what();
  }
  return finish(status, error);
}

json PlainRun::finish(const std::string& status, const std::string& error) {
  clocks_.progress.finish();
  const double loop_s = seconds_since(loop_start_), wall_s = seconds_since(wall_start_);
  if (cfg_.output.write_final_state && status == "completed")
    io::write_particles_csv(opt_.out_dir / "final_state.csv", sys_.writer_particles());
  json summary = run_summary(
      sys_, built_.derived,
      {status, wall_s, loop_s, threads_, segment_timed_steps(), state_.mass_in_kg, state_.earlier_segments});
  if (!error.empty()) summary["error"] = error;
  io::write_file_atomic(opt_.out_dir / "summary.json", summary.dump(2) + "\n");
  if (status == "stopped") throw StoppedError(error);
  if (status != "completed") throw InstabilityError(error);
  std::error_code ec;
  if (io::writes_files()) fs::remove(opt_.out_dir / kCheckpointFile, ec);  // finished: nothing to resume
  return summary;
}

}  // namespace

json run_simulation(const config::RunConfig& cfg, const RunOptions& opt) {
  if (!cfg.flume) return PlainRun(cfg, opt).run();
  if (!opt.resume) {
    // What `talus check` validates (the plan, the first stage's System and its set-up), before
    // the folder is claimed: a refused configuration leaves nothing behind.
    DerivedQuantities ignored;
    check_flume(cfg, ignored);
    if (io::writes_files()) claim_out_dir(opt.out_dir, opt.replace);
    processes::barrier();  // the other ranks wait for the claim (an error there ends them all)
  }
  return run_flume(cfg, opt);
}

}  // namespace talus
