#include "study/report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "io/gnuplot.hpp"
#include "io/markup.hpp"
#include "io/particle_csv.hpp"
#include "scenario/flume_geometry.hpp"
#include "study/case_files.hpp"
#include "study/design_ratios.hpp"
#include "study/slurm.hpp"
#include "study/study.hpp"

namespace talus::study {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- reading the case folders ----------------------------------------------------------------

// The numbers the report reads of a summary.json, at its top level and in its "geometry".
const std::vector<std::string> kSummaryKeys{"impact_time_s",
                                            "front_velocity_at_impact_m_s",
                                            "flow_depth_at_U_m",
                                            "froude_number",
                                            "savage_number",
                                            "bulk_density_kg_m3",
                                            "peak_ke_U_J",
                                            "peak_overflow_velocity_m_s",
                                            "peak_overflow_time_s",
                                            "peak_barrier_force_N",
                                            "retained_mass_kg",
                                            "overflow_mass_kg",
                                            "particles",
                                            "simulated_time_s",
                                            "wall_time_s"};
// The numbers the report reads of each of a summary's "stations".
const std::vector<std::string> kStationKeys{"distance_upstream_m", "depth_before_impact_m",
                                            "velocity_before_impact_m_s", "peak_depth_before_impact_m",
                                            "peak_velocity_before_impact_m_s"};
const std::vector<std::string> kGeometryKeys{
    "alpha_deg",         "B_m",     "l_m",    "L_m", "Rc_m", "highest_point_m", "slope_deg",
    "gate_to_barrier_m", "tip_x_m", "tip_z_m"};
// The columns of cases.csv: the geometry's first seven keys, then the summary's.
constexpr std::size_t kCasesCsvGeometryKeys = 7;

// A value as a message shows it: a scalar's JSON text (at most 60 bytes of it), an array's or an
// object's size (never dumped whole: it may be large, or nested deeper than a recursion can go).
std::string shown(const json& v) {
  if (v.is_array()) return fmt::format("an array of {} elements", v.size());
  if (v.is_object()) return fmt::format("an object of {} members", v.size());
  if (v.is_null() || v.is_boolean()) return v.dump();
  std::string text = v.dump(-1, ' ', /*ensure_ascii=*/true, json::error_handler_t::replace);
  if (text.size() > 60) text = text.substr(0, 60) + "...";
  return fmt::format("{} {}", v.is_string() ? "the string" : "the number", text);
}

[[noreturn]] void refuse(const std::string& file, std::string_view field, const json& found,
                         std::string_view expected) {
  throw InputError(fmt::format("{}: {} is {} (expected {})", file, field, shown(found), expected));
}

json parse_json(std::string_view text, const std::string& file, std::string_view what) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    // Not only parse_error: a number beyond double (5e806) is out_of_range (found by fuzz_report).
    // The parser's own words without its "[json.exception.parse_error.101] " tag, cut short.
    std::string why = e.what();
    if (const auto tag = why.find("] "); why.starts_with("[json.exception.") && tag != std::string::npos)
      why.erase(0, tag + 2);
    if (why.size() > 160) why = why.substr(0, 160) + "...";
    throw InputError(fmt::format("{}: not valid JSON: {} (expected {})", file, why, what));
  }
  if (!j.is_object()) refuse(file, "the whole file", j, fmt::format("a JSON object: {}", what));
  return j;
}

// An optional string member: absent or null gives `fallback`.
std::string string_member(const json& obj, const char* key, const std::string& file, std::string_view field,
                          std::string fallback) {
  const auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return fallback;
  if (!it->is_string()) refuse(file, field, *it, "a string");
  return it->get<std::string>();
}

// The report's own reading of a case's files: a missing file is missing data (the case is listed
// as missing, or its figure has no points); one that is there but damaged is refused.
std::optional<std::string> read_if_present(const fs::path& p) {
  std::error_code ec;
  if (!fs::exists(p, ec)) return std::nullopt;
  return io::read_file(p);
}

// A member of a JSON object as a number: NaN where the object lacks it or it is not a number (the
// report shows n/a; parse_case_summary has already refused a damaged one).
double number_or_nan(const json& obj, const std::string& key) {
  if (!obj.is_object()) return kNaN;
  const auto it = obj.find(key);
  return it != obj.end() && it->is_number() ? it->get<double>() : kNaN;
}

struct CaseData {
  std::string name, role, control_of, replicate_of;
  int replicate = 0;
  std::map<std::string, std::string> controls;
  fs::path dir;
  json summary;  // null when the case has no summary.json
  CaseTable ts;
  bool completed = false;
  bool flume() const { return summary.contains("geometry") && summary["geometry"].is_object(); }
  double geo(const std::string& key) const {
    return flume() ? number_or_nan(summary["geometry"], key) : kNaN;
  }
  double val(const std::string& key) const { return number_or_nan(summary, key); }
  bool deflector() const { return flume() && summary["geometry"].value("deflector", false); }
};

// ---- small numerics ---------------------------------------------------------------------------

std::string show(double v, int digits = 3) {
  return std::isfinite(v) ? fmt::format("{:.{}g}", v, digits) : std::string("n/a");
}

// ---- figures ----------------------------------------------------------------------------------

struct Series {
  explicit Series(std::string t = {}, std::vector<std::pair<double, double>> p = {})
      : title(std::move(t)), points(std::move(p)) {}
  std::string title;
  std::vector<std::pair<double, double>> points;
};

struct Figure {
  Figure(std::string n, std::string t, std::string x, std::string y)
      : name(std::move(n)), title(std::move(t)), xlabel(std::move(x)), ylabel(std::move(y)) {}
  std::string name;  // base file name
  std::string title, xlabel, ylabel;
  std::string style = "linespoints";
  std::vector<Series> series;
  std::string extra;              // gnuplot commands before plot (reference lines, ranges)
  std::string paper;              // the paper's finding (docs/ng2017.md, figures and results)
  std::vector<std::string> ours;  // what this study gives, and where it agrees
};

