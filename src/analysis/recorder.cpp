#include "analysis/recorder.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/error.hpp"

namespace talus::analysis {

namespace {

/// %.17g (exact round trip); an undefined value (NaN: the time after release during fill and
/// settle, unknown until settling ends) is an empty cell.
std::string cell(Real x) { return std::isnan(x) ? std::string() : fmt::format("{:.17g}", x); }

/// (normal, tangential) parts of force f on a plate of unit normal n.
std::pair<Real, Real> split(const Vec3& f, const Vec3& n) {
  const Real fn = dot(f, n);
  return {fn, norm(f - n * fn)};
}

}  // namespace

const std::vector<std::string>& FlumeRecorder::timeseries_columns() {
  static const std::vector<std::string> cols{
      "stage",          "time_s",           "time_after_release_s", "step",
      "ke_translational_J", "ke_rotational_J", "ke_U_translational_J", "ke_U_rotational_J",
      "particles_U",    "particles_D",      "mean_speed_D_m_s",     "max_speed_D_m_s",
      "front_position_m", "front_velocity_m_s", "flow_depth_U_m",   "retained_mass_kg",
      "overflow_mass_kg", "mass_present_kg", "mass_removed_kg",     "mass_in_kg",
      "particles",      "removed"};
  return cols;
}

int FlumeRecorder::column(const std::string& name) {
  const auto& c = timeseries_columns();
  const auto it = std::find(c.begin(), c.end(), name);
  if (it == c.end()) throw Error(fmt::format("no time-series column '{}'", name));
  return static_cast<int>(it - c.begin()) + 1;
}

const std::vector<std::string>& FlumeRecorder::wall_force_columns() {
  static const std::vector<std::string> cols{
      "stage", "time_s", "time_after_release_s", "barrier_normal_N", "barrier_tangential_N",
      "deflector_normal_N", "deflector_tangential_N", "barrier_fx_N", "barrier_fz_N",
      "overflow_discharge_kg_s", "overflow_over_crest_kg"};
  return cols;
}

FlumeRecorder::FlumeRecorder(const std::filesystem::path& out_dir, const RecorderSetup& setup)
    : setup_(setup),
      timeseries_(out_dir / "timeseries.csv", timeseries_columns()),
      forces_(out_dir / "wall_forces.csv", wall_force_columns()) {}

// The members are initialised in declaration order, so the two sizes are read in the order
// save() wrote them.
FlumeRecorder::FlumeRecorder(const std::filesystem::path& out_dir, const RecorderSetup& setup, BinaryReader& state)
    : setup_(setup),
      timeseries_(io::CsvWriter::resume(out_dir / "timeseries.csv", timeseries_columns(),
                                        state.value<std::uintmax_t>())),
      forces_(io::CsvWriter::resume(out_dir / "wall_forces.csv", wall_force_columns(),
                                    state.value<std::uintmax_t>())) {
  last_.stage = state.string();
  last_.time = state.value<Real>();
  last_.after_release = state.value<Real>();
  last_.step = state.value<std::int64_t>();
  last_.ke_translational = state.value<Real>();
  last_.ke_rotational = state.value<Real>();
  last_.u = state.value<RegionStats>();
  last_.d = state.value<RegionStats>();
  last_.front = state.value<Front>();
  last_.depth_u = state.value<Real>();
  last_.mass = state.value<MassBalance>();
  last_.barrier_force = state.value<Vec3>();
  last_.deflector_force = state.value<Vec3>();
  last_.discharge = state.value<Real>();
  have_last_ = state.value<std::uint8_t>() != 0;
  impact_time_ = state.value<std::optional<Real>>();
  plane_u_time_ = state.value<std::optional<Real>>();
  v_before_ = state.value<Real>();
  h_at_impact_ = state.value<Real>();
  for (Peak* p : {&ke_u_, &overflow_speed_, &barrier_force_, &discharge_}) *p = state.value<Peak>();
}

void FlumeRecorder::save(BinaryWriter& w) const {
  w.value(timeseries_.size());
  w.value(forces_.size());
  w.string(last_.stage);
  w.value(last_.time);
  w.value(last_.after_release);
  w.value(last_.step);
  w.value(last_.ke_translational);
  w.value(last_.ke_rotational);
  w.value(last_.u);
  w.value(last_.d);
  w.value(last_.front);
  w.value(last_.depth_u);
  w.value(last_.mass);
  w.value(last_.barrier_force);
  w.value(last_.deflector_force);
  w.value(last_.discharge);
  w.value(static_cast<std::uint8_t>(have_last_));
  w.value(impact_time_);
  w.value(plane_u_time_);
  w.value(v_before_);
  w.value(h_at_impact_);
  for (const Peak* p : {&ke_u_, &overflow_speed_, &barrier_force_, &discharge_}) w.value(*p);
}

void FlumeRecorder::record(const FlumeSample& s) {
  const MassBalance& m = s.mass;
  const std::vector<std::string> row{
      s.stage, cell(s.time), cell(s.after_release), fmt::format("{}", s.step),
      cell(s.ke_translational), cell(s.ke_rotational), cell(s.u.ke_translational), cell(s.u.ke_rotational),
      fmt::format("{}", s.u.count), fmt::format("{}", s.d.count), cell(s.d.mean_speed), cell(s.d.max_speed),
      cell(s.front.position), cell(s.front.velocity), cell(s.depth_u), cell(m.retained),
      cell(m.overflow), cell(m.present), cell(m.removed_downstream + m.removed_elsewhere), cell(m.in),
      fmt::format("{}", m.present_count), fmt::format("{}", m.removed_count)};
  timeseries_.row_mixed(row);
  const auto [bn, bt] = split(s.barrier_force, setup_.barrier_normal);
  const auto [dn, dt] = split(s.deflector_force, setup_.deflector_normal);
  const std::vector<std::string> frow{s.stage,          cell(s.time), cell(s.after_release), cell(bn), cell(bt),
                                      cell(dn),         cell(dt),     cell(s.barrier_force.x), cell(s.barrier_force.z),
                                      cell(s.discharge), cell(m.crossed_total)};
  forces_.row_mixed(frow);

  if (s.after_release >= 0) {
    if (!plane_u_time_ && s.front.count > 0 && s.front.position >= setup_.plane_u_x) {
      // The front crosses plane U: interpolate time and velocity between the samples around it.
      Real f = 1;
      if (have_last_ && last_.after_release >= 0 && last_.front.position < setup_.plane_u_x &&
          s.front.position > last_.front.position)
        f = (setup_.plane_u_x - last_.front.position) / (s.front.position - last_.front.position);
      const Real t0 = f < 1 ? last_.after_release : s.after_release;
      const Real v0 = f < 1 ? last_.front.velocity : s.front.velocity;
      plane_u_time_ = t0 + f * (s.after_release - t0);
      v_before_ = v0 + f * (s.front.velocity - v0);
    }
    if (plane_u_time_ && !impact_time_) {
      h_at_impact_ = std::max(h_at_impact_, s.depth_u);
      if (dot(s.barrier_force, setup_.barrier_normal) > 0 || dot(s.deflector_force, setup_.deflector_normal) > 0)
        impact_time_ = s.after_release;
    }
    ke_u_.offer(s.u.ke_translational, s.after_release);
    if (s.d.count >= setup_.min_overflow_particles) overflow_speed_.offer(s.d.mean_speed, s.after_release);
    barrier_force_.offer(norm(s.barrier_force), s.after_release);
    discharge_.offer(s.discharge, s.after_release);
  }
  last_ = s;
  have_last_ = true;
}

nlohmann::json FlumeRecorder::summary() const {
  using nlohmann::json;
  const auto peak = [](const Peak& p) { return p.seen ? json(p.value) : json(nullptr); };
  const auto when = [](const Peak& p) { return p.seen ? json(p.time) : json(nullptr); };
  const MassBalance& m = last_.mass;
  return {{"impact_time_s", impact_time_ ? json(*impact_time_) : json(nullptr)},
          {"plane_u_time_s", plane_u_time_ ? json(*plane_u_time_) : json(nullptr)},
          {"front_velocity_at_impact_m_s", impact_time_ ? json(v_before_) : json(nullptr)},
          {"flow_depth_at_U_m", impact_time_ ? json(h_at_impact_) : json(nullptr)},
          {"peak_ke_U_J", peak(ke_u_)},
          {"peak_ke_U_time_s", when(ke_u_)},
          {"peak_overflow_velocity_m_s", peak(overflow_speed_)},
          {"peak_overflow_time_s", when(overflow_speed_)},
          {"peak_barrier_force_N", peak(barrier_force_)},
          {"peak_barrier_force_time_s", when(barrier_force_)},
          {"peak_overflow_discharge_kg_s", peak(discharge_)},
          {"retained_mass_kg", m.retained},
          {"overflow_mass_kg", m.overflow},
          {"overflow_over_crest_kg", m.crossed_total},
          {"mass_removed_downstream_kg", m.removed_downstream},
          {"mass_removed_elsewhere_kg", m.removed_elsewhere}};
}

}  // namespace talus::analysis
