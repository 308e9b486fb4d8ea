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
  static const std::vector<std::string> cols{"stage",
                                             "time_s",
                                             "time_after_release_s",
                                             "step",
                                             "ke_translational_J",
                                             "ke_rotational_J",
                                             "ke_U_translational_J",
                                             "ke_U_rotational_J",
                                             "particles_U",
                                             "particles_D",
                                             "mean_speed_D_m_s",
                                             "max_speed_D_m_s",
                                             "front_position_m",
                                             "front_velocity_m_s",
                                             "flow_depth_U_m",
                                             "retained_mass_kg",
                                             "overflow_mass_kg",
                                             "mass_present_kg",
                                             "mass_removed_kg",
                                             "mass_in_kg",
                                             "particles",
                                             "removed"};
  return cols;
}

int FlumeRecorder::column(const std::string& name) {
  const auto& c = timeseries_columns();
  const auto it = std::find(c.begin(), c.end(), name);
  if (it == c.end()) throw Error(fmt::format("no time-series column '{}'", name));
  return static_cast<int>(it - c.begin()) + 1;
}

const std::vector<std::string>& FlumeRecorder::wall_force_columns() {
  static const std::vector<std::string> cols{"stage",
                                             "time_s",
                                             "time_after_release_s",
                                             "barrier_normal_N",
                                             "barrier_tangential_N",
                                             "deflector_normal_N",
                                             "deflector_tangential_N",
                                             "barrier_fx_N",
                                             "barrier_fz_N",
                                             "overflow_discharge_kg_s",
                                             "overflow_over_crest_kg"};
  return cols;
}

const std::vector<std::string>& FlumeRecorder::station_columns() {
  static const std::vector<std::string> cols{
      "stage",     "time_s",       "time_after_release_s",       "station", "distance_upstream_m", "x_m",
      "particles", "flow_depth_m", "depth_averaged_velocity_m_s"};
  return cols;
}

namespace {

// One member of RecorderState to or from checkpoint bytes: strings with their length, bools as
// one byte (any other byte is refused), the sample through its own member list, the rest as their
// bytes; a vector of plain values with its length.
struct SaveMember {
  BinaryWriter& w;
  void operator()(const std::string& v) const { w.string(v); }
  template <class T>
  void operator()(const std::vector<T>& v) const {
    w.vector(v);
  }
  void operator()(bool v) const { w.value(static_cast<std::uint8_t>(v)); }
  void operator()(const FlumeSample& v) const { FlumeSample::members(v, *this); }
  template <class T>
  void operator()(const T& v) const {
    w.value(v);
  }
};
struct LoadMember {
  BinaryReader& r;
  void operator()(std::string& v) const { v = r.string(); }
  template <class T>
  void operator()(std::vector<T>& v) const {
    r.vector(v);
  }
  void operator()(bool& v) const {
    const auto b = r.value<std::uint8_t>();
    if (b > 1) r.fail("the recorder state is damaged (a flag is neither 0 nor 1)");
    v = b != 0;
  }
  void operator()(FlumeSample& v) const { FlumeSample::members(v, *this); }
  template <class T>
  void operator()(T& v) const {
    v = r.template value<T>();
  }
};

}  // namespace

std::string sample_bytes(const FlumeSample& s) {
  BinaryWriter w;
  w.section("sample");
  SaveMember{w}(s);
  return w.finish();
}

FlumeSample sample_from_bytes(std::string bytes) {
  BinaryReader r(std::move(bytes), "the sample of rank 0");
  r.section("sample");
  FlumeSample s;
  LoadMember{r}(s);
  r.finish();
  return s;
}

FlumeRecorder::FlumeRecorder(const std::filesystem::path& out_dir, const RecorderSetup& setup)
    : setup_(setup),
      timeseries_(out_dir / "timeseries.csv", timeseries_columns()),
      forces_(out_dir / "wall_forces.csv", wall_force_columns()),
      stations_(out_dir / "stations.csv", station_columns()) {
  const std::size_t n = setup.station_distance.size();
  st_.stations_before_impact.resize(n);
  st_.station_depth.resize(n);
  st_.station_velocity.resize(n);
}

