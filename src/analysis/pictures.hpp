#pragma once
/// Pictures through gnuplot: a side view of the flume (particles as discs coloured by speed, the
/// walls as lines) and a plot of the time series. The data and the gnuplot script are written
/// first (atomically), then `gnuplot` is called; without gnuplot the script and data stay, so the
/// picture can be made later (`gnuplot NAME.gp` in the same folder).
#include <filesystem>
#include <string>
#include <vector>

#include "core/particle_store.hpp"

namespace talus::analysis {

/// A wall seen from the side: a line in the x-z plane, m.
struct SideSegment {
  std::string name;
  Real x0 = 0, z0 = 0, x1 = 0, z1 = 0;
};

/// Writes `<dir>/<stem>.dat` and `<dir>/<stem>.gp`, then, when gnuplot is there, `<stem>.png`.
/// Returns whether the PNG was made. `title` goes on the picture.
bool side_view(const std::filesystem::path& dir, const std::string& stem, const ParticleStore& ps,
               const std::vector<SideSegment>& walls, const std::string& title, Real x_lo, Real x_hi,
               Real z_hi);

/// One panel of the time-series plot: columns of the CSV (1-based) against column `x_column`.
struct Panel {
  std::string ylabel;
  std::vector<std::pair<int, std::string>> curves;  // (column, legend)
};

/// Writes `<dir>/<stem>.gp` plotting `csv` (in `dir`), one panel per entry, then the PNG.
bool timeseries_plot(const std::filesystem::path& dir, const std::string& stem, const std::string& csv,
                     int x_column, const std::string& xlabel, const std::vector<Panel>& panels);

}  // namespace talus::analysis
