#include "scenario/flume_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>

#include <fmt/format.h>

#include "analysis/deadzone.hpp"
#include "analysis/pictures.hpp"
#include "analysis/recorder.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "domain/comm.hpp"
#include "io/atomic_file.hpp"
#include "io/particle_csv.hpp"
#include "io/vtk.hpp"
#include "scenario/checkpoint.hpp"
#include "scenario/flume.hpp"
#include "scenario/progress.hpp"
#include "scenario/run_loop.hpp"
#include "scenario/run_state.hpp"

namespace talus {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr Real kNaN = std::numeric_limits<Real>::quiet_NaN();

std::size_t wall_index(const System& sys, const std::string& name) {
  for (std::size_t k = 0; k < sys.walls().size(); ++k)
    if (sys.walls()[k].name() == name) return k;
  return sys.walls().size();
}

/// Friction of the particle material with itself (tan phi' of the Savage number).
Real particle_friction(const config::RunConfig& cfg) {
  for (const auto& c : cfg.contacts)
    if (c.material_a == cfg.flume->material && c.material_b == cfg.flume->material) return c.friction;
  return kNaN;
}

/// The run: one system at a time (fill, then flow), one recorder and output folder throughout.
class FlumeRun final : public StageHooks {
 public:
  FlumeRun(const config::RunConfig& cfg, const RunOptions& opt, FlumePlan plan)
      : cfg_(cfg),
        f_(*cfg.flume),
        opt_(opt),
        plan_(std::move(plan)),
        clocks_{opt.out_dir, ProgressLine(opt.progress, opt.out_dir / "progress.json"),
                CheckpointClock(opt.checkpoint_every_s)},
        checkpoint_file_(opt.out_dir / kCheckpointFile) {}

  json run(const RunFacts& base_facts);

 private:
  // StageHooks
  void sample(System& sys) override;
  void checkpoint(const System& sys) override;
  double run_time(const System& sys) const override { return st_.clock_offset_s + sys.time(); }
  std::int64_t run_step(const System& sys) const override { return st_.step_offset + sys.step_count(); }

  // The two systems and their stages.
  void run_fill(const RunFacts& base_facts);
  Real settle(RunLoop& loop, System& sys);
  void write_settled(const System& sys, Real ke_per);
  json run_flow(const RunFacts& base_facts);
  std::string flow_stages(RunLoop& loop, System& sys);
  std::vector<StepEvent> flow_events(const System& sys, bool resume);
  std::int64_t stage(RunLoop& loop, const std::string& name, std::int64_t last,
                     std::function<bool()> done = {});
  bool finished_before_checkpoint(const std::string& name) const;
  std::int64_t step_after_release(const System& sys, Real after) const {
    return static_cast<std::int64_t>(std::llround((plan_.release_time + after) / sys.dt()));
  }

  // Start, stop, end.
  void start(System& sys, bool resume);
  void write_stopped_summary(const System& sys, const DerivedQuantities& d, RunFacts facts,
                             const StoppedError& e);
  void write_end_outputs(const System& sys, bool completed);
  json summary(const System& sys, const DerivedQuantities& d, RunFacts facts,
               const std::string& end_condition);
  json dimensionless_numbers() const;
  json geometry() const;

  // Measurements and pictures.
  analysis::RecorderSetup recorder_setup() const;
  Real after_release(const System& sys) const { return st_.in_flow ? sys.time() - plan_.release_time : kNaN; }
  Real bulk_density(const ParticleStore& ps) const {
    return analysis::bulk_density(ps, -f_.hopper_length, 0.0, f_.width, 2 * plan_.delta);
  }
  void write_deadzone(const System& sys, Real after) const;
  void picture(const System& sys, const std::string& stem, const std::string& title);
  void animation_frame(const ParticleStore& ps, Real after);
  void animation();
  /// A flume writes VTK snapshots unless told otherwise (`output.vtk_interval = 0`): what a user
  /// opens in ParaView after the built-in quick look.
  Real vtk_interval() const { return cfg_.output.vtk_interval.value_or(kFlumeVtkInterval); }
  static constexpr Real kFlumeVtkInterval = 0.02;  // s

