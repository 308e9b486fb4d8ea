#include "study/study.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <fmt/format.h>

#include "core/error.hpp"
#include "io/config_toml_util.hpp"
#include "scenario/flume_geometry.hpp"

namespace talus::study {

namespace fs = std::filesystem;
using config::detail::Reader;

namespace {

// "key=value" with the value written back as TOML (strings quoted), so that apply_override reads
// exactly the value the study file holds.
std::string override_text(std::string_view key, const toml::node& value) {
  return fmt::format("{}={}", key, config::detail::show(value));
}

std::vector<std::string> overrides_of(const toml::table& t) {
  std::vector<std::string> out;
  for (const auto& [k, v] : t) out.push_back(override_text(k.str(), v));
  return out;
}

// The last dotted segment of a key: the readable part of a grid case's name.
std::string_view short_key(std::string_view key) {
  const auto dot = key.rfind('.');
  return dot == std::string_view::npos ? key : key.substr(dot + 1);
}

// A case's own base config: relative to the study file's folder unless absolute.
fs::path relative_to(const fs::path& dir, const std::string& file) {
  return fs::path(file).is_absolute() ? fs::path(file) : dir / file;
}

toml::table parse_study_file(const std::string& path) {
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}:{}: TOML syntax error: {}", path, e.source().begin.line,
                                  e.source().begin.column, e.description()));
  }
}

// [study] controls = [...]: which derived controls to add (the kinds add_controls knows).
void read_control_kinds(const Reader& st, Study& s) {
  const auto* kinds = st.get("controls");
  if (!kinds) return;
  const toml::array* arr = kinds->as_array();
  if (!arr) st.fail("controls", "an array of control kinds: \"same_effective_height\", \"highest_point\"");
  for (const auto& k : *arr) {
    const auto* str = k.as_string();
    if (!str || (str->get() != "same_effective_height" && str->get() != "highest_point"))
      st.fail("controls", "an array of control kinds: \"same_effective_height\", \"highest_point\"");
    s.control_kinds.push_back(str->get());
  }
}

// The [study] table: the name, the base case, the common overrides, the controls and the jobs.
void read_study_table(const Reader& top, const std::string& path, const fs::path& dir, Study& s) {
  Reader st(top.table("study"), "[study]");
  if (!top.table("study")) top.missing("study", "a [study] table with at least base = \"<case config>\"");
  st.check_keys({"name", "base", "set", "controls", "share_settled_state", "jobs", "replicates"});
  s.name = st.string("name").value_or(fs::path(path).stem().string());
  const auto base = st.string("base");
  if (!base) st.missing("base", "the path of the base case's config file, relative to the study file");
  s.base = relative_to(dir, *base);
  if (const toml::table* set = st.table("set")) s.common = overrides_of(*set);
  read_control_kinds(st, s);
  s.share_settled_state = st.boolean("share_settled_state").value_or(true);
  s.jobs = static_cast<int>(st.integer("jobs").value_or(1));
  if (s.jobs < 1) st.fail("jobs", "an integer >= 1");
  const auto replicates = st.integer("replicates").value_or(1);
  if (replicates < 1 || replicates > 1000) st.fail("replicates", "an integer from 1 to 1000");
  s.replicates = static_cast<int>(replicates);
}

// The [[case]] entries, one case each, in the order written.
void read_listed_cases(const toml::array& cases, const fs::path& dir, Study& s) {
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const toml::table* t = cases[i].as_table();
    Reader c(t, fmt::format("[[case]] #{}", i + 1));
    c.check_keys({"name", "set", "base", "common"});
    Case one;
    one.common = c.boolean("common").value_or(true);
    const auto name = c.string("name");
    if (!name) c.missing("name", "a case name (also its output folder)");
    one.name = *name;
    if (const toml::table* set = c.table("set")) one.overrides = overrides_of(*set);
    if (const auto b = c.string("base")) one.base = relative_to(dir, *b);
    s.cases.push_back(std::move(one));
  }
}

using GridAxes = std::vector<std::pair<std::string, const toml::array*>>;

