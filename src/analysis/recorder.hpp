#pragma once
/// The flume's measurements while the run goes: one row per output time in timeseries.csv and
/// wall_forces.csv (appended and flushed, so a stopped run keeps them), and the events the
/// summary reports: impact, the flow just before it, peaks of energy in U, of overflow speed in D
/// and of the force on the barrier.
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "analysis/front.hpp"
#include "analysis/overflow.hpp"
#include "analysis/regions.hpp"
#include "core/binary_io.hpp"
#include "io/csv_writer.hpp"

namespace talus::analysis {

struct FlumeSample {
  std::string stage;            // fill, settle, tilt, flow, after_impact
  Real time = 0;                // s, run clock (fill and settle, then tilt and flow)
  Real after_release = 0;       // s since the gate was removed (negative before)
  std::int64_t step = 0;
  Real ke_translational = 0;    // J, every particle
  Real ke_rotational = 0;       // J
  RegionStats u, d;
  Front front;
  Real depth_u = 0;             // m
  MassBalance mass;
  Vec3 barrier_force;           // N, on the barrier
  Vec3 deflector_force;         // N, on the deflector (zero without one)
  Real discharge = 0;           // kg/s over the crest since the previous sample
};

/// Fixed by the geometry: how forces are split and where the flow meets the structure.
///
/// "Just before impact" is when the front reaches plane U (the upstream face of region U, on the
/// base): the front velocity is interpolated to that crossing. The flow depth at U is the largest
/// depth in region U from then until impact (the head passing through U). Impact is the first
/// sample after that crossing at which the flow pushes the barrier or the deflector (a positive
/// normal force), so a grain bouncing far ahead of the front does not count.
struct RecorderSetup {
  Vec3 barrier_normal;      // unit, downstream: a push by the flow is positive
  Vec3 deflector_normal;    // unit, away from the base: a push up from below is positive
  Real plane_u_x = 0;       // m, x of region U's upstream face on the base
  std::size_t min_overflow_particles = 3;  // region D speeds count from this many particles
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

class FlumeRecorder {
 public:
  FlumeRecorder(const std::filesystem::path& out_dir, const RecorderSetup& setup);
  /// Continues a stopped run from the state save() wrote: both CSVs are cut back to where they
  /// stood then and appended to.
  FlumeRecorder(const std::filesystem::path& out_dir, const RecorderSetup& setup, BinaryReader& state);
  /// Everything record() builds on (CSV sizes, the last sample, impact, plane U, peaks), bit for bit.
  void save(BinaryWriter& w) const;
  void record(const FlumeSample& s);

  bool impact_detected() const { return impact_time_.has_value(); }
  /// s after gate removal (resolution: the output interval).
  std::optional<Real> impact_time() const { return impact_time_; }
  /// s after gate removal when the front reached plane U (interpolated between samples).
  std::optional<Real> plane_u_time() const { return plane_u_time_; }
  /// The flume entries of summary.json (impact, Froude and Savage need h and v: see flume.md).
  nlohmann::json summary() const;
  const FlumeSample& last() const { return last_; }
  Real front_velocity_before_impact() const { return v_before_; }
  Real depth_at_impact() const { return h_at_impact_; }

  /// 1-based columns of timeseries.csv for plots.
  static int column(const std::string& name);
  static const std::vector<std::string>& timeseries_columns();
  static const std::vector<std::string>& wall_force_columns();

 private:
  RecorderSetup setup_;
  io::CsvWriter timeseries_, forces_;
  FlumeSample last_;
  bool have_last_ = false;
  std::optional<Real> impact_time_, plane_u_time_;
  Real v_before_ = 0, h_at_impact_ = 0;
  Peak ke_u_, overflow_speed_, barrier_force_, discharge_;
};

}  // namespace talus::analysis