  const config::RunConfig& cfg_;
  const config::Flume& f_;
  const RunOptions& opt_;
  FlumePlan plan_;
  RunClocks clocks_;
  std::filesystem::path checkpoint_file_;
  FlumeRunState st_;                                 // what the checkpoint keeps (run_state.hpp)
  std::string resume_stage_, resumed_phase_;         // the checkpoint's stage and system
  std::optional<analysis::FlumeRecorder> recorder_;  // from the first system run (or resumed)
  std::optional<analysis::MassLedger> ledger_;       // of the system running
  std::optional<SnapshotSeries> snapshots_;
  RunLoop* loop_ = nullptr;  // of the system running
  // This segment's clocks (the flow loop is the timed phase).
  std::chrono::steady_clock::time_point wall_start_{}, loop_start_{};
  bool timing_ = false;
  std::int64_t first_timed_step_ = 0;
};

/// Which stages a resumed run has already finished: those before the checkpoint's.
bool FlumeRun::finished_before_checkpoint(const std::string& name) const {
  if (resume_stage_.empty()) return false;
  static const std::vector<std::string> order{"fill", "settle", "tilt", "flow", "after_impact"};
  const auto at = [&](const std::string& s) {
    return std::find(order.begin(), order.end(), s) - order.begin();
  };
  return at(name) < at(resume_stage_);
}

std::int64_t FlumeRun::stage(RunLoop& loop, const std::string& name, std::int64_t last,
                             std::function<bool()> done) {
  st_.stage = name;
  return loop.run({name, last, std::move(done)});
}

void FlumeRun::checkpoint(const System& sys) {
  FlumeRunState s = st_;
  s.snapshots = snapshots_->state();
  s.events_done.clear();
  for (const StepEvent& e : loop_->events()) s.events_done.push_back(e.done);
  // The timing of the segments so far travels too: summary.json's totals cover every segment.
  s.earlier_segments =
      st_.earlier_segments.plus(seconds_since(wall_start_), timing_ ? seconds_since(loop_start_) : 0.0,
                                timing_ ? sys.step_count() - first_timed_step_ : 0, sys.timers(), timing_);
  write_checkpoint(checkpoint_file_, sys, json(s), [&](BinaryWriter& w) {
    w.section("recorder");
    recorder_->save(w);
    w.section("mass ledger");
    ledger_->save(w);
  });
}

/// Sets `sys` up, or, resuming the system the checkpoint was taken in, restores it, the recorder
/// and the ledger from there.
void FlumeRun::start(System& sys, bool resume) {
  const auto ledger = [&] {
    return analysis::MassLedger(sys.writer_particles(), plan_.geometry.foot.x, plan_.geometry.tip.x,
                                plan_.geometry.tip.z);
  };
  if (!resume) {
    sys.setup();
    if (!recorder_) recorder_.emplace(opt_.out_dir, recorder_setup());
    ledger_.emplace(ledger());
    return;
  }
  read_checkpoint(checkpoint_file_, sys, [&](BinaryReader& r) {
    r.section("recorder");
    recorder_.emplace(opt_.out_dir, recorder_setup(), r);
    r.section("mass ledger");
    ledger_.emplace(ledger());
    ledger_->restore(r);
  });
}

/// summary.json of a run stopped by a signal (what the sweep reads: resumable, not done).
void FlumeRun::write_stopped_summary(const System& sys, const DerivedQuantities& d, RunFacts facts,
                                     const StoppedError& e) {
  clocks_.progress.finish();
  facts.status = "stopped";
  facts.mass_in = st_.mass_in_kg;
  facts.earlier = st_.earlier_segments;
  json summary = run_summary(sys, d, facts);
  summary["error"] = e.what();
  summary["stage"] = st_.stage;
  summary["stages"] = st_.stages;
  io::write_file_atomic(opt_.out_dir / "summary.json", summary.dump(2) + "\n");
}

analysis::RecorderSetup FlumeRun::recorder_setup() const {
  const FlumeGeometry& g = plan_.geometry;
  analysis::RecorderSetup s;
  s.barrier_normal = g.normal;
  // The deflector plate runs from the top to the tip; its normal away from the base.
  Vec3 along{g.tip.x - g.top.x, 0, g.tip.z - g.top.z};
  if (norm(along) > 0) along = along / norm(along);
  Vec3 n{-along.z, 0, along.x};
  if (n.z < 0) n = -n;
  s.deflector_normal = g.has_deflector ? n : Vec3{0, 0, 1};
  s.plane_u_x = plan_.region_u.x_min_on_base();
  s.station_distance = f_.stations;
  for (const auto& slab : plan_.stations) s.station_x.push_back(slab.point.x);
  return s;
}

void FlumeRun::sample(System& sys) {
  analysis::FlumeSample s;
  s.stage = st_.stage;
  s.time = run_time(sys);
  s.after_release = after_release(sys);
  s.step = run_step(sys);
  const Energy e = sys.kinetic_energy();
  s.ke_translational = e.translational;
  s.ke_rotational = e.rotational;
  const std::vector<Vec3> forces = sys.wall_force();
  const std::size_t b = wall_index(sys, "barrier"), d = wall_index(sys, "deflector");
  if (b < forces.size()) s.barrier_force = forces[b];
  if (d < forces.size()) s.deflector_force = forces[d];
  // The measurements of the particles are rank 0's, which alone holds them all over MPI ranks
  // (System::writer_particles); it sends the others its sample, so that every rank's recorder
  // sees the same one and takes the same decisions (impact ends the flow stage).
  const ParticleStore& ps = sys.writer_particles();
  const bool measures = sys.comm().rank() == 0;
  if (measures) {
    s.u = analysis::region_stats(ps, plan_.region_u);
    s.d = analysis::region_stats(ps, plan_.region_d);
    s.front = analysis::flow_front(ps, plan_.geometry.foot.x, f_.front_fraction);
    s.depth_u = analysis::flow_depth(ps, plan_.region_u, f_.width, plan_.delta, f_.depth_solid_fraction);
    for (const auto& slab : plan_.stations)
      s.stations.push_back(analysis::flow_station(ps, slab, f_.width, plan_.delta, f_.depth_solid_fraction));
    s.mass = ledger_->update(ps);
  }
  if (sys.comm().size() > 1) {
    const std::string sent = sys.comm().first_message(measures ? analysis::sample_bytes(s) : std::string());
    if (!measures) s = analysis::sample_from_bytes(sent);
  }
  const Real dt_sample = s.time - st_.last_sample_time_s;
  s.discharge = dt_sample > 0 ? s.mass.crossed / dt_sample : 0.0;
  st_.last_sample_time_s = s.time;
  recorder_->record(s);
  if (s.after_release >= 0) animation_frame(ps, s.after_release);
}

// The frames of pictures/flow.gif: the frame of every multiple k of animation_interval that a
// sample has passed, named by k, so that a resumed run writes on where the stopped one was.
void FlumeRun::animation_frame(const ParticleStore& ps, Real after) {
  if (!(f_.animation_interval > 0) || !io::writes_files()) return;
  const auto k = static_cast<std::int64_t>(std::floor(after / f_.animation_interval + 1e-9));
  const fs::path file = opt_.out_dir / "pictures" / "frames" / fmt::format("frame_{:05d}.bin", k);
  if (fs::exists(file)) return;
  fs::create_directories(file.parent_path());
  analysis::write_side_frame(file, ps);
}

// pictures/flow.gif from the frames written: at half speed, coloured by speed up to about the
// speed of a frictionless slide from the back of the hopper to the barrier, sqrt(2 g L sin theta).
void FlumeRun::animation() {
  if (!io::writes_files()) return;  // (the frames are rank 0's)
  const fs::path dir = opt_.out_dir / "pictures";
  std::error_code ec;
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir / "frames", ec))
    if (e.path().extension() == ".bin") files.push_back(e.path().filename().string());
  if (files.empty()) return;
  std::sort(files.begin(), files.end());
  std::vector<analysis::Frame> frames;
  for (const auto& name : files) {
    const Real t = std::stod(name.substr(6, 5)) * f_.animation_interval;
    frames.push_back({"frames/" + name, fmt::format("t = {:.2f} s after gate removal", t)});
  }
  const Real run = f_.hopper_length + f_.gate_to_barrier;
  const Real v_max = std::ceil(2 * std::sqrt(2 * f_.gravity * run * std::sin(plan_.geometry.slope))) / 2;
  const Real z_hi = std::max(analysis::side_frame_top(dir / frames.front().file), plan_.geometry.highest) +
                    2 * plan_.delta;  // the top of the bed at release, the structure always in
  const int delay = std::clamp(static_cast<int>(std::lround(200 * f_.animation_interval)), 2, 100);
  if (analysis::side_animation(dir, "flow", frames, side_segments(plan_, false),
                               -f_.hopper_length - plan_.delta, plan_.channel_end, z_hi, v_max, delay)) {
    st_.pictures.push_back((dir / "flow.gif").string());
    log::info("animation: {} frames -> {}", frames.size(), (dir / "flow.gif").string());
  }
}