// The [grid]'s keys with their values, in the order written in the file (toml++ keeps a table's
// keys sorted).
GridAxes grid_axes(const toml::table& grid) {
  GridAxes axes;
  for (const auto& [k, v] : grid) {
    const toml::array* values = v.as_array();
    if (!values || values->empty())
      throw ConfigError(fmt::format("[grid] {} = {} (expected a non-empty array of values)", k.str(),
                                    config::detail::show(v)));
    axes.emplace_back(std::string(k.str()), values);
  }
  if (axes.empty()) throw ConfigError("[grid] is empty (expected at least one key = [values])");
  std::stable_sort(axes.begin(), axes.end(), [](const auto& a, const auto& b) {
    return a.second->source().begin < b.second->source().begin;
  });
  return axes;
}

// The [grid]'s cases: the Cartesian product of its axes, the first key varying slowest.
void read_grid_cases(const toml::table& grid, Study& s) {
  const GridAxes axes = grid_axes(grid);
  std::vector<std::size_t> at(axes.size(), 0);
  for (;;) {
    Case one;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      const toml::node& value = *axes[a].second->get(at[a]);
      one.overrides.push_back(override_text(axes[a].first, value));
      one.name += fmt::format("{}{}={}", a ? "," : "", short_key(axes[a].first), config::detail::show(value));
    }
    one.name = folder_name(one.name);
    s.cases.push_back(std::move(one));
    std::size_t a = axes.size();
    while (a > 0 && ++at[a - 1] == axes[a - 1].second->size()) at[--a] = 0;
    if (a == 0) break;
  }
}

// Every case names a folder of its own, and no two cases run the same configuration.
void check_cases_differ(const std::vector<Case>& cases) {
  std::map<std::string, std::size_t> names;
  std::map<std::vector<std::string>, std::string> sets;
  for (const Case& c : cases) {
    if (folder_name(c.name) != c.name)
      throw ConfigError(fmt::format(
          "[[case]] name = \"{}\" (expected letters, digits and -_.=, only: it names a folder)", c.name));
    if (!names.emplace(c.name, 0).second)
      throw ConfigError(fmt::format("two cases are named \"{}\" (expected unique case names)", c.name));
    auto key = c.overrides;
    std::sort(key.begin(), key.end());
    key.push_back(c.base.string());
    if (const auto [it, fresh] = sets.emplace(key, c.name); !fresh)
      throw ConfigError(fmt::format(
          "cases \"{}\" and \"{}\" set the same keys to the same values (expected each case to differ)",
          it->second, c.name));
  }
}

// replicates = N > 1: case i becomes N cases, the k-th with the seed + k - 1 (k = 1 keeps it).
void expand_replicates(Study& s, std::vector<config::RunConfig>& configs) {
  if (s.replicates <= 1) return;
  std::vector<Case> cases;
  std::vector<config::RunConfig> out;
  for (std::size_t i = 0; i < s.cases.size(); ++i) {
    for (int k = 1; k <= s.replicates; ++k) {
      Case c = s.cases[i];
      c.replicate_of = c.name;
      c.replicate = k;
      c.name = fmt::format("{}_r{}", c.name, k);
      config::RunConfig cfg = configs[i];
      cfg.simulation.seed += static_cast<std::uint64_t>(k - 1);
      c.overrides.push_back(fmt::format("simulation.seed={}", cfg.simulation.seed));
      cases.push_back(std::move(c));
      out.push_back(std::move(cfg));
    }
  }
  check_cases_differ(cases);
  s.cases = std::move(cases);
  configs = std::move(out);
}

}  // namespace

std::string folder_name(std::string_view name) {
  std::string out;
  for (const char c : name) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '-' || c == '_' || c == '.' || c == '=' || c == ',';
    out += keep ? c : '_';
  }
  if (out.empty() || out == "." || out == "..") out = "_" + out;
  return out;
}

