#pragma once
/// Runs the cases of a study, several at once, each as its own `talus run` process writing into
/// DIR/cases/<name>/, so that a crash of one case (or of the machine) harms nothing else. The
/// state of a sweep is the state of its case folders, and each folder's summary.json is written
/// last and atomically: after a kill -9 the same command skips finished cases, resumes stopped
/// ones from their checkpoint, and restarts the rest.
#include <filesystem>
#include <string>

#include "study/study.hpp"

namespace talus::study {

struct SweepOptions {
  std::filesystem::path out = "study";
  int jobs = 0;             // cases at once; 0: the study's `jobs`
  int cores = 0;            // cores to fill; 0: all of this machine's
  bool retry_failed = false;
  bool progress = true;     // status table on stderr
  std::filesystem::path talus;  // the executable to run cases with (this one)
};

enum class CaseState { pending, running, done, failed, stopped };

struct SweepResult {
  int done = 0, failed = 0, skipped = 0;
  // stopped by a signal (the sweep's or their own: SIGINT, SIGTERM, SIGHUP, SIGKILL), or not
  // started because the sweep was stopped: the next sweep resumes or restarts them
  int stopped = 0;
};

/// Runs (or resumes) the study, its derived controls included. Throws ConfigError before anything
/// runs if any case is invalid. Flume cases that fill their hopper alike share one settled packing
/// (when the study's share_settled_state holds, the default): the first of them settles and saves
/// it, the others start from its settled_state.csv once it exists, as the paper's cases did.
SweepResult run_sweep(Study study, const SweepOptions& opt);

/// The part of a flume configuration that decides its settled hopper (the structure, the flow
/// stages and the outputs set to defaults): cases with equal signatures can share one packing.
std::string fill_signature(const config::RunConfig& cfg);

/// The state of one case folder as a rerun sees it: done (summary.json says completed and the
/// case's config is unchanged), failed (summary.json or failed.json says so), stopped (a
/// checkpoint to resume from) or pending.
CaseState case_state(const std::filesystem::path& dir, const std::string& case_toml);

}  // namespace talus::study
