#include "analysis/pictures.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>

#include <fmt/format.h>

#include "io/atomic_file.hpp"
#include "io/gnuplot.hpp"

namespace talus::analysis {

namespace fs = std::filesystem;

namespace {

// The walls as gnuplot arrows, each cut at the top of the picture (gnuplot does not clip arrows).
std::string wall_arrows(const std::vector<SideSegment>& walls, Real z_hi) {
  std::string arrows;
  for (auto w : walls) {
    if (w.z0 > z_hi && w.z1 > z_hi) continue;
    if (w.z1 > z_hi) {
      w.x1 = w.x0 + (w.x1 - w.x0) * (z_hi - w.z0) / (w.z1 - w.z0);
      w.z1 = z_hi;
    } else if (w.z0 > z_hi) {
      w.x0 = w.x1 + (w.x0 - w.x1) * (z_hi - w.z1) / (w.z0 - w.z1);
      w.z0 = z_hi;
    }
    arrows += fmt::format("set arrow from {:.6g},{:.6g} to {:.6g},{:.6g} nohead lw 3 lc rgb 'black' front\n",
                          w.x0, w.z0, w.x1, w.z1);
  }
  return arrows;
}

// Axes, ranges, palette and walls of a side view, sized so that one metre is about 700 pixels
// with the aspect ratio kept (size ratio -1); `terminal` gets the size as its two {} fields.
std::string side_frame_setup(const std::string& terminal, const std::vector<SideSegment>& walls, Real x_lo,
                             Real x_hi, Real z_hi) {
  const int width = std::clamp(static_cast<int>(700 * (x_hi - x_lo)) + 200, 800, 3000);
  const int height = std::clamp(static_cast<int>(700 * z_hi) + 150, 300, 2000);
  return fmt::format(fmt::runtime(terminal), width, height) +
         fmt::format(
             "set xlabel 'x along the channel base (m)'\nset ylabel 'z normal to the base (m)'\n"
             "set size ratio -1\nset xrange [{:.6g}:{:.6g}]\nset yrange [0:{:.6g}]\n"
             "set cblabel 'speed (m/s)'\nset palette rgb 33,13,10\nset style fill solid noborder\n{}",
             x_lo, x_hi, z_hi, wall_arrows(walls, z_hi));
}

}  // namespace

bool side_view(const fs::path& dir, const std::string& stem, const ParticleStore& ps,
               const std::vector<SideSegment>& walls, const std::string& title, Real x_lo, Real x_hi,
               Real z_hi) {
  std::string data = "# x_m z_m radius_m speed_m_s\n";
  for (const std::uint32_t i : ps.by_id())
    data += fmt::format("{:.6g} {:.6g} {:.6g} {:.6g}\n", ps.x[i].x, ps.x[i].z, ps.radius[i], norm(ps.v[i]));
  io::write_file_atomic(dir / (stem + ".dat"), data);
  const std::string script =
      side_frame_setup("set terminal pngcairo size {},{} font ',11'\n", walls, x_lo, x_hi, z_hi) +
      fmt::format("set output {}\nset title {}\nplot {} using 1:2:3:4 with circles lc palette notitle\n",
                  io::gnuplot_string(stem + ".png"), io::gnuplot_string(title),
                  io::gnuplot_string(stem + ".dat"));
  return io::draw_with_gnuplot(dir, stem, script, {stem + ".png"});
}

void write_side_frame(const fs::path& file, const ParticleStore& ps) {
  std::string bytes;
  bytes.reserve(ps.n_owned() * 4 * sizeof(float));
  for (const std::uint32_t i : ps.by_id()) {
    const float v[4] = {static_cast<float>(ps.x[i].x), static_cast<float>(ps.x[i].z),
                        static_cast<float>(ps.radius[i]), static_cast<float>(norm(ps.v[i]))};
    bytes.append(reinterpret_cast<const char*>(v), sizeof v);
  }
  io::write_file_atomic(file, bytes);
}

Real side_frame_top(const fs::path& file) {
  std::string bytes;
  try {
    bytes = io::read_file(file);
  } catch (const std::exception&) {
    return 0;
  }
  Real top = 0;
  for (std::size_t at = 0; at + 4 * sizeof(float) <= bytes.size(); at += 4 * sizeof(float)) {
    float v[4];
    std::memcpy(v, bytes.data() + at, sizeof v);
    if (std::isfinite(v[1] + v[2])) top = std::max(top, static_cast<Real>(v[1] + v[2]));
  }
  return top;
}

bool side_animation(const fs::path& dir, const std::string& stem, const std::vector<Frame>& frames,
                    const std::vector<SideSegment>& walls, Real x_lo, Real x_hi, Real z_hi, Real v_max,
                    int delay) {
  std::string script =
      side_frame_setup(
          fmt::format("set terminal gif animate delay {} optimize size {{}},{{}} font ',11'\n", delay), walls,
          x_lo, x_hi, z_hi) +
      fmt::format("set output {}\nset cbrange [0:{:.6g}]\n", io::gnuplot_string(stem + ".gif"), v_max);
  for (const Frame& f : frames)
    script += fmt::format(
        "set title {}\nplot {} binary format='%4float' using 1:2:3:4 with circles lc palette notitle\n",
        io::gnuplot_string(f.caption), io::gnuplot_string(f.file));
  script += "unset output\n";
  return io::draw_with_gnuplot(dir, stem, script, {stem + ".gif"});
}

bool timeseries_plot(const fs::path& dir, const std::string& stem, const std::string& csv, int x_column,
                     const std::string& xlabel, const std::vector<Panel>& panels) {
  std::string script = fmt::format(
      "set terminal pngcairo size 1200,{} font ',10'\nset output {}\n"
      "set datafile separator ','\nset key top left\nset grid\n"
      "set multiplot layout {},1\nset xlabel {}\n",
      300 * panels.size(), io::gnuplot_string(stem + ".png"), panels.size(), io::gnuplot_string(xlabel));
  for (const auto& p : panels) {
    script += fmt::format("set ylabel {}\nplot ", io::gnuplot_string(p.ylabel));
    for (std::size_t k = 0; k < p.curves.size(); ++k)
      script += fmt::format("{}{} every ::1 using {}:{} with lines lw 2 title {}", k ? ", " : "",
                            io::gnuplot_string(csv), x_column, p.curves[k].first,
                            io::gnuplot_string(p.curves[k].second));
    script += "\n";
  }
  script += "unset multiplot\n";
  return io::draw_with_gnuplot(dir, stem, script, {stem + ".png"});
}

}  // namespace talus::analysis