// Writes <name>.dat and <name>.gp and runs gnuplot for the PNG and the SVG (io::draw_with_gnuplot).
// Returns whether both exist afterwards.
bool draw(const fs::path& dir, const Figure& f) {
  std::string dat;
  for (const Series& s : f.series) {
    dat += "# " + io::gnuplot_string(s.title) + "\n";  // (one line, whatever the title holds)
    for (const auto& [x, y] : s.points)
      if (std::isfinite(x) && std::isfinite(y)) dat += fmt::format("{:.9g} {:.9g}\n", x, y);
    dat += "\n\n";
  }
  io::write_file_atomic(dir / (f.name + ".dat"), dat);
  std::string plot;
  for (std::size_t i = 0; i < f.series.size(); ++i)
    plot +=
        fmt::format("{}{} index {} with {} title {} noenhanced", i ? ", \\\n     " : "",
                    io::gnuplot_string(f.name + ".dat"), i, f.style, io::gnuplot_string(f.series[i].title));
  const std::string body = fmt::format(
      "set title {}\nset xlabel {}\nset ylabel {}\nset grid\nset key below\n{}\nplot {}\n",
      io::gnuplot_string(f.title), io::gnuplot_string(f.xlabel), io::gnuplot_string(f.ylabel), f.extra, plot);
  const std::string script = fmt::format(
      "# {} (talus report); rerun: gnuplot {}.gp\n"
      "set terminal pngcairo size 1000,620 font ',11'\nset output {}\n{}"
      "set terminal svg size 1000,620 dynamic font ',11'\nset output {}\nreplot\nunset output\n",
      f.name, f.name, io::gnuplot_string(f.name + ".png"), body, io::gnuplot_string(f.name + ".svg"));
  return io::draw_with_gnuplot(dir, f.name, script, {f.name + ".png", f.name + ".svg"});
}

std::string alpha_label(double a) { return fmt::format("alpha = {:g} deg", a); }

// Text from the sweep's files in the report's HTML (io::xml_escape) and CSV: a role or a study
// name may hold any characters, and must show as text, not as markup or extra cells.
std::string csv_text(std::string_view t) {
  std::string out = "\"";
  for (const char ch : t) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}

}  // namespace

StudyPlan parse_study_plan(std::string_view text, const std::string& file) {
  constexpr std::string_view kWhat = "the study.json that `talus sweep` writes";
  const json root = parse_json(text, file, kWhat);
  StudyPlan plan;
  plan.name = string_member(root, "name", file, "\"name\"", "?");
  const auto cases = root.find("cases");
  if (cases == root.end()) throw InputError(fmt::format("{}: no \"cases\" (expected {})", file, kWhat));
  if (!cases->is_array()) refuse(file, "\"cases\"", *cases, "an array of cases");
  std::set<std::string> names;
  for (std::size_t i = 0; i < cases->size(); ++i) {
    const json& c = (*cases)[i];
    const std::string field = fmt::format("\"cases\"[{}]", i);
    if (!c.is_object()) refuse(file, field, c, "an object with the case's \"name\"");
    PlannedCase pc;
    pc.name = string_member(c, "name", file, field + ".\"name\"", "");
    // The name is a folder under cases/: what folder_name keeps (no '/', no "..", not empty), so
    // that a damaged plan cannot send the report to read outside the sweep.
    if (pc.name.empty() || folder_name(pc.name) != pc.name)
      refuse(file, field + ".\"name\"", c.contains("name") ? c["name"] : json(),
             "a case name of letters, digits and -_.=, (it names the case's folder)");
    if (!names.insert(pc.name).second) refuse(file, field + ".\"name\"", c["name"], "each case named once");
    pc.role = string_member(c, "role", file, field + ".\"role\"", "case");
    pc.control_of = string_member(c, "control_of", file, field + ".\"control_of\"", "");
    pc.replicate_of = string_member(c, "replicate_of", file, field + ".\"replicate_of\"", "");
    if (const auto rep = c.find("replicate"); rep != c.end() && !rep->is_null()) {
      if (!rep->is_number_integer() || rep->get<std::int64_t>() < 0 || rep->get<std::int64_t>() > 1000000)
        refuse(file, field + ".\"replicate\"", *rep, "an integer from 0 to 1000000 (0: no replicates)");
      pc.replicate = rep->get<int>();
    }
    if (const auto ctl = c.find("controls"); ctl != c.end() && !ctl->is_null()) {
      if (!ctl->is_object())
        refuse(file, field + ".\"controls\"", *ctl, "an object: control kind -> case name");
      for (const auto& [kind, name] : ctl->items()) {
        if (!name.is_string())
          refuse(file, fmt::format("{}.\"controls\".\"{}\"", field, kind), name, "the name of a case");
        pc.controls[kind] = name.get<std::string>();
      }
    }
    plan.cases.push_back(std::move(pc));
  }
  return plan;
}

json parse_case_summary(std::string_view text, const std::string& file) {
  json s = parse_json(text, file, "the summary.json that `talus run` writes");
  string_member(s, "status", file, "\"status\"", "");
  auto check_numbers = [&](const json& obj, const std::vector<std::string>& keys, const std::string& prefix) {
    for (const std::string& k : keys)
      if (const auto it = obj.find(k); it != obj.end() && !it->is_number() && !it->is_null())
        refuse(file, prefix + "\"" + k + "\"", *it, "a number, or null where there is none");
  };
  check_numbers(s, kSummaryKeys, "");
  if (const auto st = s.find("stations"); st != s.end() && !st->is_null()) {
    if (!st->is_array()) refuse(file, "\"stations\"", *st, "an array of the flume's stations");
    for (std::size_t i = 0; i < st->size(); ++i) {
      const std::string field = fmt::format("\"stations\"[{}]", i);
      if (!(*st)[i].is_object()) refuse(file, field, (*st)[i], "an object (one station's flow)");
      check_numbers((*st)[i], kStationKeys, field + ".");
    }
  }
  if (const auto g = s.find("geometry"); g != s.end() && !g->is_null()) {
    if (!g->is_object()) refuse(file, "\"geometry\"", *g, "an object (the flume's derived geometry)");
    check_numbers(*g, kGeometryKeys, "\"geometry\".");
    if (const auto d = g->find("deflector"); d != g->end() && !d->is_boolean())
      refuse(file, "\"geometry\".\"deflector\"", *d, "true or false");
  }
  return s;
}

