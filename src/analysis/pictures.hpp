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

/// A frame of the animated side view: x, z, radius and speed of every owned particle as 32-bit
/// floats (gnuplot's `binary format='%4float'`), written atomically to `file`.
void write_side_frame(const std::filesystem::path& file, const ParticleStore& ps);

/// The highest particle top (z + r) of a frame write_side_frame wrote, m (0 when unreadable).
Real side_frame_top(const std::filesystem::path& file);

/// The frames of an animation, in order, each with its caption.
struct Frame {
  std::string file;  // relative to the animation's folder
  std::string caption;
};

/// Writes `<dir>/<stem>.gp` and, when gnuplot is there, `<stem>.gif`: the frames as an animated
/// side view (`delay` in 1/100 s a frame), particles coloured by speed on the fixed scale [0, v_max]
/// so that colours mean the same in every frame, and the walls (as side_view draws them).
bool side_animation(const std::filesystem::path& dir, const std::string& stem,
                    const std::vector<Frame>& frames, const std::vector<SideSegment>& walls, Real x_lo,
                    Real x_hi, Real z_hi, Real v_max, int delay);

/// One panel of the time-series plot: columns of the CSV (1-based) against column `x_column`.
struct Panel {
  std::string ylabel;
  std::vector<std::pair<int, std::string>> curves;  // (column, legend)
};

/// Writes `<dir>/<stem>.gp` plotting `csv` (in `dir`), one panel per entry, then the PNG.
bool timeseries_plot(const std::filesystem::path& dir, const std::string& stem, const std::string& csv,
                     int x_column, const std::string& xlabel, const std::vector<Panel>& panels);

}  // namespace talus::analysis
