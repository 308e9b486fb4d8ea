#pragma once
/// The flume's measurements while the run goes: one row per output time in timeseries.csv and
/// wall_forces.csv, one row per station and output time in stations.csv (appended and flushed, so
/// a stopped run keeps them), and the events the summary reports: impact, the flow just before it
/// (at U and at each station), peaks of energy in U, of overflow speed in D and of the force on
/// the barrier.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/front.hpp"
#include "analysis/overflow.hpp"
#include "analysis/regions.hpp"
#include "core/binary_io.hpp"
#include "io/csv_writer.hpp"

namespace talus::analysis {

struct FlumeSample {
  std::string stage;       // fill, settle, tilt, flow, after_impact
  Real time = 0;           // s, run clock (fill and settle, then tilt and flow)
  Real after_release = 0;  // s since the gate was removed (negative before)
  std::int64_t step = 0;
  Real ke_translational = 0;  // J, every particle
  Real ke_rotational = 0;     // J
  RegionStats u, d;
  Front front;
  Real depth_u = 0;  // m
  MassBalance mass;
  Vec3 barrier_force;                  // N, on the barrier
  Vec3 deflector_force;                // N, on the deflector (zero without one)
  Real discharge = 0;                  // kg/s over the crest since the previous sample
  std::vector<StationStats> stations;  // one per RecorderSetup::station_distance

  /// Every member, in one list (the checkpoint's order): `f(member)` for each.
  template <class Self, class F>
  static void members(Self& s, F&& f) {
    f(s.stage), f(s.time), f(s.after_release), f(s.step), f(s.ke_translational), f(s.ke_rotational);
    f(s.u), f(s.d), f(s.front), f(s.depth_u), f(s.mass), f(s.barrier_force), f(s.deflector_force);
    f(s.discharge), f(s.stations);
  }
};

/// A sample as bytes and back, bit for bit (what rank 0, which measures, sends the other ranks);
/// sample_from_bytes refuses bytes that are not a whole sample.
std::string sample_bytes(const FlumeSample& s);
FlumeSample sample_from_bytes(std::string bytes);

/// Fixed by the geometry: how forces are split and where the flow meets the structure.
///
/// "Just before impact" is when the front reaches plane U (the upstream face of region U, on the
/// base): the front velocity is interpolated to that crossing. The flow depth at U is the largest
/// depth in region U from then until impact (the head passing through U). Impact is the first
/// sample after that crossing at which the flow pushes the barrier or the deflector (a positive
/// normal force), so a grain bouncing far ahead of the front does not count.
struct RecorderSetup {
  Vec3 barrier_normal;                     // unit, downstream: a push by the flow is positive
  Vec3 deflector_normal;                   // unit, away from the base: a push up from below is positive
  Real plane_u_x = 0;                      // m, x of region U's upstream face on the base
  std::size_t min_overflow_particles = 3;  // region D speeds count from this many particles
  std::vector<Real> station_distance;      // m upstream of the barrier foot, one per station
  std::vector<Real> station_x;             // m, x of each station's centre on the base
};

/// One event of the run: when and how large.
struct Peak {
  Real value = 0;
  Real time = 0;  // s after gate removal
  bool seen = false;
  void offer(Real v, Real t) {
    if (!seen || v > value) {
      value = v;
      time = t;
      seen = true;
    }
  }
};

/// Everything record() builds on beside the two CSV files: a checkpoint saves it whole.
struct RecorderState {
  FlumeSample last;
  bool have_last = false;
  std::optional<Real> impact_time, plane_u_time;
  Real v_before = 0, h_at_impact = 0;
  Peak ke_u, overflow_speed, barrier_force, discharge;
  // At each station: the sample before impact, and the largest depth and velocity from the gate's
  // removal until impact (the head passing).
  std::vector<StationStats> stations_before_impact;
  std::vector<Peak> station_depth, station_velocity;

  /// Every member, in one list (the checkpoint's order); `last` is visited through its own list.
  template <class Self, class F>
  static void members(Self& s, F&& f) {
    f(s.last), f(s.have_last), f(s.impact_time), f(s.plane_u_time), f(s.v_before), f(s.h_at_impact);
    f(s.ke_u), f(s.overflow_speed), f(s.barrier_force), f(s.discharge);
    f(s.stations_before_impact), f(s.station_depth), f(s.station_velocity);
  }
};

class FlumeRecorder {
 public:
  FlumeRecorder(const std::filesystem::path& out_dir, const RecorderSetup& setup);
  /// Continues a stopped run from the state save() wrote: both CSVs are cut back to where they
  /// stood then and appended to.
  FlumeRecorder(const std::filesystem::path& out_dir, const RecorderSetup& setup, BinaryReader& state);
  /// Everything record() builds on (CSV sizes, the last sample, impact, plane U, peaks), bit for bit.
  void save(BinaryWriter& w) const;
  void record(const FlumeSample& s);

  bool impact_detected() const { return st_.impact_time.has_value(); }
  /// s after gate removal (resolution: the output interval).
  std::optional<Real> impact_time() const { return st_.impact_time; }
  /// s after gate removal when the front reached plane U (interpolated between samples).
  std::optional<Real> plane_u_time() const { return st_.plane_u_time; }
  /// The flume entries of summary.json (impact, Froude and Savage need h and v: see flume.md).
  nlohmann::json summary() const;
  /// summary()'s "stations": per station, the flow just before impact and its peaks until then.
  nlohmann::json station_summary() const;
  const FlumeSample& last() const { return st_.last; }
  Real front_velocity_before_impact() const { return st_.v_before; }
  Real depth_at_impact() const { return st_.h_at_impact; }

  /// 1-based columns of timeseries.csv for plots.
  static int column(const std::string& name);
  static const std::vector<std::string>& timeseries_columns();
  static const std::vector<std::string>& wall_force_columns();
  static const std::vector<std::string>& station_columns();

 private:
  /// The sample's rows of the three CSV files.
  void write_rows(const FlumeSample& s);
  /// Plane U, impact and the peaks, from a sample after the gate's removal.
  void track_events(const FlumeSample& s);

  RecorderSetup setup_;
  io::CsvWriter timeseries_, forces_, stations_;
  RecorderState st_;
};

}  // namespace talus::analysis