std::vector<std::pair<double, double>> chute_velocity_profile(const std::vector<io::CsvParticle>& particles,
                                                              double& diameter) {
  diameter = 0;
  double top = 0;
  for (const io::CsvParticle& p : particles) {
    diameter = std::max(diameter, 2 * p.radius);
    top = std::max(top, p.position.z);
  }
  std::vector<std::pair<double, double>> points;
  if (particles.empty() || !(top > 0)) return points;
  // Bins one diameter thick from the base, kept in a map: only bins that hold particles exist, so
  // the memory follows the particles, whatever the height of the highest one (a particle thrown
  // far up makes many empty bins, not a huge array). Fixed (base) particles, exactly at rest,
  // are left out.
  std::map<double, std::pair<double, double>> bins;  // bin index -> (sum of v_x, count)
  for (const io::CsvParticle& p : particles) {
    if (p.velocity.x == 0 && p.velocity.y == 0 && p.velocity.z == 0) continue;
    auto& [sum, count] = bins[std::floor(std::max(0.0, p.position.z) / diameter)];
    sum += p.velocity.x;
    count += 1;
  }
  double vmax = 0;
  for (const auto& [b, sc] : bins)
    if (sc.second >= 3) vmax = std::max(vmax, sc.first / sc.second);
  if (!(vmax > 0)) return points;
  for (const auto& [b, sc] : bins)
    if (sc.second >= 3) points.emplace_back(sc.first / sc.second / vmax, (b + 0.5) * diameter / top);
  return points;
}

namespace {

// ---- the steps of write_report ------------------------------------------------------------------

StudyPlan read_plan(const fs::path& study_dir) {
  const fs::path plan_file = study_dir / "study.json";
  const auto plan_text = read_if_present(plan_file);
  if (!plan_text)
    throw InputError(fmt::format(
        "{} holds no sweep (expected the study.json that `talus sweep` writes there)", study_dir.string()));
  return parse_study_plan(*plan_text, plan_file.string());
}

// Every case of the plan, finished or not, and where each is by name.
struct Cases {
  std::vector<CaseData> list;
  std::map<std::string, std::size_t> by_name;

