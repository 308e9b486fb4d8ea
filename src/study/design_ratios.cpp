#include "study/design_ratios.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace talus::study {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool counts(const std::vector<double>* count, std::size_t i, double min_count) {
  return !count || (i < count->size() && (*count)[i] >= min_count);
}

// The columns of timeseries.csv these ratios read.
struct Overflow {
  std::vector<double> t, mean, max, n;
  explicit Overflow(const io::CsvTable& ts)
      : t(ts.column("time_after_release_s")),
        mean(ts.column("mean_speed_D_m_s")),
        max(ts.column("max_speed_D_m_s")),
        n(ts.column("particles_D")) {}
};

double finite_max(const std::vector<double>& v) {
  double m = 0;
  for (const double x : v)
    if (std::isfinite(x)) m = std::max(m, x);
  return m;
}

// The kinetic energy in U of one run, with its peak: a control's energy below kEnergyFloor of its
// peak (before the head arrives, after the flow has gone) makes no ratio.
struct EnergyU {
  std::vector<double> t, e;
  double peak;
  explicit EnergyU(const io::CsvTable& ts)
      : t(ts.column("time_after_release_s")), e(ts.column("ke_U_translational_J")), peak(finite_max(e)) {}
  bool measurable(double control_e) const { return control_e > kEnergyFloor * peak; }
};

std::vector<std::pair<double, double>> ratio_series(const EnergyU& a, const EnergyU& b) {
  std::vector<std::pair<double, double>> out;
  for (std::size_t i = 0; i < a.t.size() && i < a.e.size(); ++i) {
    if (!(a.t[i] >= 0)) continue;
    const double control_e = interpolate(b.t, b.e, a.t[i]);
    if (b.measurable(control_e) && std::isfinite(a.e[i])) out.emplace_back(a.t[i], a.e[i] / control_e);
  }
  return out;
}

}  // namespace

double interpolate(const std::vector<double>& x, const std::vector<double>& y, double xq) {
  for (std::size_t i = 1; i < x.size() && i < y.size(); ++i)
    if (x[i - 1] <= xq && xq <= x[i]) {
      if (x[i] == x[i - 1]) return y[i];
      return y[i - 1] + (y[i] - y[i - 1]) * (xq - x[i - 1]) / (x[i] - x[i - 1]);
    }
  return kNaN;
}

double window_mean(const std::vector<double>& t, const std::vector<double>& y, double t0, Window w,
                   const std::vector<double>* count, double min_count) {
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < t.size() && i < y.size(); ++i) {
    if (!(t[i] >= t0 + w.from && t[i] < t0 + w.to) || !std::isfinite(y[i]) || !counts(count, i, min_count))
      continue;
    sum += y[i];
    ++n;
  }
  return n ? sum / n : kNaN;
}

double peak_after(const std::vector<double>& t, const std::vector<double>& y, double t0,
                  const std::vector<double>* count, double min_count) {
  double best = kNaN;
  for (std::size_t i = 0; i < t.size() && i < y.size(); ++i)
    if (t[i] >= t0 && std::isfinite(y[i]) && counts(count, i, min_count))
      best = std::isfinite(best) ? std::max(best, y[i]) : y[i];
  return best;
}

double energy_share_of_peak(const io::CsvTable& run, double t) {
  const EnergyU e(run);
  return e.peak > 0 ? interpolate(e.t, e.e, t) / e.peak : kNaN;
}

std::vector<Window> k_windows() { return {{0, 0.1}, {0, 0.25}, {0, 0.5}}; }

std::vector<Window> energy_windows() {
  std::vector<Window> w;
  for (int j = 0; j < 10; ++j) w.push_back({0.05 * j, 0.05 * (j + 1)});
  return w;
}

namespace {

// The sample-by-sample readings of r.energy_series around the case's impact (NaN without one):
// the mean before it, the lowest within kSettleAfterImpact of it, the highest from then on and
// when.
void energy_samples(DesignRatios& r, double impact) {
  r.energy_before = r.energy_impact_low = r.energy_peak = r.energy_peak_time = kNaN;
  if (!std::isfinite(impact)) return;
  double before_sum = 0;
  int before_n = 0;
  for (const auto& [t, q] : r.energy_series) {
    if (t < impact) {
      before_sum += q;
      ++before_n;
    } else if (t < impact + kSettleAfterImpact) {
      if (!(q >= r.energy_impact_low)) r.energy_impact_low = q;
    } else if (!(q <= r.energy_peak)) {
      r.energy_peak = q;
      r.energy_peak_time = t;
    }
  }
  if (before_n) r.energy_before = before_sum / before_n;
}

}  // namespace

DesignRatios design_ratios(const io::CsvTable& c, double c_impact, const io::CsvTable& ctl,
                           double ctl_impact) {
  DesignRatios r;
  const Overflow a(c), b(ctl);
  const double m = kMinOverflowParticles;
  // Peaks from the gate's removal on (as the run's summary takes them).
  r.k_peak_mean = peak_after(a.t, a.mean, 0, &a.n, m) / peak_after(b.t, b.mean, 0, &b.n, m);
  r.k_peak_max = peak_after(a.t, a.max, 0, &a.n, m) / peak_after(b.t, b.max, 0, &b.n, m);
  for (const Window w : k_windows())
    r.k_window.push_back({w, window_mean(a.t, a.mean, c_impact, w, &a.n, m) /
                                 window_mean(b.t, b.mean, ctl_impact, w, &b.n, m)});

  // E/E_c on the case's clock: both runs are the same flow until impact, so the same time after
  // release compares the same flow.
  const EnergyU ea(c), eb(ctl);
  r.energy_series = ratio_series(ea, eb);
  energy_samples(r, c_impact);
  r.energy_window_peak = kNaN;
  for (const Window w : energy_windows()) {
    const double control = window_mean(eb.t, eb.e, c_impact, w);
    const double q = eb.measurable(control) ? window_mean(ea.t, ea.e, c_impact, w) / control : kNaN;
    r.energy_window.push_back({w, q});
    if (w.from >= kSettleAfterImpact - 1e-12 && std::isfinite(q))
      r.energy_window_peak = std::isfinite(r.energy_window_peak) ? std::max(r.energy_window_peak, q) : q;
  }
  return r;
}

}  // namespace talus::study
