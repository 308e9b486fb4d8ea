#pragma once
/// The design ratios of Ng et al. (2017) taken several ways from two time series (a deflector case
/// and its control), so that a reader can tell a design effect from the chaos of one realisation.
///
/// One particle's speed, or one sample of a quantity that jumps from sample to sample, is noise-
/// prone: two codes that agree on every averaged quantity of the same flume differ by some 15 % in
/// k taken from the peak of the maximum speed in D, and by some 7 % from the peak of its mean
/// (docs/ng2017.md). So the overflow-velocity ratio k is given from the peak of the mean speed in
/// D (the paper's definition, as talus reads it), from the peak of the maximum speed, and from the
/// mean speed over windows after each run's own impact; and E/E_c both sample by sample and as
/// the ratio of means over short windows.
#include <string>
#include <utility>
#include <vector>

#include "io/csv_reader.hpp"

namespace talus::study {

/// Linear interpolation of y(x) at xq (x increasing); NaN outside.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double xq);

/// A run's translational kinetic energy in U at time t (after release) as a share of its peak:
/// where a control's share is a few per cent, E/E_c is a ratio of two nearly empty regions.
double energy_share_of_peak(const io::CsvTable& run, double t);

/// [from, to) s after an event.
struct Window {
  double from = 0, to = 0;
};

/// The mean of y over the samples with t0 + from <= t < t0 + to whose `count` (where given) is at
/// least `min_count`; NaN when no sample qualifies.
double window_mean(const std::vector<double>& t, const std::vector<double>& y, double t0, Window w,
                   const std::vector<double>* count = nullptr, double min_count = 0);

/// The largest y over the samples with t >= t0 whose `count` (where given) is at least
/// `min_count`; NaN when none.
double peak_after(const std::vector<double>& t, const std::vector<double>& y, double t0,
                  const std::vector<double>* count = nullptr, double min_count = 0);

struct WindowRatio {
  Window window;  // after the case's impact (E/E_c) or after each run's own impact (k)
  double ratio = 0;
};

struct DesignRatios {
  double k_peak_mean = 0;                  // peak mean speed in D over the control's (the paper's k)
  double k_peak_max = 0;                   // peak maximum speed in D (one particle) over the control's
  std::vector<WindowRatio> k_window;       // mean speed in D over each window after each run's impact
  double energy_peak = 0;                  // highest E/E_c sample `kSettleAfterImpact` or more after impact
  double energy_peak_time = 0;             // and when, s after release
  double energy_before = 0;                // mean E/E_c sample before impact (the same flow: near 1)
  double energy_impact_low = 0;            // lowest E/E_c sample within `kSettleAfterImpact` of impact
  double energy_window_peak = 0;           // highest windowed E/E_c of those windows
  std::vector<WindowRatio> energy_window;  // E/E_c as the ratio of window means, after impact
  // E/E_c sample by sample after the gate's removal, (t, E/E_c): the case's translational kinetic
  // energy in U over the control's, interpolated to the case's times, where the control's is
  // above kEnergyFloor of its peak.
  std::vector<std::pair<double, double>> energy_series;
};

/// The windows the report states: k over 0-0.1, 0-0.25 and 0-0.5 s after impact (the first surge
/// over the structure, then the whole overflow); E/E_c over 0.05 s windows from impact to 0.5 s
/// after it.
std::vector<Window> k_windows();
std::vector<Window> energy_windows();
/// E/E_c drops at impact and peaks once the overflow starts: its peak is sought from this long
/// after impact on, s.
constexpr double kSettleAfterImpact = 0.1;
/// Region D speeds count from this many particles (as the run's own peak does: RecorderSetup).
constexpr double kMinOverflowParticles = 3;
/// E/E_c counts only where the control's E is above this fraction of its peak: the ratio of two
/// near-empty slabs is noise.
constexpr double kEnergyFloor = 0.01;

/// From two timeseries.csv tables and each run's impact time (s after release). A ratio without
/// data (no impact, no flow in D, an empty control) is NaN.
DesignRatios design_ratios(const io::CsvTable& c, double c_impact, const io::CsvTable& ctl,
                           double ctl_impact);

}  // namespace talus::study