// The members are initialised in declaration order, so the two sizes are read in the order
// save() wrote them.
FlumeRecorder::FlumeRecorder(const std::filesystem::path& out_dir, const RecorderSetup& setup,
                             BinaryReader& state)
    : setup_(setup),
      timeseries_(io::CsvWriter::resume(out_dir / "timeseries.csv", timeseries_columns(),
                                        state.value<std::uintmax_t>())),
      forces_(io::CsvWriter::resume(out_dir / "wall_forces.csv", wall_force_columns(),
                                    state.value<std::uintmax_t>())),
      stations_(
          io::CsvWriter::resume(out_dir / "stations.csv", station_columns(), state.value<std::uintmax_t>())) {
  RecorderState::members(st_, LoadMember{state});
  const std::size_t n = setup.station_distance.size();
  if (st_.stations_before_impact.size() != n || st_.station_depth.size() != n ||
      st_.station_velocity.size() != n || (st_.have_last && st_.last.stations.size() != n))
    state.fail(fmt::format("the recorder state holds {} stations, the configuration {} ([flume] stations)",
                           st_.station_depth.size(), n));
}

void FlumeRecorder::save(BinaryWriter& w) const {
  w.value(timeseries_.size());
  w.value(forces_.size());
  w.value(stations_.size());
  RecorderState::members(st_, SaveMember{w});
}

void FlumeRecorder::record(const FlumeSample& s) {
  write_rows(s);
  if (s.after_release >= 0) track_events(s);
  st_.last = s;
  st_.have_last = true;
}

void FlumeRecorder::write_rows(const FlumeSample& s) {
  const MassBalance& m = s.mass;
  const std::vector<std::string> row{s.stage,
                                     cell(s.time),
                                     cell(s.after_release),
                                     fmt::format("{}", s.step),
                                     cell(s.ke_translational),
                                     cell(s.ke_rotational),
                                     cell(s.u.ke_translational),
                                     cell(s.u.ke_rotational),
                                     fmt::format("{}", s.u.count),
                                     fmt::format("{}", s.d.count),
                                     cell(s.d.mean_speed),
                                     cell(s.d.max_speed),
                                     cell(s.front.position),
                                     cell(s.front.velocity),
                                     cell(s.depth_u),
                                     cell(m.retained),
                                     cell(m.overflow),
                                     cell(m.present),
                                     cell(m.removed_downstream + m.removed_elsewhere),
                                     cell(m.in),
                                     fmt::format("{}", m.present_count),
                                     fmt::format("{}", m.removed_count)};
  timeseries_.row_mixed(row);
  const auto [bn, bt] = split(s.barrier_force, setup_.barrier_normal);
  const auto [dn, dt] = split(s.deflector_force, setup_.deflector_normal);
  const std::vector<std::string> frow{s.stage,
                                      cell(s.time),
                                      cell(s.after_release),
                                      cell(bn),
                                      cell(bt),
                                      cell(dn),
                                      cell(dt),
                                      cell(s.barrier_force.x),
                                      cell(s.barrier_force.z),
                                      cell(s.discharge),
                                      cell(m.crossed_total)};
  forces_.row_mixed(frow);
  if (s.stations.size() != setup_.station_distance.size())
    throw Error(fmt::format("flume sample with {} stations, {} configured", s.stations.size(),
                            setup_.station_distance.size()));
  for (std::size_t k = 0; k < s.stations.size(); ++k) {
    const StationStats& q = s.stations[k];
    const std::vector<std::string> srow{s.stage,
                                        cell(s.time),
                                        cell(s.after_release),
                                        fmt::format("{}", k + 1),
                                        cell(setup_.station_distance[k]),
                                        cell(setup_.station_x[k]),
                                        fmt::format("{}", q.count),
                                        cell(q.depth),
                                        cell(q.velocity)};
    stations_.row_mixed(srow);
  }
}