void FlumeRun::write_deadzone(const System& sys, Real after) const {
  const std::string t = fmt::format("{:.3f}", after);
  const auto line = analysis::deadzone_surface(sys.writer_particles(), 0.0, plan_.geometry.foot.x,
                                               plan_.delta, f_.deadzone_speed);
  const Real D = f_.gate_to_barrier;
  std::string csv = "x_m,z_m,x_from_gate_over_gate_to_barrier,z_over_gate_to_barrier,static_particles\n";
  for (const auto& p : line)
    csv += fmt::format("{:.6g},{:.6g},{:.6g},{:.6g},{}\n", p.x, p.z, p.x / D, p.z / D, p.count);
  io::write_file_atomic(opt_.out_dir / fmt::format("deadzone_{}.csv", t), csv);
  log::info(
      "deadzone at t = {} s after release: {} columns, surface up to {:.4g} m from the barrier "
      "(speed < {} m/s) -> deadzone_{}.csv",
      t, line.size(), line.empty() ? 0.0 : plan_.geometry.foot.x - line.back().x + plan_.delta / 2,
      f_.deadzone_speed, t);
}

void FlumeRun::picture(const System& sys, const std::string& stem, const std::string& title) {
  const fs::path dir = opt_.out_dir / "pictures";
  if (io::writes_files()) fs::create_directories(dir);
  const bool gate = sys.walls()[wall_index(sys, "gate")].active_at(sys.time());
  // Up to the highest grain (not the tall hopper walls of the fill column), the structure always in.
  Real z_hi = plan_.geometry.highest + 2 * plan_.delta;
  const ParticleStore& ps = sys.writer_particles();
  for (std::size_t i = 0; i < ps.n_owned(); ++i)
    z_hi = std::max(z_hi, ps.x[i].z + ps.radius[i] + plan_.delta);
  if (analysis::side_view(dir, stem, ps, side_segments(plan_, gate), title, -f_.hopper_length - plan_.delta,
                          plan_.channel_end, z_hi))
    st_.pictures.push_back((dir / (stem + ".png")).string());
}

