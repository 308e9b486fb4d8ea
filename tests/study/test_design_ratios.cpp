// The design ratios of a case against its control, from time series with known answers: a case
// whose overflow is 0.9 of its control's, shifted by the difference of their impact times, gives
// k = 0.9 by every definition; a case with 1.15 times the control's energy in U gives E/E_c = 1.15
// sample by sample and over every window; samples with too few particles in D, or a control
// without a flow in U, do not count.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "study/design_ratios.hpp"

namespace talus::study {
namespace {

// timeseries.csv's columns the ratios read, sampled every 0.01 s from 0 to 1.5 s after release.
// Speeds: a bump that starts `impact` s after release; energy: `energy_scale` x a bump at 0.3 s.
io::CsvTable series(double impact, double speed_scale, double energy_scale, double d_particles = 10) {
  io::CsvTable t;
  t.cols = {"time_after_release_s", "ke_U_translational_J", "particles_D", "mean_speed_D_m_s",
            "max_speed_D_m_s"};
  for (int i = 0; i <= 150; ++i) {
    const double time = 0.01 * i, s = time - impact;
    const double speed = s >= 0 ? speed_scale * (1 + std::sin(3 * s)) : 0.0;
    const double energy = energy_scale * std::exp(-(time - 0.3) * (time - 0.3) / 0.2);
    t.rows.push_back({time, energy, s >= 0 ? d_particles : 0.0, speed, 1.7 * speed});
  }
  return t;
}

// The energy in U as a share of its peak: exp(-(t - 0.3)^2 / 0.2) is 1 at 0.3 s and e^-1 at
// 0.3 + sqrt(0.2) s, between samples 0.01 s apart: linear interpolation is within
// h^2 / 8 |f''| = 1e-4 / 8 x 3.7 = 5e-5 of the curve there.
TEST(EnergyShareOfPeak, GaussianBumpGivesItsAnalyticShare) {
  const io::CsvTable run = series(0.5, 1.0, 7.0);
  EXPECT_NEAR(energy_share_of_peak(run, 0.3), 1.0, 1e-12);
  EXPECT_NEAR(energy_share_of_peak(run, 0.3 + std::sqrt(0.2)), std::exp(-1.0), 1e-4);
  EXPECT_TRUE(std::isnan(energy_share_of_peak(run, 2.0)));  // after the last sample
}

TEST(WindowMean, LinearSeriesGivesTheMeanOfItsSamples) {
  std::vector<double> t, y;
  for (int i = 0; i < 100; ++i) {
    t.push_back(0.01 * i);
    y.push_back(2 * t.back());
  }
  // Samples 0.10 .. 0.19 of [0.05 + 0.05, 0.05 + 0.15): mean of 2 t is 2 x 0.145.
  EXPECT_NEAR(window_mean(t, y, 0.05, {0.05, 0.15}), 0.29, 1e-12);
  EXPECT_TRUE(std::isnan(window_mean(t, y, 5.0, {0, 0.1})));
  // A count below the minimum drops the sample.
  std::vector<double> n(t.size(), 5.0);
  n[10] = 1;
  EXPECT_NEAR(window_mean(t, y, 0.0, {0.1, 0.12}, &n, 3), 2 * 0.11, 1e-12);
  EXPECT_NEAR(peak_after(t, y, 0.5, &n, 3), 2 * 0.99, 1e-12);
  EXPECT_TRUE(std::isnan(peak_after(t, y, 0.5, &n, 6)));
}

TEST(DesignRatios, ScaledOverflowGivesTheScaleByEveryDefinition) {
  const io::CsvTable c = series(0.45, 0.9, 1.15), ctl = series(0.40, 1.0, 1.0);
  const DesignRatios r = design_ratios(c, 0.45, ctl, 0.40);
  EXPECT_NEAR(r.k_peak_mean, 0.9, 1e-12);
  EXPECT_NEAR(r.k_peak_max, 0.9, 1e-12);
  ASSERT_EQ(r.k_window.size(), k_windows().size());
  for (const WindowRatio& k : r.k_window)
    EXPECT_NEAR(k.ratio, 0.9, 1e-9) << k.window.from << "-" << k.window.to;
  EXPECT_NEAR(r.energy_peak, 1.15, 1e-12);
  EXPECT_NEAR(r.energy_window_peak, 1.15, 1e-12);
  for (const WindowRatio& e : r.energy_window) EXPECT_NEAR(e.ratio, 1.15, 1e-12) << e.window.from;
}

TEST(DesignRatios, NoDataGivesNaNNotANumberFromNothing) {
  // No flow in D at all (fewer particles than the minimum): no k.
  const io::CsvTable c = series(0.45, 0.9, 1.0, 2), ctl = series(0.40, 1.0, 1.0);
  const DesignRatios r = design_ratios(c, 0.45, ctl, 0.40);
  EXPECT_TRUE(std::isnan(r.k_peak_mean));
  for (const WindowRatio& k : r.k_window) EXPECT_TRUE(std::isnan(k.ratio));
  // A control without energy in U: no E/E_c.
  const DesignRatios e = design_ratios(series(0.45, 1, 1), 0.45, series(0.40, 1, 0), 0.40);
  EXPECT_TRUE(std::isnan(e.energy_peak));
  EXPECT_TRUE(std::isnan(e.energy_window_peak));
  EXPECT_TRUE(e.energy_series.empty());
}

TEST(DesignRatios, EnergySeriesLeavesOutWhereTheControlIsNearlyEmpty) {
  const io::CsvTable c = series(0.45, 1, 2.0), ctl = series(0.40, 1, 1.0);
  const auto s = design_ratios(c, 0.45, ctl, 0.40).energy_series;
  ASSERT_FALSE(s.empty());
  // exp(-(t - 0.3)^2 / 0.2) > 0.01 for |t - 0.3| < sqrt(0.2 ln 100) = 0.960 s.
  for (const auto& [t, q] : s) {
    EXPECT_LT(std::abs(t - 0.3), std::sqrt(0.2 * std::log(100.0)) + 1e-9);
    EXPECT_NEAR(q, 2.0, 1e-12);
  }
  EXPECT_EQ(s.size(), 126u);  // t = 0.00 .. 1.25 s: every sample inside that band
}

}  // namespace
}  // namespace talus::study