  // A case's control of the given kind, as study.json names it (when that control has finished).
  const CaseData* control(const CaseData& c, const std::string& kind) const {
    const auto k = c.controls.find(kind);
    if (k == c.controls.end()) return nullptr;
    const auto it = by_name.find(k->second);
    return it != by_name.end() && list[it->second].completed ? &list[it->second] : nullptr;
  }
};

// One case's folder: its summary.json and, when it completed, its timeseries.csv; an unfinished
// case is added to `missing` with its status.
CaseData read_case(const fs::path& study_dir, const PlannedCase& c, std::vector<std::string>& missing) {
  CaseData d;
  d.name = c.name;
  d.role = c.role;
  d.control_of = c.control_of;
  d.replicate_of = c.replicate_of;
  d.replicate = c.replicate;
  d.controls = c.controls;
  d.dir = study_dir / "cases" / d.name;
  const fs::path summary_file = d.dir / "summary.json";
  if (const auto text = read_if_present(summary_file))
    d.summary = parse_case_summary(*text, summary_file.string());
  d.completed = d.summary.is_object() && d.summary.value("status", "") == "completed";
  if (d.completed) {
    const fs::path ts_file = d.dir / "timeseries.csv";
    if (const auto text = read_if_present(ts_file)) d.ts = parse_case_table(*text, ts_file.string());
  } else {
    missing.push_back(
        d.name + (d.summary.is_object() ? " (" + d.summary.value("status", "?") + ")" : " (no results)"));
  }
  return d;
}

// What a missing case's line adds: why it failed (its failed.json) and, for a case run by a Slurm
// array task, that task's job and its log.
std::string missing_details(const fs::path& study_dir, const std::string& name,
                            const std::map<std::string, std::string>& jobs) {
  std::string out;
  const json failed = read_json_or_null(study_dir / "cases" / name / "failed.json");
  if (failed.is_object() && failed.contains("error") && failed["error"].is_string()) {
    const std::string why = failed["error"].get<std::string>();
    out += fmt::format("; failed: {}", why.substr(0, why.find('\n')));
  }
  if (const auto it = jobs.find(name); it != jobs.end())
    out += fmt::format("; Slurm job {}, log slurm/logs/{}.out", it->second, it->second);
  return out;
}

Cases read_cases(const fs::path& study_dir, const StudyPlan& plan, std::vector<std::string>& missing) {
  Cases cases;
  const auto jobs = recorded_jobs(study_dir);
  for (const PlannedCase& c : plan.cases) {
    cases.by_name[c.name] = cases.list.size();
    const std::size_t before = missing.size();
    cases.list.push_back(read_case(study_dir, c, missing));
    if (missing.size() > before) missing.back() += missing_details(study_dir, c.name, jobs);
  }
  return cases;
}

// A deflector case, its same-R_c control and the ratios between them.
struct CaseRatios {
  const CaseData* c;
  const CaseData* ctl;
  DesignRatios r;
};

std::vector<CaseRatios> case_ratios(const Cases& cases) {
  std::vector<CaseRatios> out;
  for (const CaseData& c : cases.list) {
    if (!c.completed || !c.deflector()) continue;
    if (const CaseData* ctl = cases.control(c, "same_effective_height"))
      out.push_back(
          {&c, ctl, design_ratios(c.ts, c.val("impact_time_s"), ctl->ts, ctl->val("impact_time_s"))});
  }
  return out;
}

// ---- Fig. 6: E/E_c in region U against time, per angle -----------------------------------------

// A deflector case's E/E_c series against its control of the same R_c, and what it says of the paper
// (the readings are design_ratios', as in the ratios table).
void add_energy_ratio(Figure& f, const CaseRatios& x) {
  const CaseData &c = *x.c, &ctl = *x.ctl;
  const DesignRatios& d = x.r;
  const double impact = c.val("impact_time_s");
  // How much energy the control still has where the ratio peaks: a peak where E_c is a few per
  // cent of its own is a ratio of two nearly empty regions (the deposit has stopped the flow).
  const double ec_share = energy_share_of_peak(ctl.ts, d.energy_peak_time);
  f.ours.push_back(fmt::format(
      "{}: mean E/E_c before impact {} ({}), lowest within 0.1 s of impact (t = {} s) {}, "
      "highest afterwards {} at t = {} s, where E_c is {} % of its peak ({}).",
      c.name, show(d.energy_before),
      std::abs(d.energy_before - 1) <= 0.1 ? "agrees: near 1" : "differs from the paper's ~1", show(impact),
      show(d.energy_impact_low), show(d.energy_peak), show(d.energy_peak_time), show(100 * ec_share, 2),
      d.energy_peak >= 1.05 && d.energy_peak <= 1.3 ? "agrees with the paper's ~1.15"
                                                    : "differs from the paper's ~1.15"));
  if (!d.energy_series.empty())
    f.series.push_back(Series{fmt::format("{} ({}, R_c = {} mm)", c.name, alpha_label(c.geo("alpha_deg")),
                                          show(1000 * c.geo("Rc_m"))),
                              d.energy_series});
}

Figure fig6_energy_ratio(const std::vector<CaseRatios>& ratios) {
  Figure f{"fig6_energy_ratio", "Kinetic energy in region U relative to the control with the same R_c",
           "time after gate removal t (s)", "E / E_c (translational kinetic energy in U)"};
  f.style = "lines lw 2";
  f.extra = "set yrange [0:*]\nset arrow from graph 0, first 1 to graph 1, first 1 nohead dt 2 lc rgb 'gray'";
  f.paper =
      "Near 1 before impact; a sharp drop at impact (about t = 0.44 s for alpha = 90 deg); a peak of "
      "about 1.15 once overflow starts (Fig. 6).";
  for (const CaseRatios& x : ratios) add_energy_ratio(f, x);
  return f;
}

// ---- Fig. 9: peak overflow velocity ratio against L/h, per angle --------------------------------
// ---- Fig. 10: reduction factor k against R_c/h ------------------------------------------------

// A deflector case's angle as a key of the series maps: NaN, from a summary without the angle,
// would have no order.
double alpha_key(const CaseData& c) {
  return std::isnan(c.geo("alpha_deg")) ? std::numeric_limits<double>::infinity() : c.geo("alpha_deg");
}

// Finite points only: the series are sorted, and NaN has no order.
void add_finite(Series& s, double x, double y) {
  if (std::isfinite(x) && std::isfinite(y)) s.points.emplace_back(x, y);
}

Figure fig9_overflow_velocity_ratio(const Cases& cases) {
  Figure f9{"fig9_overflow_velocity_ratio",
            "Peak overflow velocity against the control as tall as the structure's highest point",
            "L / h (deflector horizontal length / approach flow depth)", "v_{peak} / v_{peak,control} (-)"};
  f9.extra = "set arrow from graph 0, first 1 to graph 1, first 1 nohead dt 2 lc rgb 'gray'";
  f9.paper =
      "L/h = 0.1 lowers the ratio; longer deflectors raise it, by up to about 22 %; steeper deflectors "
      "(towards 90 deg) raise it (Fig. 9).";
  std::map<double, Series> s9;
  for (const CaseData& c : cases.list) {
    if (!c.completed || !c.deflector()) continue;
    const CaseData* top = cases.control(c, "highest_point");
    if (!top) continue;
    const double h = c.val("flow_depth_at_U_m"), v = c.val("peak_overflow_velocity_m_s");
    const double a = alpha_key(c);
    const double r = v / top->val("peak_overflow_velocity_m_s");
    s9.try_emplace(a, alpha_label(a));
    add_finite(s9[a], c.geo("L_m") / h, r);
    f9.ours.push_back(fmt::format("{}: L/h = {}, ratio {} against {}.", c.name, show(c.geo("L_m") / h),
                                  show(r), top->name));
  }
  for (auto& [a, s] : s9) {
    std::sort(s.points.begin(), s.points.end());
    if (s.points.size() >= 2) {
      const auto by_ratio = [](const auto& p, const auto& q) { return p.second < q.second; };
      const double first = s.points.front().second;
      const double last_max = std::max_element(s.points.begin(), s.points.end(), by_ratio)->second;
      f9.ours.push_back(
          fmt::format("{}: ratio {} at the shortest L/h ({}; the paper finds below 1 at L/h = 0.1), "
                      "highest {} ({}; the paper finds up to about 1.22).",
                      s.title, show(first), first < 1 ? "agrees" : "differs", show(last_max),
                      last_max <= 1.3 ? "comparable" : "higher than the paper"));
    }
    f9.series.push_back(std::move(s));
  }
  return f9;
}

Figure fig10_reduction_factor(const Cases& cases) {
  Figure f10{"fig10_reduction_factor", "Deflector reduction factor k against the relative effective height",
             "R_c / h (effective height / approach flow depth)",
             "k = v_{peak} / v_{peak} without deflector, same R_c (-)"};
  f10.extra =
      "set arrow from first 1.3, graph 0 to first 1.3, graph 1 nohead dt 2 lc rgb 'gray'\n"
      "set label 'R_c/h = 1.3' at first 1.3, graph 0.95 offset 0.5,0\n"
      "set arrow from graph 0, first 1 to graph 1, first 1 nohead dt 3 lc rgb 'gray'";
  f10.style = "points pt 7 ps 1.5";
  f10.paper =
      "k is about 0.9 to 1.1 whatever the angle and the length (Fig. 10); R_c/h = 1.3 is the paper's "
      "reference line.";
  std::map<double, Series> s10;
  int k_in = 0, k_all = 0;
  for (const CaseData& c : cases.list) {
    if (!c.completed || !c.deflector()) continue;
    const CaseData* rc = cases.control(c, "same_effective_height");
    if (!rc) continue;
    const double h = c.val("flow_depth_at_U_m"), v = c.val("peak_overflow_velocity_m_s");
    const double a = alpha_key(c);
    const double k = v / rc->val("peak_overflow_velocity_m_s");
    s10.try_emplace(a, alpha_label(a));
    add_finite(s10[a], c.geo("Rc_m") / h, k);
    ++k_all;
    if (k >= 0.9 && k <= 1.1) ++k_in;
    f10.ours.push_back(
        fmt::format("{}: R_c/h = {}, k = {} ({}).", c.name, show(c.geo("Rc_m") / h), show(k),
                    k >= 0.9 && k <= 1.1 ? "inside 0.9-1.1: agrees" : "outside 0.9-1.1: differs"));
  }
  for (auto& [a, s] : s10) {
    std::sort(s.points.begin(), s.points.end());
    f10.series.push_back(std::move(s));
  }
  if (k_all) f10.ours.push_back(fmt::format("{} of {} cases give k within 0.9-1.1.", k_in, k_all));
  return f10;
}

// ---- Fig. 8: deadzone surfaces ------------------------------------------------------------------

// A flume case's deadzone_<time>.csv files, in the order of their names.
std::vector<fs::path> deadzone_files(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind("deadzone_", 0) == 0 && e.path().extension() == ".csv")
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

// The structure over the deadzone of a deflector case, as the side view's (x, z) / D polyline
// tip -> barrier top -> barrier foot: the roof a static surface under the deflector stays below.
// Derived from the case's case.toml by the flume's own geometry, so that an inclined plate and a
// leaning (vertical) barrier are where the run had them; empty without a case.toml.
struct DeadzoneRoof {
  std::vector<double> x, z;
  double over(double xq) const { return interpolate(x, z, xq); }
};

std::optional<DeadzoneRoof> deadzone_roof(const CaseData& c) {
  const fs::path p = c.dir / "case.toml";
  const auto text = read_if_present(p);
  if (!text || !c.deflector()) return std::nullopt;
  const config::RunConfig cfg = config::load_config_string(*text, p.string());
  if (!cfg.flume) return std::nullopt;
  const FlumeGeometry g = derive_flume_geometry(*cfg.flume);
  const double D = cfg.flume->gate_to_barrier;
  return DeadzoneRoof{{g.tip.x / D, g.top.x / D, g.foot.x / D}, {g.tip.z / D, g.top.z / D, g.foot.z / D}};
}

// A static surface counts as bounded by the deflector when no point under the structure is more
// than this above it (D = gate-to-barrier distance): one or two particle diameters at the
// resolutions the studies use (8 and 16 mm on D = 0.8 m).
constexpr double kRoofTolerance = 0.02;

// One deadzone surface of a case (file p) and, with a deflector, whether the structure over it
// (the deflector plate, then the barrier face) bounds it at every x under the plate.
void add_deadzone(Figure& f, const CaseData& c, const fs::path& p, const std::optional<DeadzoneRoof>& roof) {
  const CaseTable t = parse_case_table(io::read_file(p), p.string());
  const std::string when = p.stem().string().substr(9);
  Series s{fmt::format("{} t = {} s ({})", c.name, when,
                       c.deflector() ? alpha_label(c.geo("alpha_deg")) : "no deflector")};
  const auto xs = t.column("x_from_gate_over_gate_to_barrier"), zs = t.column("z_over_gate_to_barrier");
  double z_under = kNaN, excess = kNaN;  // the highest point under the plate, and its height over the roof
  for (std::size_t i = 0; i < xs.size(); ++i) {
    // (finite points only: the sort below needs an order, which NaN breaks)
    if (!std::isfinite(xs[i]) || !std::isfinite(zs[i])) continue;
    s.points.emplace_back(xs[i], zs[i]);
    if (!roof || xs[i] < roof->x.front()) continue;
    const double e = zs[i] - roof->over(std::min(xs[i], roof->x.back()));
    z_under = std::isfinite(z_under) ? std::max(z_under, zs[i]) : zs[i];
    excess = std::isfinite(excess) ? std::max(excess, e) : e;
  }
  std::sort(s.points.begin(), s.points.end());
  if (roof)
    f.ours.push_back(fmt::format(
        "{} at t = {} s: under the deflector the static surface reaches {} D (tip at {} D), its highest "
        "point {} D over the plate or barrier above it ({}); it extends {} D upstream of the barrier.",
        c.name, when, show(z_under), show(roof->z.front()), show(excess),
        !std::isfinite(excess)     ? "no static surface under the plate"
        : excess <= kRoofTolerance ? "bounded by the deflector: agrees"
                                   : "above the deflector: differs",
        xs.empty() ? "0" : show(1.0 - *std::min_element(xs.begin(), xs.end()))));
  if (!s.points.empty()) f.series.push_back(std::move(s));
}

Figure fig8_deadzones(const Cases& cases) {
  Figure f{"fig8_deadzones", "Deadzone free surfaces behind the barrier",
           "x from the gate / gate-to-barrier distance (-)", "z / gate-to-barrier distance (-)"};
  f.paper =
      "The deadzone boundaries are bounded by the deflector tip, and nearly identical for 30 to 60 deg at "
      "the same R_c (Fig. 8, t = 0.56 s and 1.7 s).";
  for (const CaseData& c : cases.list) {
    if (!c.completed || !c.flume()) continue;
    const std::optional<DeadzoneRoof> roof = deadzone_roof(c);
    for (const fs::path& p : deadzone_files(c.dir)) add_deadzone(f, c, p, roof);
    if (roof)
      f.series.emplace_back(fmt::format("{} deflector and barrier", c.name), [&] {
        std::vector<std::pair<double, double>> line;
        for (std::size_t i = 0; i < roof->x.size(); ++i) line.emplace_back(roof->x[i], roof->z[i]);
        return line;
      }());
  }
  f.style = "linespoints";
  return f;
}

// ---- Fig. 5: chute velocity profiles ------------------------------------------------------------

// Distance between neighbouring profiles: mean |difference| of v/vmax at the same heights.
double mean_profile_difference(const Series& s_a, const Series& s_b) {
  const auto& a = s_a.points;
  const auto& b = s_b.points;
  std::vector<double> av, az, diffs;
  for (auto& [v, zz] : a) {
    av.push_back(v);
    az.push_back(zz);
  }
  for (auto& [v, zz] : b) {
    const double va = interpolate(az, av, zz);
    if (std::isfinite(va)) diffs.push_back(std::abs(va - v));
  }
  double mean = 0;
  for (double x : diffs) mean += x;
  return diffs.empty() ? kNaN : mean / static_cast<double>(diffs.size());
}

Figure fig5_velocity_profiles(const Cases& cases) {
  Figure f{"fig5_velocity_profiles", "Convergence: normalised velocity profiles of the periodic chute",
           "v_x / max v_x (-)", "height above the base / bed depth (-)"};
  f.paper = "The normalised profiles converge as the particle diameter falls, near delta = 8 mm (Fig. 4/5).";
  std::vector<std::pair<double, Series>> profiles;  // (largest diameter, profile)
  for (const CaseData& c : cases.list) {
    if (!c.completed || c.flume()) continue;
    // final_state.csv is a particle file (io/particle_csv): read and checked as one.
    const fs::path file = c.dir / "final_state.csv";
    const auto text = read_if_present(file);
    if (!text) continue;
    double d = 0;
    Series s{"", chute_velocity_profile(io::parse_particles_csv(*text, file.string()), d)};
    s.title = fmt::format("{} (delta = {} mm)", c.name, show(1000 * d));
    if (!s.points.empty()) profiles.emplace_back(d, std::move(s));
  }
  std::sort(profiles.begin(), profiles.end(), [](auto& a, auto& b) { return a.first > b.first; });
  for (std::size_t i = 0; i < profiles.size(); ++i) {
    if (i > 0) {
      const double mean = mean_profile_difference(profiles[i - 1].second, profiles[i].second);
      f.ours.push_back(fmt::format("delta {} mm -> {} mm: mean difference of the normalised profiles {}.",
                                   show(1000 * profiles[i - 1].first), show(1000 * profiles[i].first),
                                   show(mean)));
    }
    f.series.push_back(profiles[i].second);
  }
  return f;
}

// ---- cases.csv ----------------------------------------------------------------------------------

void write_cases_csv(const fs::path& file, const Cases& cases) {
  const std::vector<std::string>& keys = kSummaryKeys;
  const std::vector<std::string> gkeys(kGeometryKeys.begin(), kGeometryKeys.begin() + kCasesCsvGeometryKeys);
  std::string csv = "case,role,control_of,status";
  for (const auto& k : gkeys) csv += "," + k;
  for (const auto& k : keys) csv += "," + k;
  csv += "\n";
  for (const CaseData& c : cases.list) {
    // (role, control_of and status come from the files as they are: quoted, whatever they hold)
    csv += fmt::format("{},{},{},{}", c.name, csv_text(c.role), csv_text(c.control_of),
                       csv_text(c.summary.is_object() ? c.summary.value("status", "?") : "missing"));
    auto cell = [&csv](double v) {
      csv += ',';
      if (std::isfinite(v)) csv += fmt::format("{:.9g}", v);
    };
    for (const auto& k : gkeys) cell(c.geo(k));
    for (const auto& k : keys) cell(c.val(k));
    csv += "\n";
  }
  io::write_file_atomic(file, csv);
}

// ---- figures, then the report -------------------------------------------------------------------

// The report as it is written: report.md, and the body of report.html.
struct Pages {
  std::string md, html_body;
};

// Draws a figure that has data (noting in `res` what was drawn and what not, and why) and adds it
// to the pages with the paper's finding and this study's.
void add_figure(Pages& pages, ReportResult& res, const Figure& f) {
  std::string& md = pages.md;
  std::string& html_body = pages.html_body;
  md += "## " + f.title + "\n\n";
  html_body += "<h2>" + f.title + "</h2>\n";
  bool drawn = false;
  std::size_t points = 0;
  for (const auto& s : f.series)
    for (const auto& [x, y] : s.points) points += std::isfinite(x) && std::isfinite(y) ? 1 : 0;
  if (points == 0) {
    const std::string why = f.name + ": no data (the cases it needs are missing or unfinished)";
    res.not_drawn.push_back(why);
    md += "**Not drawn**: no case provides its data.\n\n";
    html_body += "<p><b>Not drawn</b>: no case provides its data.</p>\n";
  } else {
    drawn = draw(res.dir, f);
    if (drawn)
      res.figures.push_back(f.name);
    else
      res.not_drawn.push_back(f.name +
                              (io::gnuplot_available() ? ": gnuplot failed" : ": gnuplot not found"));
  }
  if (drawn) {
    md += fmt::format("![{}]({}.png)\n\n", f.title, f.name);
    const std::string svg = io::read_file(res.dir / (f.name + ".svg"));
    const std::size_t svg_at = svg.find("<svg");
    html_body += "<div class=\"fig\">" + svg.substr(svg_at == std::string::npos ? 0 : svg_at) +
                 "</div>\n";  // without the XML prolog
  }
  md += "**Paper**: " + f.paper + "\n\n**This study**:\n\n";
  html_body += "<p><b>Paper</b>: " + f.paper + "</p>\n<p><b>This study</b>:</p>\n<ul>\n";
  if (f.ours.empty()) {
    md += "- nothing to compare (no case with the data this figure needs)\n";
    html_body += "<li>nothing to compare (no case with the data this figure needs)</li>\n";
  }
  for (const auto& o : f.ours) {
    md += "- " + o + "\n";
    html_body += "<li>" + io::xml_escape(o) + "</li>\n";
  }
  md += "\n";
  html_body += "</ul>\n";
}

// One table in both pages: a Markdown table and an HTML one, every cell escaped in the HTML.
void add_table(Pages& pages, const std::string& title, const std::string& intro,
               const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
               const std::string& outro) {
  pages.md += "## " + title + "\n\n" + intro + "\n\n|";
  pages.html_body +=
      "<h2>" + io::xml_escape(title) + "</h2>\n<p>" + io::xml_escape(intro) + "</p>\n<table><tr>";
  for (const auto& h : header) {
    pages.md += " " + h + " |";
    pages.html_body += "<th>" + io::xml_escape(h) + "</th>";
  }
  pages.md += "\n|";
  for (std::size_t i = 0; i < header.size(); ++i) pages.md += "---|";
  pages.md += "\n";
  pages.html_body += "</tr>\n";
  for (const auto& row : rows) {
    pages.md += "|";
    pages.html_body += "<tr>";
    for (const auto& cell : row) {
      pages.md += " " + cell + " |";
      pages.html_body += "<td>" + io::xml_escape(cell) + "</td>";
    }
    pages.md += "\n";
    pages.html_body += "</tr>\n";
  }
  pages.md += "\n" + outro + "\n\n";
  pages.html_body += "</table>\n<p>" + io::xml_escape(outro) + "</p>\n";
}

std::string window_label(const Window& w) { return fmt::format("{:g}-{:g} s", w.from, w.to); }

// mean ± sample standard deviation [min - max] of the finite values, and how many there are.
struct Spread {
  double mean = kNaN, sd = kNaN, lo = kNaN, hi = kNaN;
  std::size_t n = 0;
  explicit Spread(const std::vector<double>& v) {
    double sum = 0;
    for (const double x : v) {
      if (!std::isfinite(x)) continue;
      ++n;
      sum += x;
      lo = std::isfinite(lo) ? std::min(lo, x) : x;
      hi = std::isfinite(hi) ? std::max(hi, x) : x;
    }
    if (n == 0) return;
    mean = sum / static_cast<double>(n);
    double ss = 0;
    for (const double x : v)
      if (std::isfinite(x)) ss += (x - mean) * (x - mean);
    sd = n > 1 ? std::sqrt(ss / static_cast<double>(n - 1)) : kNaN;
  }
  std::string text() const {
    return fmt::format("{} ± {} [{} - {}]", show(mean), show(sd, 2), show(lo), show(hi));
  }
  /// Whether [lo, hi] meets the paper's range [a, b].
  bool meets(double a, double b) const { return n > 0 && lo <= b && hi >= a; }
};

// With replicates: each ratio as mean and spread over the realisations of a case, against the
// paper's range (k 0.9-1.1; E/E_c about 1.15, read as 1.05-1.3 as Fig. 6's check does).
void add_replicate_spread(Pages& pages, const std::vector<CaseRatios>& all) {
  std::map<std::string, std::vector<const CaseRatios*>> groups;
  for (const CaseRatios& x : all)
    if (x.c->replicate > 0) groups[x.c->replicate_of].push_back(&x);
  std::vector<std::vector<std::string>> rows;
  for (const auto& group : groups) {
    const std::string& name = group.first;
    const std::vector<const CaseRatios*>& reps = group.second;  // (clang: no capture of a binding)
    const auto spread = [&reps](auto get) {
      std::vector<double> v;
      for (const CaseRatios* x : reps) v.push_back(get(x->r));
      return Spread(v);
    };
    const Spread k = spread([](const DesignRatios& d) { return d.k_peak_mean; });
    const Spread kmax = spread([](const DesignRatios& d) { return d.k_peak_max; });
    const Spread kwin =
        spread([](const DesignRatios& d) { return d.k_window.size() > 1 ? d.k_window[1].ratio : kNaN; });
    const Spread e = spread([](const DesignRatios& d) { return d.energy_peak; });
    const Spread ewin = spread([](const DesignRatios& d) { return d.energy_window_peak; });
    rows.push_back({name, fmt::format("{}", reps.size()), k.text(), kmax.text(), kwin.text(),
                    k.meets(0.9, 1.1) ? "yes" : "no", e.text(), ewin.text(),
                    e.meets(1.05, 1.3) ? "yes" : "no"});
  }
  if (rows.empty()) return;
  add_table(
      pages, "Replicates: each ratio over independent realisations",
      "Each case was run from independent fills (seeds), each with its own same-R_c control. A ratio is "
      "given as mean ± standard deviation [lowest - highest] over the replicates; \"meets\" says whether "
      "that range meets the paper's (k: 0.9-1.1; E/E_c: about 1.15, taken as 1.05-1.3).",
      {"case", "replicates", "k: peak mean", "k: peak max", "k: mean 0-0.25 s", "k meets 0.9-1.1",
       "E/E_c: peak sample", "E/E_c: peak 0.05 s window", "E/E_c meets 1.05-1.3"},
      rows, "Each replicate's ratios: `ratios.csv`.");
}

// The overflow-velocity ratio k and E/E_c of each deflector case against its same-R_c control,
// every way design_ratios takes them; also written whole to ratios.csv.
void add_design_ratios(Pages& pages, const fs::path& dir, const std::vector<CaseRatios>& all) {
  std::vector<std::string> header{"case", "control", "k: peak mean", "k: peak max"};
  for (const Window& w : k_windows()) header.push_back("k: mean " + window_label(w));
  header.insert(header.end(), {"E/E_c: peak sample", "E/E_c: peak 0.05 s window"});
  std::vector<std::vector<std::string>> rows;
  std::string csv = "case,control,quantity,window_from_s,window_to_s,ratio\n";
  const auto put = [&csv](const std::string& a, const std::string& b, const char* q, double from, double to,
                          double v) {
    csv += fmt::format("{},{},{},{},{},{}\n", a, b, q, std::isfinite(from) ? fmt::format("{:g}", from) : "",
                       std::isfinite(to) ? fmt::format("{:g}", to) : "",
                       std::isfinite(v) ? fmt::format("{:.6g}", v) : "");
  };
  for (const auto& [cp, ctl, d] : all) {
    const CaseData& c = *cp;
    std::vector<std::string> row{c.name, ctl->name, show(d.k_peak_mean), show(d.k_peak_max)};
    put(c.name, ctl->name, "k_peak_mean_speed_D", kNaN, kNaN, d.k_peak_mean);
    put(c.name, ctl->name, "k_peak_max_speed_D", kNaN, kNaN, d.k_peak_max);
    for (const WindowRatio& k : d.k_window) {
      row.push_back(show(k.ratio));
      put(c.name, ctl->name, "k_window_mean_speed_D", k.window.from, k.window.to, k.ratio);
    }
    row.insert(row.end(), {show(d.energy_peak), show(d.energy_window_peak)});
    put(c.name, ctl->name, "energy_ratio_peak_sample", kSettleAfterImpact, kNaN, d.energy_peak);
    for (const WindowRatio& e : d.energy_window)
      put(c.name, ctl->name, "energy_ratio_window", e.window.from, e.window.to, e.ratio);
    rows.push_back(std::move(row));
  }
  io::write_file_atomic(dir / "ratios.csv", csv);
  if (rows.empty()) return;
  add_table(
      pages, "Design ratios, taken several ways",
      "k is the overflow speed of the case over that of its control with the same R_c: from the peaks of "
      "the mean and of the maximum speed in region D (one particle), and from the mean speed in D over "
      "windows after each run's own impact. E/E_c (translational kinetic energy in U) is taken sample by "
      "sample and as the ratio of 0.05 s window means after the case's impact; its peak is sought from "
      "0.1 s after impact. The paper gives k from peaks and E/E_c sample by sample.",
      header, rows, "Every window: `ratios.csv`.");
}

// The flow just before impact as each definition sees it: at region U (the largest depth while
// the head passes it) and at each station (the sample before impact, and its peak until then).
void add_approach_flow(Pages& pages, const Cases& cases) {
  // Cases that share a settled hopper are the same flow until impact: one block of rows names
  // them all, in the order of the study.
  std::vector<std::pair<std::string, std::vector<std::vector<std::string>>>> blocks;
  for (const CaseData& c : cases.list) {
    if (!c.completed || !c.flume() || c.role != "case") continue;
    std::vector<std::vector<std::string>> rows{{"region U (u: the front's speed at plane U)", "",
                                                show(1000 * c.val("flow_depth_at_U_m")),
                                                show(c.val("front_velocity_at_impact_m_s")), ""}};
    if (const auto st = c.summary.find("stations"); st != c.summary.end() && st->is_array())
      for (const json& s : *st) {
        const auto num = [&s](const char* k) { return number_or_nan(s, k); };
        rows.push_back(
            {fmt::format("{} m upstream", show(num("distance_upstream_m"))),
             show(1000 * num("depth_before_impact_m")), show(1000 * num("peak_depth_before_impact_m")),
             show(num("velocity_before_impact_m_s")), show(num("peak_velocity_before_impact_m_s"))});
      }
    const auto same =
        std::find_if(blocks.begin(), blocks.end(), [&](const auto& b) { return b.second == rows; });
    if (same != blocks.end())
      same->first += ", " + c.name;
    else
      blocks.emplace_back(c.name, std::move(rows));
  }
  if (blocks.empty()) return;
  std::vector<std::vector<std::string>> table;
  for (auto& [names, rows] : blocks)
    for (auto& r : rows) {
      r.insert(r.begin(), names);
      table.push_back(std::move(r));
    }
  add_table(pages, "The flow approaching the barrier",
            "The paper quotes h = 81 mm and a front speed of 2.6 m/s just before impact. Region U sees the "
            "head only: its depth is the largest while the front passes it, its speed the front's. A station "
            "gives the flow depth and the depth-averaged velocity in a slab as long as region U, in the "
            "sample before impact and at their peak from the gate's removal until impact. Cases whose "
            "numbers are the same to the digits shown share one block.",
            {"case", "where", "h before impact (mm)", "peak h (mm)", "u before impact (m/s)", "peak u (m/s)"},
            table, "Station time series: each case's `stations.csv`.");
}

// The table of the flume cases (Froude, Savage, h, front velocity per case).
void add_case_table(Pages& pages, const Cases& cases) {
  std::vector<std::vector<std::string>> rows;
  for (const CaseData& c : cases.list) {
    if (!c.flume()) continue;
    rows.push_back({c.name, c.role, show(c.geo("alpha_deg")), show(1000 * c.geo("Rc_m")),
                    show(1000 * c.val("flow_depth_at_U_m")), show(c.val("front_velocity_at_impact_m_s")),
                    show(c.val("froude_number")), show(c.val("savage_number")),
                    show(c.val("peak_overflow_velocity_m_s"))});
  }
  add_table(pages, "Cases", "Every flume case of the study.",
            {"case", "role", "alpha (deg)", "R_c (mm)", "h (mm)", "front v (m/s)", "Fr", "N_Sav",
             "peak overflow v (m/s)"},
            rows, "All quantities per case: `cases.csv`.");
}

// report.md and report.html: the missing cases, every figure, then the table of cases.
void write_pages(ReportResult& res, const fs::path& study_dir, const std::string& study_name,
                 const Cases& cases, const std::vector<CaseRatios>& ratios,
                 const std::vector<Figure>& figures) {
  Pages pages;
  // The folder by its name only: a report is read where it was copied to, not where it ran.
  fs::path folder = fs::absolute(study_dir).lexically_normal();
  if (folder.filename().empty()) folder = folder.parent_path();
  pages.md = fmt::format(
      "# Study report: {}\n\nFrom the study folder `{}` ({} cases; {} without results). Every number "
      "below is computed from the cases' own outputs; the paper's findings are those of "
      "Ng et al. (2017) as docs/ng2017.md of talus sums them up.\n\n",
      study_name, folder.filename().string(), cases.list.size(), res.missing.size());
  if (!res.missing.empty()) {
    pages.md += "## Missing cases\n\n";
    for (const auto& m : res.missing) pages.md += "- " + m + "\n";
    pages.md += "\n";
  }
  for (const Figure& f : figures) add_figure(pages, res, f);
  add_design_ratios(pages, res.dir, ratios);
  add_replicate_spread(pages, ratios);
  add_approach_flow(pages, cases);
  add_case_table(pages, cases);
  io::write_file_atomic(res.dir / "report.md", pages.md);
  io::write_file_atomic(
      res.dir / "report.html",
      fmt::format(
          "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>talus study report: {}</title>\n"
          "<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto}}"
          "table{{border-collapse:collapse}}td,th{{border:1px solid #aaa;padding:2px 6px}}"
          ".fig svg{{max-width:100%;height:auto}}</style></head>\n<body>\n<h1>Study report: {}</h1>\n"
          "<p>{} cases; {} without results.</p>\n{}</body></html>\n",
          io::xml_escape(study_name), io::xml_escape(study_name), cases.list.size(), res.missing.size(),
          pages.html_body));
}

}  // namespace

ReportResult write_report(const fs::path& study_dir) {
  const StudyPlan plan = read_plan(study_dir);
  ReportResult res;
  res.dir = study_dir / "report";
  fs::create_directories(res.dir);
  const Cases cases = read_cases(study_dir, plan, res.missing);
  // Every deflector case against its same-R_c control, once: Fig. 6 and the ratio tables read it.
  const std::vector<CaseRatios> ratios = case_ratios(cases);
  // (in this order: a damaged file of a case is refused by the first reader that needs it)
  std::vector<Figure> figures;
  figures.push_back(fig6_energy_ratio(ratios));
  figures.push_back(fig9_overflow_velocity_ratio(cases));
  figures.push_back(fig10_reduction_factor(cases));
  figures.push_back(fig8_deadzones(cases));
  figures.push_back(fig5_velocity_profiles(cases));
  write_cases_csv(res.dir / "cases.csv", cases);
  write_pages(res, study_dir, plan.name, cases, ratios, figures);
  return res;
}

}  // namespace talus::study
