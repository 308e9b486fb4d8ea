#include "analysis/pictures.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "io/atomic_file.hpp"
#include "io/gnuplot.hpp"

namespace talus::analysis {

namespace fs = std::filesystem;

bool side_view(const fs::path& dir, const std::string& stem, const ParticleStore& ps,
               const std::vector<SideSegment>& walls, const std::string& title, Real x_lo, Real x_hi,
               Real z_hi) {
  std::string data = "# x_m z_m radius_m speed_m_s\n";
  for (std::size_t i = 0; i < ps.n_owned(); ++i)
    data += fmt::format("{:.6g} {:.6g} {:.6g} {:.6g}\n", ps.x[i].x, ps.x[i].z, ps.radius[i], norm(ps.v[i]));
  io::write_file_atomic(dir / (stem + ".dat"), data);
  // gnuplot does not clip arrows: cut each wall at the top of the picture.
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
  // Sized so that one metre is about 700 pixels, with the aspect ratio kept (size ratio -1).
  const int width = std::clamp(static_cast<int>(700 * (x_hi - x_lo)) + 200, 800, 3000);
  const int height = std::clamp(static_cast<int>(700 * z_hi) + 150, 300, 2000);
  const std::string script = fmt::format(
      "set terminal pngcairo size {},{} font ',11'\n"
      "set output {}\n"
      "set title {}\n"
      "set xlabel 'x along the channel base (m)'\nset ylabel 'z normal to the base (m)'\n"
      "set size ratio -1\nset xrange [{:.6g}:{:.6g}]\nset yrange [0:{:.6g}]\n"
      "set cblabel 'speed (m/s)'\nset palette rgb 33,13,10\nset style fill solid noborder\n"
      "{}"
      "plot {} using 1:2:3:4 with circles lc palette notitle\n",
      width, height, io::gnuplot_string(stem + ".png"), io::gnuplot_string(title), x_lo, x_hi, z_hi, arrows,
      io::gnuplot_string(stem + ".dat"));
  return io::draw_with_gnuplot(dir, stem, script, {stem + ".png"});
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