void FlumeRecorder::track_events(const FlumeSample& s) {
  if (!st_.plane_u_time && s.front.count > 0 && s.front.position >= setup_.plane_u_x) {
    // The front crosses plane U: interpolate time and velocity between the samples around it.
    Real f = 1;
    if (st_.have_last && st_.last.after_release >= 0 && st_.last.front.position < setup_.plane_u_x &&
        s.front.position > st_.last.front.position)
      f = (setup_.plane_u_x - st_.last.front.position) / (s.front.position - st_.last.front.position);
    const Real t0 = f < 1 ? st_.last.after_release : s.after_release;
    const Real v0 = f < 1 ? st_.last.front.velocity : s.front.velocity;
    st_.plane_u_time = t0 + f * (s.after_release - t0);
    st_.v_before = v0 + f * (s.front.velocity - v0);
  }
  if (st_.plane_u_time && !st_.impact_time) {
    st_.h_at_impact = std::max(st_.h_at_impact, s.depth_u);
    if (dot(s.barrier_force, setup_.barrier_normal) > 0 ||
        dot(s.deflector_force, setup_.deflector_normal) > 0) {
      st_.impact_time = s.after_release;
      const bool before = st_.have_last && st_.last.after_release >= 0;
      st_.stations_before_impact = before ? st_.last.stations : s.stations;
    }
  }
  if (!st_.impact_time) {
    for (std::size_t k = 0; k < s.stations.size(); ++k) {
      st_.station_depth[k].offer(s.stations[k].depth, s.after_release);
      st_.station_velocity[k].offer(s.stations[k].velocity, s.after_release);
    }
  }
  st_.ke_u.offer(s.u.ke_translational, s.after_release);
  if (s.d.count >= setup_.min_overflow_particles) st_.overflow_speed.offer(s.d.mean_speed, s.after_release);
  st_.barrier_force.offer(norm(s.barrier_force), s.after_release);
  st_.discharge.offer(s.discharge, s.after_release);
}

nlohmann::json FlumeRecorder::summary() const {
  using nlohmann::json;
  const auto peak = [](const Peak& p) { return p.seen ? json(p.value) : json(nullptr); };
  const auto when = [](const Peak& p) { return p.seen ? json(p.time) : json(nullptr); };
  const MassBalance& m = st_.last.mass;
  return {{"impact_time_s", st_.impact_time ? json(*st_.impact_time) : json(nullptr)},
          {"plane_u_time_s", st_.plane_u_time ? json(*st_.plane_u_time) : json(nullptr)},
          {"front_velocity_at_impact_m_s", st_.impact_time ? json(st_.v_before) : json(nullptr)},
          {"flow_depth_at_U_m", st_.impact_time ? json(st_.h_at_impact) : json(nullptr)},
          {"peak_ke_U_J", peak(st_.ke_u)},
          {"peak_ke_U_time_s", when(st_.ke_u)},
          {"peak_overflow_velocity_m_s", peak(st_.overflow_speed)},
          {"peak_overflow_time_s", when(st_.overflow_speed)},
          {"peak_barrier_force_N", peak(st_.barrier_force)},
          {"peak_barrier_force_time_s", when(st_.barrier_force)},
          {"peak_overflow_discharge_kg_s", peak(st_.discharge)},
          {"retained_mass_kg", m.retained},
          {"overflow_mass_kg", m.overflow},
          {"overflow_over_crest_kg", m.crossed_total},
          {"mass_removed_downstream_kg", m.removed_downstream},
          {"mass_removed_elsewhere_kg", m.removed_elsewhere},
          {"stations", station_summary()}};
}

nlohmann::json FlumeRecorder::station_summary() const {
  using nlohmann::json;
  json out = json::array();
  const bool hit = st_.impact_time.has_value();
  for (std::size_t k = 0; k < setup_.station_distance.size(); ++k) {
    const StationStats& b = st_.stations_before_impact[k];
    const Peak &h = st_.station_depth[k], &u = st_.station_velocity[k];
    out.push_back({{"distance_upstream_m", setup_.station_distance[k]},
                   {"x_m", setup_.station_x[k]},
                   {"depth_before_impact_m", hit ? json(b.depth) : json(nullptr)},
                   {"velocity_before_impact_m_s", hit ? json(b.velocity) : json(nullptr)},
                   {"peak_depth_before_impact_m", h.seen ? json(h.value) : json(nullptr)},
                   {"peak_depth_time_s", h.seen ? json(h.time) : json(nullptr)},
                   {"peak_velocity_before_impact_m_s", u.seen ? json(u.value) : json(nullptr)},
                   {"peak_velocity_time_s", u.seen ? json(u.time) : json(nullptr)}});
  }
  return out;
}

}  // namespace talus::analysis
