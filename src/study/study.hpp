#pragma once
/// A study: a base case and a list of cases on top of it, each a set of config overrides, given
/// one by one ([[case]]) or as a grid over any config keys ([grid]); derived control cases are
/// added by the flume's rules (study/controls). Every case is validated before anything runs.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/config.hpp"

namespace talus::study {

struct Case {
  std::string name;                             // also its folder name under cases/
  std::vector<std::string> overrides;           // "dotted.key=value" (TOML value), after the study's own
  std::string role = "case";                    // "case", or the kind of control ("control_rc", ...)
  std::string control_of;                       // for a control: the cases it serves, comma separated
  std::filesystem::path base;                   // its own base config instead of the study's (optional)
  bool common = true;                           // whether [study.set] applies to it
  std::map<std::string, std::string> controls;  // kind ("same_effective_height", ...) -> control case
  std::optional<config::RunConfig> derived;     // a derived control's configuration
  std::string replicate_of;                     // with replicates: the case (or control) it realises
  int replicate = 0;                            // 1..replicates (0: the study has no replicates)
};

struct Study {
  std::string name;
  std::filesystem::path source;            // the study file
  std::filesystem::path base;              // the base case's config file
  std::vector<std::string> common;         // overrides applied to every case first
  std::vector<std::string> control_kinds;  // which derived controls to add
  bool share_settled_state = true;         // settle the hopper once for all cases (flume)
  int jobs = 1;                            // cases run at once (default of --jobs)
  int replicates = 1;                      // independent realisations of each case (fill seeds)
  std::vector<Case> cases;
};

/// Reads and checks a study file: unknown keys, an empty grid, duplicate case names or two cases
/// with the same overrides are refused (ConfigError naming the key, the value and what is
/// allowed). Control cases are not yet added (see derive_controls).
Study load_study(const std::string& path);

/// The overrides of one case: the study's common ones, then the case's.
std::vector<std::string> case_overrides(const Study& s, const Case& c);

/// Loads the configuration of every case (base + overrides): a bad key or value in any case is
/// refused before anything runs, the message naming the case. With replicates = N > 1 each case
/// becomes N cases `<name>_r1` .. `<name>_rN` whose simulation seeds are the case's seed + 0 ..
/// N - 1 (a flume's fill is random: N packings, each settled once and shared by its replicates).
/// Then adds the study's derived controls (add_controls) to s.cases, so the result has one
/// configuration per case of s.
std::vector<config::RunConfig> resolve_cases(Study& s);

/// For every flume case with a deflector, the plain vertical barriers the paper compares it with:
/// "same_effective_height" (as tall as its R_c: Figs. 6 and 10) and "highest_point" (as tall as
/// the structure's highest point: Fig. 9). A control keeps everything else of its case (same
/// packing, same outputs); heights are rounded to 0.1 mm, and cases that need the same control
/// share one (named control_B<height in mm>, with _r<k> for replicate k). Controls that a case of
/// the study already is are not added twice.
void add_controls(Study& s, std::vector<config::RunConfig>& configs);

/// A name usable as a folder: letters, digits and "-_.=," kept, anything else becomes '_'.
std::string folder_name(std::string_view name);

}  // namespace talus::study
