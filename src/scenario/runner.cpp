#include "scenario/runner.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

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

SegmentTotals earlier_segments(const json& runner_state) {
  SegmentTotals t;
  if (!runner_state.contains("earlier_segments")) return t;
  const json& e = runner_state.at("earlier_segments");
  t.segments = e.at("segments").get<int>();
  t.wall_s = e.at("wall_time_s").get<double>();
  t.timed_s = e.at("timed_phase_s").get<double>();
  t.timed_steps = e.at("timed_steps").get<std::int64_t>();
  const json& timers = e.at("timers_s");
  for (int p = 0; p < static_cast<int>(Phase::count); ++p)
    t.timers_s[p] = timers.value(std::string(kPhaseNames[p]), 0.0);
  return t;
}

json segment_totals_json(const SegmentTotals& earlier, double wall_s, double timed_s, std::int64_t timed_steps,
                         const Timers& timers, bool timed) {
  json t = json::object();
  for (int p = 0; p < static_cast<int>(Phase::count); ++p)
    t[std::string(kPhaseNames[p])] = earlier.timers_s[p] + (timed ? timers.get(static_cast<Phase>(p)) : 0.0);
  return {{"segments", earlier.segments + 1},
          {"wall_time_s", earlier.wall_s + wall_s},
          {"timed_phase_s", earlier.timed_s + (timed ? timed_s : 0.0)},
          {"timed_steps", earlier.timed_steps + (timed ? timed_steps : 0)},
          {"timers_s", t}};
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
      if (is_atomic_temporary(name) && !name.ends_with(mine) && e.is_regular_file(ec)) stale.push_back(e.path());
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
      throw InputError(fmt::format(
          "--out {} already holds a run that can be resumed ({}{}): continue it with `talus run --resume {}`, "
          "or start over with --force (deletes its results)",
          d, kCheckpointFile, status.empty() ? "" : ", summary.json says \"" + status + "\"", d));
    if (!status.empty())
      throw InputError(fmt::format("--out {} already holds a {} run (summary.json says status \"{}\"): choose "
                                   "another --out, or pass --force to replace it (deletes its results)",
                                   d, status == "completed" ? "finished" : status, status));
    throw InputError(fmt::format("--out {} already holds the files of a run that has no checkpoint to resume "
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

json run_summary(const System& sys, const DerivedQuantities& d, const RunFacts& f) {
  const Energy e = sys.kinetic_energy();
  const ParticleStore& ps = sys.particles();
  Real vx = 0;
  for (std::size_t i = 0; i < ps.n_owned(); ++i) vx += ps.v[i].x;
  // Every segment's timing but this one's comes from the checkpoint (facts.earlier).
  const SegmentTotals b = f.earlier.value_or(SegmentTotals{});
  json totals = segment_totals_json(b, f.wall_s, f.timed_s, f.timed_steps, sys.timers(), true);
  const auto timed_steps = totals["timed_steps"].get<std::int64_t>();
  const double timed_s = totals["timed_phase_s"].get<double>();
  const double psteps = static_cast<double>(d.particles) * static_cast<double>(timed_steps);
  json summary = {{"status", f.status},
                  {"talus_version", TALUS_VERSION},
                  {"simd_target", simd::active()},
                  {"particles", ps.n_owned()},
                  {"steps", sys.step_count()},
                  {"timed_steps", timed_steps},
                  {"simulated_time_s", sys.time()},
                  {"wall_time_s", totals["wall_time_s"]},
                  {"timed_phase_s", timed_s},
                  {"particle_steps_per_s", timed_s > 0 ? psteps / timed_s : 0.0},
                  {"threads", f.threads},
                  {"neighbor_builds", sys.n_builds()},
                  {"ke_translational_J", e.translational},
                  {"ke_rotational_J", e.rotational},
                  {"mean_vx_m_s", ps.n_owned() ? vx / static_cast<Real>(ps.n_owned()) : 0.0},
                  {"mass_in_kg", f.mass_in},
                  {"mass_present_kg", ps.owned_mass()},
                  {"removed", sys.removed_count()},
                  {"removed_mass_kg", sys.removed_mass()},
                  {"timers_s", std::move(totals["timers_s"])},
                  {"derived", derived_json(d)}};
  if (f.earlier) {
    const double segment_psteps = static_cast<double>(d.particles) * static_cast<double>(f.timed_steps);
    summary["segments"] = b.segments + 1;
    summary["segment_wall_time_s"] = f.wall_s;
    summary["segment_timed_phase_s"] = f.timed_s;
    summary["segment_timed_steps"] = f.timed_steps;
    summary["segment_particle_steps_per_s"] = f.timed_s > 0 ? segment_psteps / f.timed_s : 0.0;
  }
  return summary;
}

json run_simulation(const config::RunConfig& cfg, const RunOptions& opt) {
  if (cfg.flume) {
    if (!opt.resume) {
      // What `talus check` validates (the plan, the first stage's System and its set-up), before
      // the folder is claimed: a refused configuration leaves nothing behind.
      DerivedQuantities ignored;
      check_flume(cfg, ignored);
      claim_out_dir(opt.out_dir, opt.replace);
    }
    return run_flume(cfg, opt);
  }
  const auto wall_start = std::chrono::steady_clock::now();
  const int threads = apply_threads(opt.threads);
  BuiltSystem built = build_system(cfg);
  System& sys = *built.system;
  const DerivedQuantities& d = built.derived;

  const fs::path checkpoint_file = opt.out_dir / kCheckpointFile;
  json resumed;  // the runner state of the checkpoint, when resuming
  if (opt.resume) {
    resumed = read_checkpoint(checkpoint_to_resume(opt.out_dir), sys);
    remove_stale_temporaries(opt.out_dir);
  } else {
    sys.setup();  // may still refuse the input (insertion, periodic sizes): before anything is written
    claim_out_dir(opt.out_dir, opt.replace);
    fs::create_directories(opt.out_dir);
    io::write_file_atomic(opt.out_dir / "config.resolved.toml", config::to_toml(cfg));
  }
  const SegmentTotals earlier = earlier_segments(resumed);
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
  const std::int64_t warmup = cfg.simulation.warmup_steps;
  const std::int64_t first_step = sys.step_count();
  auto loop_start = std::chrono::steady_clock::now();
  // Steps timed by this process: after the warm-up, and after the checkpoint when resuming.
  auto segment_timed_steps = [&]() {
    return sys.step_count() - std::max(std::min(warmup, sys.step_count()), first_step);
  };
  auto runner_state = [&]() {
    return json{{"mass_in_kg", mass_in},
                {"timeseries_bytes", ts.size()},
                {"snapshot", snapshot},
                {"pvd_particles", pvd_particles ? pvd_particles->entries() : PvdEntries{}},
                {"pvd_walls", pvd_walls ? pvd_walls->entries() : PvdEntries{}},
                {"earlier_segments", segment_totals_json(earlier, seconds_since(wall_start), seconds_since(loop_start),
                                                         segment_timed_steps(), sys.timers(),
                                                         sys.step_count() >= warmup)}};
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
  const StopRequest stop_request;  // SIGINT/SIGTERM: checkpoint and stop at the next chunk's end
  CheckpointClock checkpoint_clock(opt.checkpoint_every_s);
  loop_start = std::chrono::steady_clock::now();
  ProgressLine progress(opt.progress, opt.out_dir / "progress.json");
  progress.restart(sys.step_count());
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

  json summary = run_summary(sys, d, {status, wall_s, loop_s, threads, segment_timed_steps(), mass_in, earlier});
  if (!error.empty()) summary["error"] = error;
  io::write_file_atomic(opt.out_dir / "summary.json", summary.dump(2) + "\n");
  if (status == "stopped") throw StoppedError(error);
  if (status != "completed") throw InstabilityError(error);
  std::error_code ec;
  fs::remove(checkpoint_file, ec);  // finished: nothing left to resume
  return summary;
}

}  // namespace talus