json FlumeRun::run(const RunFacts& base_facts) {
  wall_start_ = std::chrono::steady_clock::now();
  const StopRequest stop_request;  // SIGINT/SIGTERM: checkpoint and stop at the next chunk's end
  st_.settled_state = f_.settled_state;
  if (opt_.resume) {
    st_ = runner_state_from<FlumeRunState>(read_checkpoint_runner(checkpoint_to_resume(opt_.out_dir)),
                                           checkpoint_file_);
    resume_stage_ = st_.stage;
    resumed_phase_ = st_.phase;
  } else {
    std::error_code ec;
    if (io::writes_files()) fs::remove(checkpoint_file_, ec);  // a fresh run: an older one is not its own
    st_.phase = st_.settled_state.empty() ? "fill" : "flow";
  }
  snapshots_.emplace(opt_.out_dir, st_.snapshots);
  if (st_.phase == "fill") run_fill(base_facts);
  return run_flow(base_facts);
}

// Fill and settle: an instability stops the run (exit 3) with the rows written so far and the
// failure files naming the stage (RunLoop); a stop writes the summary of a resumable run.
void FlumeRun::run_fill(const RunFacts& base_facts) {
  const bool resume = opt_.resume && resumed_phase_ == "fill";
  BuiltSystem fill = build_system(plan_.fill);
  System& sys = *fill.system;
  start(sys, resume);
  RunLoop loop(sys, *this, clocks_, cfg_.output.interval, vtk_interval(), *snapshots_);
  loop_ = &loop;
  try {
    if (!resume) {
      st_.stage = "fill";
      loop.sample();
    }
    const auto fill_end = static_cast<std::int64_t>(std::ceil(plan_.fill_time / sys.dt()));
    if (!finished_before_checkpoint("fill")) {
      stage(loop, "fill", fill_end);
      log::info(
          "fill: ended at t = {:.4f} s, the free-fall time sqrt(2 H / g) of the column top (H = {:.4g} m)",
          sys.time(), plan_.column_height);
    }
    write_settled(sys, settle(loop, sys));
  } catch (const StoppedError& e) {
    RunFacts facts = base_facts;
    facts.wall_s = seconds_since(wall_start_);
    write_stopped_summary(sys, fill.derived, facts, e);
    throw;
  }
  loop_ = nullptr;
  st_.phase = "flow";
}

