#include "study/sweep_plan.hpp"

#include <map>

#include <fmt/format.h>

#include "core/binary_io.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "io/atomic_file.hpp"
#include "scenario/progress.hpp"
#include "study/case_files.hpp"

namespace talus::study {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// One settled hopper per fill signature: its first case settles, the rest wait and reuse it.
void share_settled_hoppers(SweepPlan& p) {
  if (!p.study.share_settled_state) return;
  std::map<std::string, std::size_t> leader;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.configs[i].flume || !p.configs[i].flume->settled_state.empty()) continue;
    const auto [it, first] = leader.emplace(fill_signature(p.configs[i]), i);
    if (first) continue;
    p.wait_for[i] = it->second;
    p.configs[i].flume->settled_state =
        fs::absolute(p.case_dir(it->second) / "settled_state.csv").lexically_normal().string();
  }
}

// study.json's entry for case i.
json plan_entry(const SweepPlan& p, std::size_t i) {
  const Case& c = p.study.cases[i];
  return {{"index", i},
          {"name", c.name},
          {"role", c.role},
          {"control_of", c.control_of},
          {"controls", c.controls},
          {"overrides", c.derived ? std::vector<std::string>{} : case_overrides(p.study, c)},
          {"settled_state_from", p.wait_for[i] ? p.study.cases[*p.wait_for[i]].name : std::string()},
          {"replicate_of", c.replicate_of},
          {"replicate", c.replicate}};
}

std::string summary_status(const fs::path& dir) {
  const json summary = read_json_or_null(dir / "summary.json");
  return summary.is_object() ? summary.value("status", "") : std::string();
}

// A case folder holding the completed results of another configuration (the study changed: a
// value, or which case settles the shared hopper) goes to DIR/superseded/<name>-<n>, the first n
// free, with a note saying where; the report reads only cases/.
void keep_superseded(const SweepPlan& p, std::size_t i) {
  const fs::path dir = p.case_dir(i);
  if (summary_status(dir) != "completed") return;
  fs::create_directories(p.out / "superseded");
  fs::path to;
  for (int n = 1;; ++n)
    if (to = p.out / "superseded" / fmt::format("{}-{}", p.study.cases[i].name, n); !fs::exists(to)) break;
  fs::rename(dir, to);
  log::warn("case {}: its configuration changed; the earlier finished results are kept in {}",
            p.study.cases[i].name, to.string());
}

}  // namespace

std::string case_progress(const fs::path& dir) {
  const json p = read_json_or_null(dir / "progress.json");
  if (!p.is_object() || !p.contains("time_s") || !p.contains("end_time_s")) return "";
  const double t = p["time_s"].get<double>(), end = p["end_time_s"].get<double>();
  std::string out = fmt::format("t = {:.3f}/{:.3f} s", t, end);
  if (p.contains("stage"))
    out += fmt::format(" {}", p["stage"].get<std::string>());  // "[fill]", as the run prints it
  if (p.contains("eta_s")) out += " ETA " + format_eta(p["eta_s"].get<double>());
  return out;
}

fs::path planned_study_file(const fs::path& dir) {
  const json j = read_json_or_null(dir / "study.json");
  const std::string source =
      j.is_object() ? j.value("source_absolute", j.value("source", std::string())) : "";
  if (source.empty())
    throw InputError(
        fmt::format("{} holds no planned study (expected the study.json that talus sweep writes, "
                    "naming its study file); give the study file: talus sweep STUDY --out {} --status",
                    dir.string(), dir.string()));
  return source;
}

bool SweepPlan::settled(std::size_t leader) const {
  return fs::exists(case_dir(leader) / "settled_state.json");
}

std::string SweepPlan::plan_json() const {
  json cases = json::array();
  for (std::size_t i = 0; i < size(); ++i) cases.push_back(plan_entry(*this, i));
  std::error_code ec;
  const fs::path source = fs::absolute(study.source, ec);
  const json j{{"name", study.name},
               {"source", study.source.string()},
               {"source_absolute", ec ? study.source.string() : source.lexically_normal().string()},
               {"base", study.base.string()},
               {"fingerprint", fingerprint},
               {"cases", cases}};
  return j.dump(2) + "\n";
}