Study load_study(const std::string& path) {
  const toml::table root = parse_study_file(path);
  Reader top(&root, fmt::format("{}:", path));
  top.check_keys({"study", "case", "grid"});
  Study s;
  s.source = path;
  const fs::path dir = fs::path(path).parent_path();
  read_study_table(top, path, dir, s);
  if (const toml::array* cases = top.table_array("case")) read_listed_cases(*cases, dir, s);
  if (const toml::table* grid = top.table("grid")) read_grid_cases(*grid, s);
  if (s.cases.empty())
    throw ConfigError(fmt::format("{}: no cases (expected [[case]] entries or a [grid])", path));
  check_cases_differ(s.cases);
  return s;
}

std::vector<std::string> case_overrides(const Study& s, const Case& c) {
  std::vector<std::string> all = c.common ? s.common : std::vector<std::string>{};
  all.insert(all.end(), c.overrides.begin(), c.overrides.end());
  return all;
}

std::vector<config::RunConfig> resolve_cases(Study& s) {
  std::vector<config::RunConfig> out;
  for (const Case& c : s.cases) {
    if (c.derived) {
      out.push_back(*c.derived);
      continue;
    }
    try {
      out.push_back(
          config::load_config_file((c.base.empty() ? s.base : c.base).string(), case_overrides(s, c)));
    } catch (const ConfigError& e) {
      std::string_view why = e.what();
      if (why.starts_with("config error: ")) why.remove_prefix(14);
      throw ConfigError(fmt::format("case \"{}\": {}", c.name, why));
    }
  }
  expand_replicates(s, out);
  if (!s.control_kinds.empty()) add_controls(s, out);
  return out;
}

void add_controls(Study& s, std::vector<config::RunConfig>& configs) {
  // A plain barrier of the given height, everything else as in `cfg`.
  auto plain = [](const config::RunConfig& cfg, Real height) {
    config::RunConfig c = cfg;
    config::Flume& f = *c.flume;
    f.deflector_angle_deg.reset();
    f.deflector_length.reset();
    f.deflector_horizontal_length.reset();
    f.effective_height.reset();
    f.barrier_orientation = config::BarrierOrientation::vertical;
    f.barrier_height = std::round(height * 1e4) / 1e4;  // 0.1 mm
    return c;
  };
  std::map<std::string, std::size_t> by_toml;  // a configuration -> the case that runs it
  for (std::size_t i = 0; i < s.cases.size(); ++i) by_toml.emplace(config::to_toml(configs[i]), i);
  const std::size_t n_given = s.cases.size();
  for (std::size_t i = 0; i < n_given; ++i) {
    const config::RunConfig cfg = configs[i];  // a copy: controls are appended to `configs` below
    if (!cfg.flume) continue;
    const FlumeGeometry g = derive_flume_geometry(*cfg.flume);
    if (!g.has_deflector) continue;
    for (const std::string& kind : s.control_kinds) {
      const Real height = kind == "same_effective_height" ? g.Rc : g.highest;
      config::RunConfig c = plain(cfg, height);
      const std::string toml = config::to_toml(c);
      auto it = by_toml.find(toml);
      if (it == by_toml.end()) {
        Case ctl;
        const std::string stem = fmt::format("control_B{:.1f}mm", 1000 * c.flume->barrier_height);
        const int rep = s.cases[i].replicate;
        const std::string suffix = rep ? fmt::format("_r{}", rep) : "";
        ctl.name = folder_name(stem + suffix);
        for (std::size_t k = 2;
             std::any_of(s.cases.begin(), s.cases.end(), [&](const Case& o) { return o.name == ctl.name; });
             ++k)
          ctl.name = folder_name(fmt::format("{}_{}{}", stem, k, suffix));
        if (rep) {
          ctl.replicate = rep;
          ctl.replicate_of = ctl.name.substr(0, ctl.name.size() - suffix.size());
        }
        ctl.role = "control";
        ctl.derived = c;
        s.cases.push_back(ctl);
        configs.push_back(std::move(c));
        it = by_toml.emplace(toml, s.cases.size() - 1).first;
      }
      Case& target = s.cases[it->second];
      if (target.role == "control" && target.control_of.find(s.cases[i].name) == std::string::npos)
        target.control_of += (target.control_of.empty() ? "" : ",") + s.cases[i].name;
      s.cases[i].controls[kind] = target.name;
    }
  }
}

}  // namespace talus::study
