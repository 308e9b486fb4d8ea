#include "scenario/flume_run.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <cmath>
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
#include "io/atomic_file.hpp"
#include "io/particle_csv.hpp"
#include "io/vtk.hpp"
#include "scenario/checkpoint.hpp"
#include "scenario/flume.hpp"
#include "scenario/progress.hpp"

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
class FlumeRun {
 public:
  FlumeRun(const config::RunConfig& cfg, const RunOptions& opt, FlumePlan plan)
      : cfg_(cfg),
        f_(*cfg.flume),
        opt_(opt),
        plan_(std::move(plan)),
        progress_(opt.progress, opt.out_dir / "progress.json"),
        checkpoint_file_(opt.out_dir / kCheckpointFile),
        checkpoint_clock_(opt.checkpoint_every_s) {}

  /// Runs `stage` on `sys` until `done()` holds after a sample or the step `last` is reached;
  /// returns the step it stopped at.
  template <typename Done>
  std::int64_t stage(System& sys, analysis::MassLedger& ledger, const std::string& name, std::int64_t last,
                     Done done) {
    stage_ = name;
    progress_.restart(sys.step_count());
    const std::int64_t sample_every = every(sys, cfg_.output.interval);
    const std::int64_t vtk_every = cfg_.output.vtk_interval ? every(sys, *cfg_.output.vtk_interval) : 0;
    constexpr std::int64_t kProgressEvery = 256;
    while (sys.step_count() < last) {
      const std::int64_t s = sys.step_count();
      std::int64_t next = last;
      for (const std::int64_t period : {sample_every, vtk_every, kProgressEvery})
        if (period > 0) next = std::min(next, (s / period + 1) * period);
      for (const auto& e : events_)
        if (e.step > s) next = std::min(next, e.step);
      sys.advance(next - s);
      if (vtk_every && next % vtk_every == 0) write_vtk(sys);
      for (auto& e : events_)
        if (e.step == next) {
          event(sys, e);
          e.done = true;
        }
      const bool sampled = next % sample_every == 0 || next == last;
      if (sampled) sample(sys, ledger);
      if (next % kProgressEvery == 0)
        progress_.update(fmt::format("[{}]", name), run_time(sys), next, last, last - next);
      if (sampled && done()) break;
      // Only where the loop goes on: a resumed stage re-enters it and re-evaluates nothing
      // that ended it.
      if (next < last && StopRequest::requested()) {
        checkpoint(sys, ledger);
        throw StoppedError(stopped_message(step_offset_ + next, run_time(sys), opt_.out_dir));
      }
      if (next < last && next % kProgressEvery == 0 && checkpoint_clock_.due()) {
        ScopedTimer timer(sys.timers(), Phase::output);
        checkpoint(sys, ledger);
        checkpoint_clock_.reset();
      }
    }
    return sys.step_count();
  }

  json run(const RunFacts& base_facts);

 private:
  struct Event {
    std::int64_t step;
    Real after_release;  // s
    bool deadzone;       // else picture
    bool done = false;
  };

  /// Which stages a resumed run has already finished: those before the checkpoint's.
  bool finished_before_checkpoint(const std::string& name) const {
    if (resume_stage_.empty()) return false;
    static const std::vector<std::string> order{"fill", "settle", "tilt", "flow", "after_impact"};
    const auto at = [&](const std::string& s) { return std::find(order.begin(), order.end(), s) - order.begin(); };
    return at(name) < at(resume_stage_);
  }

  /// Everything of the run beside the System, the recorder and the ledger (those go to the
  /// checkpoint's binary section).
  json runner_state() const {
    const auto pvd = [](const std::unique_ptr<io::PvdSeries>& p) { return p ? json(p->entries()) : json(nullptr); };
    std::vector<bool> events_done;
    for (const auto& e : events_) events_done.push_back(e.done);
    return {{"phase", phase_},
            {"stage", stage_},
            {"stages", stages_},
            {"settled_state", settled_path_},
            {"settled", settled_},
            {"bulk_density_kg_m3", bulk_density_},
            {"mass_in_kg", mass_in_},
            {"clock_offset_s", clock_offset_},
            {"step_offset", step_offset_},
            {"in_flow", in_flow_},
            {"last_sample_time_s", last_sample_time_},
            {"snapshot", snapshot_},
            {"pvd_particles", pvd(pvd_particles_)},
            {"pvd_walls", pvd(pvd_walls_)},
            {"pictures", pictures_},
            {"events_done", events_done}};
  }