SweepPlan plan_sweep(Study study, const fs::path& out) {
  SweepPlan p;
  p.study = std::move(study);
  p.out = out;
  p.configs = resolve_cases(p.study);  // refuses bad cases first
  p.wait_for.resize(p.size());
  share_settled_hoppers(p);
  std::string all = p.study.name + '\n';
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.tomls.push_back(config::to_toml(p.configs[i]));
    all += p.study.cases[i].name + '\n' + p.tomls.back() + '\n';
  }
  p.fingerprint = fmt::format("{:016x}", checksum64(all));
  return p;
}

void check_study_folder(const SweepPlan& plan, bool same_version) {
  const fs::path file = plan.out / "study.json";
  const json j = read_json_or_null(file);
  if (!j.is_object()) return;
  const std::string name = j.value("name", std::string()), source = j.value("source", std::string());
  if (name != plan.study.name)
    throw InputError(fmt::format(
        "{} holds the study '{}' (from {}), not '{}' (from {}): give another --out, or remove that folder",
        plan.out.string(), name, source, plan.study.name, plan.study.source.string()));
  const std::string print = j.value("fingerprint", std::string());
  if (same_version && print != plan.fingerprint)
    throw InputError(fmt::format(
        "{}: fingerprint = \"{}\", but {} gives \"{}\": the study file changed since the folder was planned, "
        "so a case index may now name another case; plan it again: talus sweep {} --out {} (the local sweep) "
        "or with --scheduler slurm (which resubmits what is not done), or remove {} and list the cases "
        "again (--list)",
        file.string(), print, plan.study.source.string(), plan.fingerprint, plan.study.source.string(),
        plan.out.string(), file.string()));
}

CaseState prepare_case_folder(const SweepPlan& plan, std::size_t i, bool retry_failed) {
  const fs::path dir = plan.case_dir(i);
  CaseState s = case_state(dir, plan.tomls[i]);
  if (s == CaseState::failed && retry_failed) s = CaseState::pending;
  if (s != CaseState::pending) return s;
  // A fresh start: nothing of an older, unfinished or changed run may be mistaken for this one.
  // The finished results of a changed case are work: they are moved aside, never deleted.
  keep_superseded(plan, i);
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  io::write_file_atomic(dir / "case.toml", plan.tomls[i]);
  return s;
}

std::string list_cases(const SweepPlan& plan) {
  std::string out = fmt::format(
      "# study {}: {} cases. after: the index of the case whose settled hopper this one starts from "
      "(run that one first), or -\n# index\tcase\trole\tafter\n",
      plan.study.name, plan.size());
  for (std::size_t i = 0; i < plan.size(); ++i)
    out += fmt::format("{}\t{}\t{}\t{}\n", i, plan.study.cases[i].name, plan.study.cases[i].role,
                       plan.wait_for[i] ? std::to_string(*plan.wait_for[i]) : std::string("-"));
  return out;
}

std::size_t checked_case_index(const SweepPlan& plan, long long index) {
  if (index < 0 || static_cast<std::size_t>(index) >= plan.size())
    throw InputError(
        fmt::format("--case = {}: study '{}' has {} cases (expected 0 to {}; talus sweep {} --list "
                    "lists them)",
                    index, plan.study.name, plan.size(), plan.size() - 1, plan.study.source.string()));
  return static_cast<std::size_t>(index);
}

const char* state_name(CaseState s) {
  switch (s) {
    case CaseState::pending:
      return "pending";
    case CaseState::running:
      return "running";
    case CaseState::done:
      return "done";
    case CaseState::failed:
      return "failed";
    case CaseState::stopped:
      return "stopped";
  }
  return "?";
}

}  // namespace talus::study
