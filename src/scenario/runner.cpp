#include "scenario/runner.hpp"

#include <omp.h>

#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/parallel.hpp"
#include "core/simd.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_writer.hpp"
#include "io/particle_csv.hpp"
#include "io/vtk.hpp"
#include "scenario/build.hpp"
#include "scenario/checkpoint.hpp"
#include "scenario/flume_run.hpp"
#include "scenario/progress.hpp"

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

std::vector<io::WallPolygon> wall_polygons(const System& sys) {
  std::vector<io::WallPolygon> polys;
  const Vec3 ext = sys.box().hi - sys.box().lo;
  const Real extent = std::max({ext.x, ext.y, ext.z});
  for (const Wall& w : sys.walls()) {
    if (!w.active_at(sys.time())) continue;
    for (auto& p : w.outline(extent)) polys.push_back({w.name(), std::move(p)});
  }
  return polys;
}

json derived_json(const DerivedQuantities& d) {
  json ct = json::array();
  for (const auto& c : d.contact_times)
    ct.push_back({{"pair", c.pair}, {"duration_s", c.duration}, {"max_overlap_m", c.max_overlap},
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

json run_summary(const System& sys, const DerivedQuantities& d, const RunFacts& f) {
  const Energy e = sys.kinetic_energy();
  const ParticleStore& ps = sys.particles();
  Real vx = 0;
  for (std::size_t i = 0; i < ps.n_owned(); ++i) vx += ps.v[i].x;
  json timers = json::object();
  for (int p = 0; p < static_cast<int>(Phase::count); ++p)
    timers[std::string(kPhaseNames[p])] = sys.timers().get(static_cast<Phase>(p));
  const double psteps = static_cast<double>(d.particles) * static_cast<double>(f.timed_steps);
  return {{"status", f.status},
          {"talus_version", TALUS_VERSION},
          {"simd_target", simd::active()},
          {"particles", ps.n_owned()},
          {"steps", sys.step_count()},
          {"timed_steps", f.timed_steps},
          {"simulated_time_s", sys.time()},
          {"wall_time_s", f.wall_s},
          {"timed_phase_s", f.timed_s},
          {"particle_steps_per_s", f.timed_s > 0 ? psteps / f.timed_s : 0.0},
          {"threads", f.threads},
          {"neighbor_builds", sys.n_builds()},
          {"ke_translational_J", e.translational},
          {"ke_rotational_J", e.rotational},
          {"mean_vx_m_s", ps.n_owned() ? vx / static_cast<Real>(ps.n_owned()) : 0.0},
          {"mass_in_kg", f.mass_in},
          {"mass_present_kg", ps.owned_mass()},
          {"removed", sys.removed_count()},
          {"removed_mass_kg", sys.removed_mass()},
          {"timers_s", timers},
          {"derived", derived_json(d)}};
}

json run_simulation(const config::RunConfig& cfg, const RunOptions& opt) {
  if (cfg.flume) return run_flume(cfg, opt);
  const int threads = apply_threads(opt.threads);
  BuiltSystem built = build_system(cfg);
  System& sys = *built.system;
  const DerivedQuantities& d = built.derived;

  fs::create_directories(opt.out_dir);
  const fs::path checkpoint_file = opt.out_dir / kCheckpointFile;
  json resumed;  // the runner state of the checkpoint, when resuming
  const auto wall_start = std::chrono::steady_clock::now();
  if (opt.resume) {
    resumed = read_checkpoint(checkpoint_to_resume(opt.out_dir), sys);
  } else {
    io::write_file_atomic(opt.out_dir / "config.resolved.toml", config::to_toml(cfg));
    std::error_code ec;
    fs::remove(checkpoint_file, ec);  // a fresh run: an older checkpoint here is not its own
    sys.setup();
  }
  const Real mass_in = opt.resume ? resumed.at("mass_in_kg").get<Real>() : sys.particles().owned_mass();

  const Real dt = sys.dt();
  const auto every = [dt](Real interval) {
    return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(interval / dt)));
  };
  const std::int64_t sample_every = every(cfg.output.interval);
  const std::int64_t vtk_every = cfg.output.vtk_interval ? every(*cfg.output.vtk_interval) : 0;

  const std::vector<std::string> ts_columns{"time_s", "step", "ke_translational_J", "ke_rotational_J",
                                            "contacts", "wall_contacts", "particles", "removed",
                                            "removed_mass_kg", "mass_present_kg"};
  io::CsvWriter ts = opt.resume ? io::CsvWriter::resume(opt.out_dir / "timeseries.csv", ts_columns,
                                                        resumed.at("timeseries_bytes").get<std::uintmax_t>())
                                : io::CsvWriter(opt.out_dir / "timeseries.csv", ts_columns);
  std::unique_ptr<io::PvdSeries> pvd_particles, pvd_walls;
  using PvdEntries = std::vector<std::pair<double, std::string>>;
  if (vtk_every) {
    fs::create_directories(opt.out_dir / "vtk");
    pvd_particles = std::make_unique<io::PvdSeries>(
        opt.out_dir / "particles.pvd", opt.resume ? resumed.at("pvd_particles").get<PvdEntries>() : PvdEntries{});
    pvd_walls = std::make_unique<io::PvdSeries>(
        opt.out_dir / "walls.pvd", opt.resume ? resumed.at("pvd_walls").get<PvdEntries>() : PvdEntries{});
  }
  ParticleStore last_good = sys.particles();
  Real last_good_time = sys.time();
  std::int64_t snapshot = opt.resume ? resumed.at("snapshot").get<std::int64_t>() : 0;
  auto runner_state = [&]() {
    return json{{"mass_in_kg", mass_in},
                {"timeseries_bytes", ts.size()},
                {"snapshot", snapshot},
                {"pvd_particles", pvd_particles ? pvd_particles->entries() : PvdEntries{}},
                {"pvd_walls", pvd_walls ? pvd_walls->entries() : PvdEntries{}}};
  };

  auto sample = [&]() {
    ScopedTimer timer(sys.timers(), Phase::output);
    const Energy e = sys.kinetic_energy();
    const ParticleStore& ps = sys.particles();
    const double row[] = {sys.time(),
                          static_cast<double>(sys.step_count()),
                          e.translational,
                          e.rotational,
                          static_cast<double>(sys.pair_contacts()),
                          static_cast<double>(sys.wall_contacts()),
                          static_cast<double>(ps.n_owned()),
                          static_cast<double>(sys.removed_count()),
                          sys.removed_mass(),
                          ps.owned_mass()};
    ts.row(row);
    last_good = ps;
    last_good_time = sys.time();
  };
  auto write_vtk = [&]() {
    ScopedTimer timer(sys.timers(), Phase::output);
    const std::string pname = fmt::format("vtk/particles_{:06d}.vtp", snapshot);
    const std::string wname = fmt::format("vtk/walls_{:06d}.vtp", snapshot);
    io::write_particles_vtp(opt.out_dir / pname, sys.particles());
    io::write_walls_vtp(opt.out_dir / wname, wall_polygons(sys));
    pvd_particles->add(sys.time(), pname);
    pvd_walls->add(sys.time(), wname);
    ++snapshot;
  };

  if (!opt.resume) {
    sample();
    if (vtk_every) write_vtk();
  }
  const std::int64_t first_step = sys.step_count();
  const StopRequest stop_request;  // SIGINT/SIGTERM: checkpoint and stop at the next chunk's end
  CheckpointClock checkpoint_clock(opt.checkpoint_every_s);
  auto loop_start = std::chrono::steady_clock::now();
  ProgressLine progress(opt.progress, opt.out_dir / "progress.json");
  progress.restart(sys.step_count());
  const std::int64_t warmup = cfg.simulation.warmup_steps;
  std::string status = "completed";
  std::string error;
  try {
    // Advance to the next step where something is written (a sample, a snapshot, the end of the
    // warm-up, a progress check every 256 steps): System::advance fuses the half-kicks between.
    std::int64_t s = sys.step_count();
    constexpr std::int64_t kProgressEvery = 256;
    while (s < d.steps) {
      std::int64_t next = d.steps;
      for (const std::int64_t period : {sample_every, vtk_every, kProgressEvery})
        if (period > 0) next = std::min(next, (s / period + 1) * period);
      if (warmup > s) next = std::min(next, warmup);
      sys.advance(next - s);
      s = next;
      if (s == warmup) {  // the timed phase starts here (timers too)
        loop_start = std::chrono::steady_clock::now();
        progress.restart(s);
        sys.timers().reset();
      }
      if (s % sample_every == 0 || s == d.steps) sample();
      if (vtk_every && (s % vtk_every == 0 || s == d.steps)) write_vtk();
      if (s % kProgressEvery == 0) {
        progress.update("", sys.time(), s, d.steps, d.steps - s);
        if (s < d.steps && checkpoint_clock.due()) {
          ScopedTimer timer(sys.timers(), Phase::output);
          write_checkpoint(checkpoint_file, sys, runner_state());
          checkpoint_clock.reset();
        }
      }
      if (StopRequest::requested() && s < d.steps) {
        write_checkpoint(checkpoint_file, sys, runner_state());
        status = "stopped";
        error = stopped_message(s, sys.time(), opt.out_dir);
        break;
      }
    }
  } catch (const InstabilityError& ex) {
    status = "failed";
    error = ex.what();
    io::write_particles_csv(opt.out_dir / "last_good_state.csv", last_good);
    io::write_file_atomic(opt.out_dir / "failure.json",
                          json{{"error", error}, {"step", sys.step_count()}, {"time_s", sys.time()},
                               {"last_good_time_s", last_good_time}, {"last_good_state", "last_good_state.csv"}}
                              .dump(2));
  }
  progress.finish();
  const auto end = std::chrono::steady_clock::now();
  const double loop_s = std::chrono::duration<double>(end - loop_start).count();
  const double wall_s = std::chrono::duration<double>(end - wall_start).count();
  if (cfg.output.write_final_state && status == "completed")
    io::write_particles_csv(opt.out_dir / "final_state.csv", sys.particles());

  // Steps timed by this process: after the warm-up, and after the checkpoint when resuming.
  const std::int64_t timed_steps =
      sys.step_count() - std::max(std::min(warmup, sys.step_count()), first_step);
  json summary = run_summary(sys, d, {status, wall_s, loop_s, threads, timed_steps, mass_in});
  if (!error.empty()) summary["error"] = error;
  io::write_file_atomic(opt.out_dir / "summary.json", summary.dump(2) + "\n");
  if (status == "stopped") throw StoppedError(error);
  if (status != "completed") throw InstabilityError(error);
  std::error_code ec;
  fs::remove(checkpoint_file, ec);  // finished: nothing left to resume
  return summary;
}

}  // namespace talus