  void restore_runner_state(const json& j) {
    using PvdEntries = std::vector<std::pair<double, std::string>>;
    phase_ = j.at("phase").get<std::string>();
    resume_stage_ = j.at("stage").get<std::string>();
    stages_ = j.at("stages");
    settled_path_ = j.at("settled_state").get<std::string>();
    settled_ = j.at("settled").get<bool>();
    bulk_density_ = j.at("bulk_density_kg_m3").get<Real>();
    mass_in_ = j.at("mass_in_kg").get<Real>();
    clock_offset_ = j.at("clock_offset_s").get<Real>();
    step_offset_ = j.at("step_offset").get<std::int64_t>();
    in_flow_ = j.at("in_flow").get<bool>();
    last_sample_time_ = j.at("last_sample_time_s").get<Real>();
    snapshot_ = j.at("snapshot").get<std::int64_t>();
    const auto pvd = [&](const char* key, const char* file) -> std::unique_ptr<io::PvdSeries> {
      if (j.at(key).is_null()) return nullptr;
      return std::make_unique<io::PvdSeries>(opt_.out_dir / file, j.at(key).get<PvdEntries>());
    };
    pvd_particles_ = pvd("pvd_particles", "particles.pvd");
    pvd_walls_ = pvd("pvd_walls", "walls.pvd");
    pictures_ = j.at("pictures").get<std::vector<std::string>>();
    events_done_ = j.at("events_done").get<std::vector<bool>>();
    earlier_ = earlier_segments(j);
  }

  void checkpoint(const System& sys, const analysis::MassLedger& ledger) {
    // The timing of the segments so far travels too: summary.json's totals cover every segment.
    json state = runner_state();
    state["earlier_segments"] =
        segment_totals_json(earlier_, seconds_since(wall_start_), timing_ ? seconds_since(loop_start_) : 0.0,
                            timing_ ? sys.step_count() - first_timed_step_ : 0, sys.timers(), timing_);
    write_checkpoint(checkpoint_file_, sys, state, [&](BinaryWriter& w) {
      w.section("recorder");
      recorder_->save(w);
      w.section("mass ledger");
      ledger.save(w);
    });
  }

  /// Sets `sys` up, or, resuming the phase the checkpoint was taken in, restores it, the
  /// recorder and the ledger from there; returns the ledger of its particles.
  analysis::MassLedger start(System& sys, bool resume) {
    const auto ledger = [&] {
      return analysis::MassLedger(sys.particles(), plan_.geometry.foot.x, plan_.geometry.tip.x, plan_.geometry.tip.z);
    };
    if (!resume) {
      sys.setup();
      if (!recorder_) recorder_.emplace(opt_.out_dir, recorder_setup());
      return ledger();
    }
    std::optional<analysis::MassLedger> restored;
    read_checkpoint(checkpoint_file_, sys, [&](BinaryReader& r) {
      r.section("recorder");
      recorder_.emplace(opt_.out_dir, recorder_setup(), r);
      r.section("mass ledger");
      restored = ledger();
      restored->restore(r);
    });
    return std::move(*restored);
  }

  /// summary.json of a run stopped by a signal (what the sweep reads: resumable, not done).
  void write_stopped_summary(const System& sys, const DerivedQuantities& d, RunFacts facts, const StoppedError& e) {
    progress_.finish();
    facts.status = "stopped";
    facts.mass_in = mass_in_;
    json summary = run_summary(sys, d, facts);
    summary["error"] = e.what();
    summary["stage"] = stage_;
    summary["stages"] = stages_;
    io::write_file_atomic(opt_.out_dir / "summary.json", summary.dump(2) + "\n");
  }

  analysis::RecorderSetup recorder_setup() const {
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
    return s;
  }