/// The settle stage: until the mean kinetic energy per particle falls below
/// settle_ke_per_particle, or settle_max_time; returns that energy at the end.
Real FlumeRun::settle(RunLoop& loop, System& sys) {
  const auto settle_end =
      static_cast<std::int64_t>(std::ceil((plan_.fill_time + f_.settle_max_time) / sys.dt()));
  const Real n = static_cast<Real>(f_.particles);
  // Set at every sample of the stage, its last included (a resumed settle samples again before it
  // can end).
  Real ke_per = 0;
  stage(loop, "settle", settle_end, [&] {
    const Energy e = sys.kinetic_energy();
    ke_per = (e.translational + e.rotational) / n;
    return ke_per < f_.settle_ke_per_particle;
  });
  if (ke_per < f_.settle_ke_per_particle)
    log::info(
        "settle: ended at t = {:.4f} s, kinetic energy per particle {:.3g} J < settle_ke_per_particle = "
        "{:.3g} J",
        sys.time(), ke_per, f_.settle_ke_per_particle);
  else
    log::warn(
        "settle: not settled by t = {:.4f} s (fill time + settle_max_time): kinetic energy per particle "
        "{:.3g} J >= settle_ke_per_particle = {:.3g} J; going on from this state",
        sys.time(), ke_per, f_.settle_ke_per_particle);
  return ke_per;
}

/// settled_state.csv and .json, the stage ends, the clock offsets of the flow system.
void FlumeRun::write_settled(const System& sys, Real ke_per) {
  const bool settled = ke_per < f_.settle_ke_per_particle;
  ParticleStore settled_ps = sys.writer_particles();  // (rank 0's: it writes the files)
  st_.bulk_density_kg_m3 = bulk_density(settled_ps);
  st_.settled_state = (opt_.out_dir / "settled_state.csv").string();
  // Positions are wrapped into the periodic width only at neighbour rebuilds; the file must hold
  // them inside [0, width) to be read back as an insert.
  settled_ps.clear_ghosts();
  for (std::size_t i = 0; i < settled_ps.n_owned(); ++i)
    settled_ps.x[i].y -= f_.width * std::floor(settled_ps.x[i].y / f_.width);
  io::write_particles_csv(st_.settled_state, settled_ps);
  const auto optional = [](const std::optional<Real>& v) { return v ? json(*v) : json(nullptr); };
  const json meta = {{"particles", sys.n_particles()},
                     {"radius_m", f_.radius},
                     {"width_m", f_.width},
                     {"hopper_length_m", f_.hopper_length},
                     {"hopper_volume_m3", plan_.hopper_volume},
                     {"bulk_density_kg_m3", st_.bulk_density_kg_m3},
                     {"settled", settled},
                     {"time_s", sys.time()},
                     {"kinetic_energy_per_particle_J", ke_per},
                     {"fill_friction", optional(f_.fill_friction)},
                     {"fill_rolling_friction", optional(f_.fill_rolling_friction)}};
  io::write_file_atomic(opt_.out_dir / "settled_state.json", meta.dump(2) + "\n");
  log::info("settled state: {} (bulk density {:.1f} kg/m^3)", st_.settled_state, st_.bulk_density_kg_m3);
  st_.stages["fill_end_s"] = plan_.fill_time;
  st_.stages["settle_end_s"] = sys.time();
  st_.stages["settled"] = settled;
  st_.stages["kinetic_energy_per_particle_at_settle_J"] = ke_per;
  st_.clock_offset_s = sys.time();
  st_.step_offset = sys.step_count();
  st_.stages["fill_settle_steps"] = sys.step_count();
  picture(sys, "settled", "settled hopper");
  processes::barrier();  // the other ranks read settled_state.csv next (run_flow)
}

/// The flow's pictures and dead-zone profiles at their times after release; resuming, those the
/// stopped run wrote are done.
std::vector<StepEvent> FlumeRun::flow_events(const System& sys, bool resume) {
  std::vector<StepEvent> events;
  for (const Real t : f_.deadzone_times)
    events.push_back({step_after_release(sys, t), fmt::format("deadzone at t = {} s after release", t),
                      [this, t](const System& s) { write_deadzone(s, t); }});
  for (const Real t : f_.picture_times) {
    const std::string at = fmt::format("{:.3f}", t);
    events.push_back({step_after_release(sys, t), fmt::format("picture at t = {} s after release", t),
                      [this, at](const System& s) {
                        picture(s, "side_" + at, fmt::format("t = {} s after gate removal", at));
                      }});
  }
  if (resume) {
    if (st_.events_done.size() != events.size())
      throw InputError(fmt::format("checkpoint {}: {} events recorded, the configuration has {}",
                                   checkpoint_file_.string(), st_.events_done.size(), events.size()));
    for (std::size_t k = 0; k < events.size(); ++k) events[k].done = st_.events_done[k];
  }
  return events;
}

