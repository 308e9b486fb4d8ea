#pragma once
/// The plan of a sweep, shared by every way of running it (the local sweep, one case by its index
/// under any scheduler, a Slurm job array): the cases in order with their configurations, which
/// case settles the hopper that each starts from, and the study folder's record of them
/// (study.json, with a fingerprint of the cases so that a task never runs a case of another
/// version of the study under the same index).
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/config.hpp"
#include "study/study.hpp"
#include "study/sweep.hpp"

namespace talus::study {

struct SweepPlan {
  Study study;
  std::filesystem::path out;                         // the study folder
  std::vector<config::RunConfig> configs;            // one per case, in the study's order
  std::vector<std::optional<std::size_t>> wait_for;  // the case whose settled hopper case i reuses
  std::vector<std::string> tomls;                    // each case's case.toml
  std::string fingerprint;                           // XXH3 of the study's name, case names and case.toml

  std::size_t size() const { return configs.size(); }
  std::filesystem::path case_dir(std::size_t i) const { return out / "cases" / study.cases[i].name; }
  /// Whether case `leader` has settled its hopper (its settled_state.json exists).
  bool settled(std::size_t leader) const;
  /// study.json's text: the study, its fingerprint and every case.
  std::string plan_json() const;
};

/// Resolves every case (ConfigError before anything is written) and, when the study shares settled
/// hoppers, points every case that fills its hopper like an earlier one at that one's
/// settled_state.csv (the first of each fill signature settles, the others wait for it).
SweepPlan plan_sweep(Study study, const std::filesystem::path& out);

/// Refuses (InputError) a study folder whose study.json is that of another study (another name), and,
/// with `same_version`, one whose cases differ from the plan's (another fingerprint: its case
/// indices may name other cases). A folder without study.json is accepted.
void check_study_folder(const SweepPlan& plan, bool same_version);

/// The state of case i's folder for a run of it now: a failed case counts as pending with
/// `retry_failed`; a pending case's folder is emptied and given its case.toml (the finished
/// results of an earlier configuration are moved to DIR/superseded/ first, never deleted).
CaseState prepare_case_folder(const SweepPlan& plan, std::size_t i, bool retry_failed);

/// `talus sweep STUDY --list`: one line per case (index, name, role, the index of the case whose
/// settled hopper it starts from or "-"), tab-separated under a '#' header, for scripts.
std::string list_cases(const SweepPlan& plan);

/// A case index given on the command line: throws InputError naming the option, the value and
/// the allowed range unless 0 <= index < plan.size().
std::size_t checked_case_index(const SweepPlan& plan, long long index);

/// The study file that DIR's study.json was planned from (its absolute path as recorded): throws
/// InputError when DIR holds no study.json or names no study file.
std::filesystem::path planned_study_file(const std::filesystem::path& dir);

/// A running case's progress from its progress.json ("t = 0.120/1.400 s [fill] ETA 0:00:12"), or
/// empty.
std::string case_progress(const std::filesystem::path& dir);

/// The name of a case state as tables show it ("done", "stopped", ...).
const char* state_name(CaseState s);

}  // namespace talus::study