  static std::int64_t every(const System& sys, Real interval) {
    return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(interval / sys.dt())));
  }
  Real run_time(const System& sys) const { return clock_offset_ + sys.time(); }
  Real after_release(const System& sys) const { return in_flow_ ? sys.time() - plan_.release_time : kNaN; }

  void sample(System& sys, analysis::MassLedger& ledger) {
    ScopedTimer timer(sys.timers(), Phase::output);
    const ParticleStore& ps = sys.particles();
    analysis::FlumeSample s;
    s.stage = stage_;
    s.time = run_time(sys);
    s.after_release = after_release(sys);
    s.step = step_offset_ + sys.step_count();
    const Energy e = sys.kinetic_energy();
    s.ke_translational = e.translational;
    s.ke_rotational = e.rotational;
    s.u = analysis::region_stats(ps, plan_.region_u);
    s.d = analysis::region_stats(ps, plan_.region_d);
    s.front = analysis::flow_front(ps, plan_.geometry.foot.x, f_.front_fraction);
    s.depth_u = analysis::flow_depth(ps, plan_.region_u, f_.width, plan_.delta, f_.depth_solid_fraction);
    s.mass = ledger.update(ps);
    const std::vector<Vec3> forces = sys.wall_force();
    const std::size_t b = wall_index(sys, "barrier"), d = wall_index(sys, "deflector");
    if (b < forces.size()) s.barrier_force = forces[b];
    if (d < forces.size()) s.deflector_force = forces[d];
    const Real dt_sample = s.time - last_sample_time_;
    s.discharge = dt_sample > 0 ? s.mass.crossed / dt_sample : 0.0;
    last_sample_time_ = s.time;
    recorder_->record(s);
  }

  void write_vtk(const System& sys) {
    if (!pvd_particles_) {
      fs::create_directories(opt_.out_dir / "vtk");
      pvd_particles_ = std::make_unique<io::PvdSeries>(opt_.out_dir / "particles.pvd");
      pvd_walls_ = std::make_unique<io::PvdSeries>(opt_.out_dir / "walls.pvd");
    }
    const std::string pname = fmt::format("vtk/particles_{:06d}.vtp", snapshot_);
    const std::string wname = fmt::format("vtk/walls_{:06d}.vtp", snapshot_);
    io::write_particles_vtp(opt_.out_dir / pname, sys.particles());
    io::write_walls_vtp(opt_.out_dir / wname, wall_polygons(sys));
    pvd_particles_->add(run_time(sys), pname);
    pvd_walls_->add(run_time(sys), wname);
    ++snapshot_;
  }

  void event(const System& sys, const Event& e) {
    const ParticleStore& ps = sys.particles();
    const std::string t = fmt::format("{:.3f}", e.after_release);
    if (e.deadzone) {
      const auto line = analysis::deadzone_surface(ps, 0.0, plan_.geometry.foot.x, plan_.delta, f_.deadzone_speed);
      const Real D = f_.gate_to_barrier;
      std::string csv = "x_m,z_m,x_from_gate_over_gate_to_barrier,z_over_gate_to_barrier,static_particles\n";
      for (const auto& p : line) csv += fmt::format("{:.6g},{:.6g},{:.6g},{:.6g},{}\n", p.x, p.z, p.x / D, p.z / D, p.count);
      io::write_file_atomic(opt_.out_dir / fmt::format("deadzone_{}.csv", t), csv);
      log::info("deadzone at t = {} s after release: {} columns, surface up to {:.4g} m from the barrier "
                "(speed < {} m/s) -> deadzone_{}.csv",
                t, line.size(), line.empty() ? 0.0 : plan_.geometry.foot.x - line.back().x + plan_.delta / 2,
                f_.deadzone_speed, t);
    } else {
      picture(sys, fmt::format("side_{}", t), fmt::format("t = {} s after gate removal", t));
    }
  }

  void picture(const System& sys, const std::string& stem, const std::string& title) {
    const fs::path dir = opt_.out_dir / "pictures";
    fs::create_directories(dir);
    const bool gate = sys.walls()[wall_index(sys, "gate")].active_at(sys.time());
    // Up to the highest grain (not the tall hopper walls of the fill column), the structure always in.
    Real z_hi = plan_.geometry.highest + 2 * plan_.delta;
    const ParticleStore& ps = sys.particles();
    for (std::size_t i = 0; i < ps.n_owned(); ++i) z_hi = std::max(z_hi, ps.x[i].z + ps.radius[i] + plan_.delta);
    if (analysis::side_view(dir, stem, sys.particles(), side_segments(plan_, gate), title,
                            -f_.hopper_length - plan_.delta, plan_.channel_end, z_hi))
      pictures_.push_back((dir / (stem + ".png")).string());
  }

  const config::RunConfig& cfg_;
  const config::Flume& f_;
  const RunOptions& opt_;
  FlumePlan plan_;
  std::optional<analysis::FlumeRecorder> recorder_;  // from the first phase run (or resumed)
  ProgressLine progress_;
  std::filesystem::path checkpoint_file_;
  CheckpointClock checkpoint_clock_;
  std::string phase_;         // the System running: "fill" (fill, settle) or "flow" (tilt, flow, after_impact)
  std::string resume_stage_;  // the checkpoint's stage when resuming
  std::vector<bool> events_done_;  // the checkpoint's, applied once the flow's events exist
  json stages_ = json::object();
  std::string settled_path_;
  bool settled_ = true;
  Real bulk_density_ = 0;
  Real mass_in_ = 0;
  std::string stage_;
  std::vector<Event> events_;
  Real clock_offset_ = 0;
  std::int64_t step_offset_ = 0;
  bool in_flow_ = false;
  Real last_sample_time_ = 0;
  std::unique_ptr<io::PvdSeries> pvd_particles_, pvd_walls_;
  std::int64_t snapshot_ = 0;
  std::vector<std::string> pictures_;
  // This segment's clocks (the flow loop is the timed phase) and the segments before it.
  SegmentTotals earlier_{};
  std::chrono::steady_clock::time_point wall_start_{}, loop_start_{};
  bool timing_ = false;
  std::int64_t first_timed_step_ = 0;
};