/// Tilt, flow, after_impact; returns how the run ended.
std::string FlumeRun::flow_stages(RunLoop& loop, System& sys) {
  if (!finished_before_checkpoint("tilt")) {
    stage(loop, "tilt", step_after_release(sys, 0));
    log::info("tilt: gravity at {} deg since t = {:.4f} s, gate removed at t = {:.4f} s (run clock {:.4f} s)",
              f_.slope_deg, f_.tilt_duration, sys.time(), run_time(sys));
  }
  // The flow ends at impact (or max_flow_time), then run_after_impact more; with flow_duration it
  // ends at that time after release, impact or not.
  const std::int64_t flow_end = step_after_release(sys, f_.flow_duration.value_or(f_.max_flow_time));
  if (!finished_before_checkpoint("flow"))
    stage(loop, "flow", flow_end, [&] { return recorder_->impact_detected(); });
  if (!recorder_->impact_detected()) {
    const std::string end =
        f_.flow_duration ? fmt::format("flow_duration = {} s after release, no impact", *f_.flow_duration)
                         : fmt::format("no impact by max_flow_time = {} s after release", f_.max_flow_time);
    log::warn("flow: {}", end);
    return end;
  }
  const Real ti = *recorder_->impact_time();
  if (!finished_before_checkpoint("after_impact"))
    log::info(
        "flow: impact at t = {:.4f} s after release (the flow pushes the structure), front at plane U at "
        "{:.4f} s with {:.3f} m/s, flow depth at U {:.4f} m",
        ti, *recorder_->plane_u_time(), recorder_->front_velocity_before_impact(),
        recorder_->depth_at_impact());
  stage(loop, "after_impact",
        f_.flow_duration ? flow_end : step_after_release(sys, ti + f_.run_after_impact));
  return f_.flow_duration ? fmt::format("flow_duration = {} s after release", *f_.flow_duration)
                          : fmt::format("run_after_impact = {} s after impact", f_.run_after_impact);
}

json FlumeRun::run_flow(const RunFacts& base_facts) {
  const bool resume = opt_.resume && resumed_phase_ == "flow";
  plan_.flow.inserts[0].path = st_.settled_state;
  BuiltSystem flow = build_system(plan_.flow);
  System& sys = *flow.system;
  start(sys, resume);
  first_timed_step_ = sys.step_count();  // steps before it were timed by the stopped run
  if (!resume) {
    const ParticleStore& ps = sys.writer_particles();  // (rank 0's: it writes the summary)
    if (!f_.settled_state.empty()) st_.bulk_density_kg_m3 = bulk_density(ps);
    st_.mass_in_kg = ps.owned_mass();
  }
  st_.in_flow = true;
  RunLoop loop(sys, *this, clocks_, cfg_.output.interval, vtk_interval(), *snapshots_);
  loop_ = &loop;
  loop.events() = flow_events(sys, resume);
  loop_start_ = std::chrono::steady_clock::now();
  timing_ = true;
  RunFacts facts = base_facts;
  std::string end_condition, error;
  try {
    if (!resume) {
      st_.stage = "tilt";
      loop.sample();
    }
    end_condition = flow_stages(loop, sys);
    log::info("end: t = {:.4f} s after release ({})", after_release(sys), end_condition);
    facts.status = "completed";
  } catch (const InstabilityError& e) {
    facts.status = "failed";
    error = e.what();
  } catch (const StoppedError& e) {
    facts.wall_s = seconds_since(wall_start_);
    facts.timed_s = seconds_since(loop_start_);
    facts.timed_steps = sys.step_count() - first_timed_step_;
    write_stopped_summary(sys, flow.derived, facts, e);
    throw;
  }
  clocks_.progress.finish();
  for (const StepEvent& e : loop.events())
    if (!e.done)
      log::warn("{} not written: the run ended at {:.4f} s after release", e.name, after_release(sys));
  write_end_outputs(sys, facts.status == "completed");
  json s = summary(sys, flow.derived, facts, end_condition);
  if (!error.empty()) s["error"] = error;
  io::write_file_atomic(opt_.out_dir / "summary.json", s.dump(2) + "\n");
  if (!error.empty()) throw InstabilityError(error);
  std::error_code ec;
  if (io::writes_files()) fs::remove(checkpoint_file_, ec);  // finished: nothing left to resume
  return s;
}