json FlumeRun::run(const RunFacts& base_facts) {
  wall_start_ = std::chrono::steady_clock::now();
  const StopRequest stop_request;  // SIGINT/SIGTERM: checkpoint and stop at the next chunk's end
  settled_path_ = f_.settled_state;
  if (opt_.resume) {
    restore_runner_state(read_checkpoint_runner(checkpoint_to_resume(opt_.out_dir)));
  } else {
    std::error_code ec;
    fs::remove(checkpoint_file_, ec);  // a fresh run: an older checkpoint here is not its own
    phase_ = settled_path_.empty() ? "fill" : "flow";
  }
  const bool resume_fill = opt_.resume && phase_ == "fill";
  const bool resume_flow = opt_.resume && phase_ == "flow";
  const auto bulk = [&](const ParticleStore& ps) {
    return analysis::bulk_density(ps, -f_.hopper_length, 0.0, f_.width, 2 * plan_.delta);
  };

  if (phase_ == "fill") {
    BuiltSystem fill = build_system(plan_.fill);
    System& sys = *fill.system;
    // An instability while filling stops the run (exit 3) with the rows written so far and a
    // failure.json naming the stage.
    try {
      analysis::MassLedger ledger = start(sys, resume_fill);
      const Real dt = sys.dt();
      if (!resume_fill) {
        stage_ = "fill";
        sample(sys, ledger);
      }
      const auto fill_end = static_cast<std::int64_t>(std::ceil(plan_.fill_time / dt));
      if (!finished_before_checkpoint("fill")) {
        stage(sys, ledger, "fill", fill_end, [] { return false; });
        log::info("fill: ended at t = {:.4f} s, the free-fall time sqrt(2 H / g) of the column top (H = {:.4g} m)",
                  sys.time(), plan_.column_height);
      }
      const auto settle_end = static_cast<std::int64_t>(std::ceil((plan_.fill_time + f_.settle_max_time) / dt));
      const Real n = static_cast<Real>(f_.particles);
      // Set at every sample of the stage, its last included (a resumed settle samples again
      // before it can end).
      Real ke_per = 0;
      stage(sys, ledger, "settle", settle_end, [&] {
        const Energy e = sys.kinetic_energy();
        ke_per = (e.translational + e.rotational) / n;
        return ke_per < f_.settle_ke_per_particle;
      });
      settled_ = ke_per < f_.settle_ke_per_particle;
      if (settled_)
        log::info("settle: ended at t = {:.4f} s, kinetic energy per particle {:.3g} J < settle_ke_per_particle = {:.3g} J",
                  sys.time(), ke_per, f_.settle_ke_per_particle);
      else
        log::warn("settle: not settled by t = {:.4f} s (fill time + settle_max_time): kinetic energy per particle "
                  "{:.3g} J >= settle_ke_per_particle = {:.3g} J; going on from this state",
                  sys.time(), ke_per, f_.settle_ke_per_particle);
      bulk_density_ = bulk(sys.particles());
      settled_path_ = (opt_.out_dir / "settled_state.csv").string();
      // Positions are wrapped into the periodic width only at neighbour rebuilds; the file must hold
      // them inside [0, width) to be read back as an insert.
      ParticleStore settled_ps = sys.particles();
      settled_ps.clear_ghosts();
      for (std::size_t i = 0; i < settled_ps.n_owned(); ++i)
        settled_ps.x[i].y -= f_.width * std::floor(settled_ps.x[i].y / f_.width);
      io::write_particles_csv(settled_path_, settled_ps);
      const json meta = {{"particles", sys.particles().n_owned()}, {"radius_m", f_.radius}, {"width_m", f_.width},
                         {"hopper_length_m", f_.hopper_length}, {"hopper_volume_m3", plan_.hopper_volume},
                         {"bulk_density_kg_m3", bulk_density_}, {"settled", settled_}, {"time_s", sys.time()},
                         {"kinetic_energy_per_particle_J", ke_per},
                         {"fill_friction", f_.fill_friction ? json(*f_.fill_friction) : json(nullptr)},
                         {"fill_rolling_friction", f_.fill_rolling_friction ? json(*f_.fill_rolling_friction) : json(nullptr)}};
      io::write_file_atomic(opt_.out_dir / "settled_state.json", meta.dump(2) + "\n");
      log::info("settled state: {} (bulk density {:.1f} kg/m^3)", settled_path_, bulk_density_);
      stages_["fill_end_s"] = plan_.fill_time;
      stages_["settle_end_s"] = sys.time();
      stages_["settled"] = settled_;
      stages_["kinetic_energy_per_particle_at_settle_J"] = ke_per;
      clock_offset_ = sys.time();
      step_offset_ = sys.step_count();
      stages_["fill_settle_steps"] = sys.step_count();
      picture(sys, "settled", "settled hopper");
    } catch (const InstabilityError& ex) {
      progress_.finish();
      io::write_file_atomic(opt_.out_dir / "failure.json",
                            json{{"error", ex.what()}, {"stage", stage_}, {"time_s", run_time(sys)}}.dump(2));
      throw;
    } catch (const StoppedError& ex) {
      RunFacts facts = base_facts;
      facts.wall_s = seconds_since(wall_start_);
      facts.earlier = earlier_;
      write_stopped_summary(sys, fill.derived, facts, ex);
      throw;
    }
    phase_ = "flow";
  }

  plan_.flow.inserts[0].path = settled_path_;
  BuiltSystem flow = build_system(plan_.flow);
  System& sys = *flow.system;
  analysis::MassLedger ledger = start(sys, resume_flow);
  first_timed_step_ = sys.step_count();  // steps before it were timed by the stopped run
  if (!resume_flow) {
    if (!f_.settled_state.empty()) bulk_density_ = bulk(sys.particles());
    mass_in_ = sys.particles().owned_mass();
  }
  in_flow_ = true;
  const Real dt = sys.dt();
  const auto step_at = [&](Real after) { return static_cast<std::int64_t>(std::llround((plan_.release_time + after) / dt)); };
  for (const Real t : f_.deadzone_times) events_.push_back({step_at(t), t, true});
  for (const Real t : f_.picture_times) events_.push_back({step_at(t), t, false});
  if (resume_flow) {
    if (events_done_.size() != events_.size())
      throw Error(fmt::format("checkpoint {}: {} events recorded, the configuration has {}", checkpoint_file_.string(),
                              events_done_.size(), events_.size()));
    for (std::size_t k = 0; k < events_.size(); ++k) events_[k].done = events_done_[k];
  }
  loop_start_ = std::chrono::steady_clock::now();
  timing_ = true;
  std::string status = "completed", error, end_condition;
  try {
    if (!resume_flow) {
      stage_ = "tilt";
      sample(sys, ledger);
    }
    const std::int64_t release = step_at(0);
    if (!finished_before_checkpoint("tilt")) {
      stage(sys, ledger, "tilt", release, [] { return false; });
      log::info("tilt: gravity at {} deg since t = {:.4f} s, gate removed at t = {:.4f} s (run clock {:.4f} s)",
                f_.slope_deg, f_.tilt_duration, sys.time(), run_time(sys));
    }
    // The flow ends at impact (or max_flow_time), then run_after_impact more; with flow_duration
    // it ends at that time after release, impact or not.
    const std::int64_t flow_end = step_at(f_.flow_duration.value_or(f_.max_flow_time));
    if (!finished_before_checkpoint("flow"))
      stage(sys, ledger, "flow", flow_end, [&] { return recorder_->impact_detected(); });
    if (recorder_->impact_detected()) {
      const Real ti = *recorder_->impact_time();
      if (!finished_before_checkpoint("after_impact"))
        log::info("flow: impact at t = {:.4f} s after release (the flow pushes the structure), front at plane U "
                  "at {:.4f} s with {:.3f} m/s, flow depth at U {:.4f} m",
                  ti, *recorder_->plane_u_time(), recorder_->front_velocity_before_impact(),
                  recorder_->depth_at_impact());
      const std::int64_t end = f_.flow_duration ? flow_end : step_at(ti + f_.run_after_impact);
      stage(sys, ledger, "after_impact", end, [] { return false; });
      end_condition = f_.flow_duration ? fmt::format("flow_duration = {} s after release", *f_.flow_duration)
                                       : fmt::format("run_after_impact = {} s after impact", f_.run_after_impact);
    } else if (f_.flow_duration) {
      end_condition = fmt::format("flow_duration = {} s after release, no impact", *f_.flow_duration);
      log::warn("flow: {}", end_condition);
    } else {
      end_condition = fmt::format("no impact by max_flow_time = {} s after release", f_.max_flow_time);
      log::warn("flow: {}", end_condition);
    }
    log::info("end: t = {:.4f} s after release ({})", after_release(sys), end_condition);
  } catch (const InstabilityError& ex) {
    status = "failed";
    error = ex.what();
    io::write_file_atomic(opt_.out_dir / "failure.json",
                          json{{"error", error}, {"stage", stage_}, {"time_s", run_time(sys)}}.dump(2));
  } catch (const StoppedError& ex) {
    RunFacts facts = base_facts;
    facts.wall_s = seconds_since(wall_start_);
    facts.timed_s = seconds_since(loop_start_);
    facts.timed_steps = sys.step_count() - first_timed_step_;
    facts.earlier = earlier_;
    write_stopped_summary(sys, flow.derived, facts, ex);
    throw;
  }
  progress_.finish();
  for (const auto& e : events_)
    if (!e.done)
      log::warn("{} at t = {} s after release not written: the run ended at {:.4f} s after release",
                e.deadzone ? "deadzone" : "picture", e.after_release, after_release(sys));
  // Whatever happens after the end, the measurements taken so far are on disk.
  if (cfg_.output.write_final_state && status == "completed")
    io::write_particles_csv(opt_.out_dir / "final_state.csv", sys.particles());
  if (status == "completed") picture(sys, "side_final", "end of the run");
  if (f_.plots) {
    using analysis::FlumeRecorder;
    const auto c = [](const char* name) { return FlumeRecorder::column(name); };
    const std::vector<analysis::Panel> panels{
        {"kinetic energy in U (J)", {{c("ke_U_translational_J"), "translational"}, {c("ke_U_rotational_J"), "rotational"}}},
        {"front (m), depth at U (m)", {{c("front_position_m"), "front position"}, {c("flow_depth_U_m"), "flow depth at U"}}},
        {"speed in D (m/s)", {{c("mean_speed_D_m_s"), "mean"}, {c("max_speed_D_m_s"), "max"}}},
        {"mass (kg)", {{c("retained_mass_kg"), "retained"}, {c("overflow_mass_kg"), "overflowed"}}}};
    if (analysis::timeseries_plot(opt_.out_dir, "timeseries", "timeseries.csv", c("time_after_release_s"),
                                  "time after gate removal (s)", panels))
      pictures_.push_back((opt_.out_dir / "timeseries.png").string());
  }

  const auto end = std::chrono::steady_clock::now();
  RunFacts facts = base_facts;
  facts.status = status;
  facts.wall_s = std::chrono::duration<double>(end - wall_start_).count();
  facts.timed_s = std::chrono::duration<double>(end - loop_start_).count();
  facts.timed_steps = sys.step_count() - first_timed_step_;
  facts.earlier = earlier_;
  facts.mass_in = mass_in_;
  json summary = run_summary(sys, flow.derived, facts);
  if (!error.empty()) summary["error"] = error;
  const FlumeGeometry& g = plan_.geometry;
  summary.update(recorder_->summary());
  summary["bulk_density_kg_m3"] = bulk_density_;
  const Real v = recorder_->front_velocity_before_impact(), h = recorder_->depth_at_impact();
  const bool have = recorder_->impact_detected() && h > 0;
  // N_Fr = v / sqrt(g h cos theta) (STUDY.md); N_Sav = gamma^2 rho_s delta / (N (rho_s - rho_f) g
  // tan phi') with N = h / delta and rho_f = 0 (air), i.e. gamma^2 delta^2 / (h g tan phi'), the shear
  // rate taken as gamma = v / h (velocity falling linearly to rest at the base).
  const Real gamma = have ? v / h : kNaN;
  const Real tan_phi = particle_friction(cfg_);
  summary["froude_number"] = have ? json(v / std::sqrt(f_.gravity * h * std::cos(g.slope))) : json(nullptr);
  summary["savage_number"] =
      have ? json(gamma * gamma * plan_.delta * plan_.delta / (h * f_.gravity * tan_phi)) : json(nullptr);
  summary["savage_shear_rate_1_s"] = have ? json(gamma) : json(nullptr);
  summary["savage_shear_rate_estimate"] =
      "front velocity at plane U / flow depth at U (linear profile, at rest on the base); tan phi' = "
      "particle-particle friction";
  summary["geometry"] = {{"B_m", g.B},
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
  stages_["release_time_s"] = clock_offset_ + plan_.release_time;
  stages_["end_condition"] = end_condition;
  summary["stages"] = stages_;
  summary["settled_state"] = settled_path_;
  summary["unaccounted_particles"] = ledger.unaccounted();
  summary["pictures"] = pictures_;
  io::write_file_atomic(opt_.out_dir / "summary.json", summary.dump(2) + "\n");
  if (status != "completed") throw InstabilityError(error);
  std::error_code ec;
  fs::remove(checkpoint_file_, ec);  // finished: nothing left to resume
  return summary;
}

}  // namespace

json run_flume(const config::RunConfig& cfg, const RunOptions& opt) {
  RunFacts facts;
  facts.threads = apply_threads(opt.threads);
  FlumePlan plan = plan_flume(cfg);
  const config::Flume& f = *cfg.flume;
  if (!f.settled_state.empty()) check_settled_state(plan, f, f.settled_state);
  fs::create_directories(opt.out_dir);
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
  const Real longest = (f.settled_state.empty() ? plan.fill_time + f.settle_max_time : 0.0) + plan.release_time + flow;
  derived.steps = static_cast<std::int64_t>(std::ceil(longest / derived.time_step));
  const FlumeGeometry& g = plan.geometry;
  std::string s;
  s += fmt::format("flume: slope {} deg, width {} m, barrier {} at {} m from the gate, channel to x = {} m\n",
                   f.slope_deg, f.width, config::to_string(f.barrier_orientation), f.gate_to_barrier,
                   plan.channel_end);
  s += fmt::format("B = {:.4f} m, l = {:.4f} m, L = {:.4f} m, R_c = {:.4f} m, alpha = {} deg{}\n", g.B, g.l, g.L,
                   g.Rc, g.alpha_deg, g.has_deflector ? "" : " (no deflector: control barrier)");
  s += fmt::format("highest point of the structure: {:.4f} m above the barrier foot, at x = {:.4f} m, z = {:.4f} m\n",
                   g.highest, g.tip.x, g.tip.z);
  s += fmt::format("hopper: {:.5g} m^3 ({} m long, {:.4g} m high), walls {:.4g} m high; fill column {:.4g} m at "
                   "solid fraction {}\n",
                   plan.hopper_volume, f.hopper_length, plan.hopper_height, plan.wall_height, plan.column_height,
                   f.fill_solid_fraction);
  s += fmt::format("region U: {:.4g} .. {:.4g} m from the barrier; region D: {:.4g} .. {:.4g} m\n",
                   plan.region_u.s_min, plan.region_u.s_max, plan.region_d.s_min, plan.region_d.s_max);
  s += fmt::format("stages: fill {:.4g} s, settle up to {} s{}, tilt {} s + hold {} s, flow up to {} s, then {} s "
                   "after impact\n",
                   plan.fill_time, f.settle_max_time, f.settled_state.empty() ? "" : " (skipped: settled_state)",
                   f.tilt_duration, f.tilt_hold, f.max_flow_time, f.run_after_impact);
  s += fmt::format("flume particles: {} (steps above: the longest the stages can take)\n", f.particles);
  return s;
}

}  // namespace talus