/// What the flow leaves beside the measurements: the final state and picture of a completed run,
/// the time-series plot of any (the measurements so far are on disk whatever happens here).
void FlumeRun::write_end_outputs(const System& sys, bool completed) {
  if (cfg_.output.write_final_state && completed)
    io::write_particles_csv(opt_.out_dir / "final_state.csv", sys.writer_particles());
  if (completed) picture(sys, "side_final", "end of the run");
  animation();
  if (!f_.plots) return;
  using analysis::FlumeRecorder;
  const auto c = [](const char* name) { return FlumeRecorder::column(name); };
  const std::vector<analysis::Panel> panels{
      {"kinetic energy in U (J)",
       {{c("ke_U_translational_J"), "translational"}, {c("ke_U_rotational_J"), "rotational"}}},
      {"front (m), depth at U (m)",
       {{c("front_position_m"), "front position"}, {c("flow_depth_U_m"), "flow depth at U"}}},
      {"speed in D (m/s)", {{c("mean_speed_D_m_s"), "mean"}, {c("max_speed_D_m_s"), "max"}}},
      {"mass (kg)", {{c("retained_mass_kg"), "retained"}, {c("overflow_mass_kg"), "overflowed"}}}};
  if (analysis::timeseries_plot(opt_.out_dir, "timeseries", "timeseries.csv", c("time_after_release_s"),
                                "time after gate removal (s)", panels))
    st_.pictures.push_back((opt_.out_dir / "timeseries.png").string());
}

/// N_Fr = v / sqrt(g h cos theta) (Ng et al. 2017, "Geometric similarity"); N_Sav = gamma^2 rho_s delta /
/// (N (rho_s - rho_f) g tan phi') with N = h / delta and rho_f = 0 (air), i.e.
/// gamma^2 delta^2 / (h g tan phi') (Savage 1984, as in Ng et al. 2017), the shear rate gamma = v / h
/// (velocity falling linearly to rest at the base).
json FlumeRun::dimensionless_numbers() const {
  const Real v = recorder_->front_velocity_before_impact(), h = recorder_->depth_at_impact();
  const bool have = recorder_->impact_detected() && h > 0;
  const Real gamma = have ? v / h : kNaN;
  const Real tan_phi = particle_friction(cfg_);
  const auto number = [&](Real x) { return have ? json(x) : json(nullptr); };
  return {{"froude_number", number(v / std::sqrt(f_.gravity * h * std::cos(plan_.geometry.slope)))},
          {"savage_number", number(gamma * gamma * plan_.delta * plan_.delta / (h * f_.gravity * tan_phi))},
          {"savage_shear_rate_1_s", number(gamma)},
          {"savage_shear_rate_estimate",
           "front velocity at plane U / flow depth at U (linear profile, at rest on the base); tan phi' = "
           "particle-particle friction"}};
}

json FlumeRun::geometry() const {
  const FlumeGeometry& g = plan_.geometry;
  return {{"B_m", g.B},
          {"l_m", g.l},
          {"L_m", g.L},
          {"Rc_m", g.Rc},
          {"alpha_deg", g.alpha_deg},
          {"slope_deg", f_.slope_deg},
          {"highest_point_m", g.highest},
          {"deflector", g.has_deflector},
          {"barrier_orientation", std::string(config::to_string(f_.barrier_orientation))},
          {"gate_to_barrier_m", f_.gate_to_barrier},
          {"tip_x_m", g.tip.x},
          {"tip_z_m", g.tip.z},
          {"width_m", f_.width},
          {"hopper_volume_m3", plan_.hopper_volume},
          {"region_u_m", {plan_.region_u.s_min, plan_.region_u.s_max}},
          {"region_d_m", {plan_.region_d.s_min, plan_.region_d.s_max}}};
}

/// summary.json: the keys of every run, the recorder's measurements and the flume's own.
json FlumeRun::summary(const System& sys, const DerivedQuantities& d, RunFacts facts,
                       const std::string& end_condition) {
  facts.wall_s = seconds_since(wall_start_);
  facts.timed_s = seconds_since(loop_start_);
  facts.timed_steps = sys.step_count() - first_timed_step_;
  facts.earlier = st_.earlier_segments;
  facts.mass_in = st_.mass_in_kg;
  json s = run_summary(sys, d, facts);
  s.update(recorder_->summary());
  s["bulk_density_kg_m3"] = st_.bulk_density_kg_m3;
  s.update(dimensionless_numbers());
  s["geometry"] = geometry();
  st_.stages["release_time_s"] = st_.clock_offset_s + plan_.release_time;
  st_.stages["end_condition"] = end_condition;
  s["stages"] = st_.stages;
  s["settled_state"] = st_.settled_state;
  s["unaccounted_particles"] = ledger_->unaccounted();
  s["pictures"] = st_.pictures;
  return s;
}

}  // namespace

json run_flume(const config::RunConfig& cfg, const RunOptions& opt) {
  RunFacts facts;
  facts.threads = apply_threads(opt.threads);
  FlumePlan plan = plan_flume(cfg);
  const config::Flume& f = *cfg.flume;
  if (!f.settled_state.empty()) check_settled_state(plan, f, f.settled_state);
  if (io::writes_files()) fs::create_directories(opt.out_dir);
  if (!opt.resume) io::write_file_atomic(opt.out_dir / "config.resolved.toml", config::to_toml(cfg));
  FlumeRun run(cfg, opt, std::move(plan));
  return run.run(facts);
}

std::string check_flume(const config::RunConfig& cfg, DerivedQuantities& derived) {
  const config::Flume& f = *cfg.flume;
  FlumePlan plan = plan_flume(cfg);
  if (!f.settled_state.empty()) {
    check_settled_state(plan, f, f.settled_state);
    plan.flow.inserts[0].path = f.settled_state;
  }
  BuiltSystem built = build_system(f.settled_state.empty() ? plan.fill : plan.flow);
  built.system->setup();
  derived = built.derived;
  // The longest the stages can take, fill and settle included (the run usually stops earlier).
  const Real flow = f.flow_duration ? *f.flow_duration : f.max_flow_time + f.run_after_impact;
  const Real longest =
      (f.settled_state.empty() ? plan.fill_time + f.settle_max_time : 0.0) + plan.release_time + flow;
  derived.steps = static_cast<std::int64_t>(std::ceil(longest / derived.time_step));
  const FlumeGeometry& g = plan.geometry;
  std::string s;
  s += fmt::format("flume: slope {} deg, width {} m, barrier {} at {} m from the gate, channel to x = {} m\n",
                   f.slope_deg, f.width, config::to_string(f.barrier_orientation), f.gate_to_barrier,
                   plan.channel_end);
  s += fmt::format("B = {:.4f} m, l = {:.4f} m, L = {:.4f} m, R_c = {:.4f} m, alpha = {} deg{}\n", g.B, g.l,
                   g.L, g.Rc, g.alpha_deg, g.has_deflector ? "" : " (no deflector: control barrier)");
  s += fmt::format(
      "highest point of the structure: {:.4f} m above the barrier foot, at x = {:.4f} m, z = {:.4f} m\n",
      g.highest, g.tip.x, g.tip.z);
  s += fmt::format(
      "hopper: {:.5g} m^3 ({} m long, {:.4g} m high), walls {:.4g} m high; fill column {:.4g} m at "
      "solid fraction {}\n",
      plan.hopper_volume, f.hopper_length, plan.hopper_height, plan.wall_height, plan.column_height,
      f.fill_solid_fraction);
  s += fmt::format("region U: {:.4g} .. {:.4g} m from the barrier; region D: {:.4g} .. {:.4g} m\n",
                   plan.region_u.s_min, plan.region_u.s_max, plan.region_d.s_min, plan.region_d.s_max);
  s += fmt::format(
      "stages: fill {:.4g} s, settle up to {} s{}, tilt {} s + hold {} s, flow up to {} s, then {} s "
      "after impact\n",
      plan.fill_time, f.settle_max_time, f.settled_state.empty() ? "" : " (skipped: settled_state)",
      f.tilt_duration, f.tilt_hold, f.max_flow_time, f.run_after_impact);
  s += fmt::format("flume particles: {} (steps above: the longest the stages can take)\n", f.particles);
  return s;
}

}  // namespace talus
