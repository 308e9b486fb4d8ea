#pragma once
/// A study on a Slurm cluster: `talus sweep STUDY --out DIR --scheduler slurm` writes
/// DIR/slurm/case.sbatch and submits job arrays whose task k runs case k alone
/// (`talus sweep STUDY --out DIR --case k`, study/case_run.hpp). The cases that can start now go in
/// one array; the cases that start from another case's settled hopper go in one array per such
/// case, held by Slurm (`--dependency=afterok:<job>_<index>`) until that case has finished well.
/// The job ids are kept in DIR/slurm/jobs.json; a second submission sends only the cases that are
/// neither done nor queued or running. sbatch, squeue, sacct and scontrol are run with an argument
/// vector (fork and exec, no shell), found on PATH.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "study/study.hpp"

namespace talus::study {

struct SlurmOptions {
  std::filesystem::path out = "study";
  std::filesystem::path talus;           // the executable the tasks run (this one)
  std::string partition;                 // empty: the cluster's default
  std::string time;                      // each task's time limit (empty: the partition's)
  int cpus_per_case = 1;                 // threads of each rank (--cpus-per-task)
  int ranks_per_case = 1;                // MPI ranks of each case (srun -n R inside the task when R > 1)
  int max_running = 0;                   // tasks of one array at once (--array=...%K); 0: no limit
  std::vector<std::string> sbatch_args;  // given to sbatch as they are, before the script
  bool retry_failed = false;
  bool progress = true;
};

struct SlurmSubmission {
  std::vector<std::string> arrays;  // the job ids of the arrays submitted
  int submitted = 0, done = 0, failed = 0, active = 0, held_back = 0;
};

/// Checks the options and finds sbatch before anything is written (InputError / Error naming what
/// is wrong), writes DIR/study.json and DIR/slurm/case.sbatch, and submits the pending cases. A
/// submission that sbatch refuses throws Error with sbatch's message; the arrays submitted before
/// it stay recorded in jobs.json, and nothing computed is touched.
SlurmSubmission submit_to_slurm(Study study, const SlurmOptions& opt);

/// The Slurm job that last ran (or runs) each case of DIR, from DIR/slurm/jobs.json: case name ->
/// "<array job>_<index>". Empty when the folder was never submitted.
std::map<std::string, std::string> recorded_jobs(const std::filesystem::path& dir);

/// `talus sweep DIR --status`: the table of the local sweep (state, simulated time, stage, ETA)
/// from the case folders, with each case's Slurm job and its state from squeue (or sacct, once
/// squeue has forgotten it) when those are there.
std::string study_status(Study study, const std::filesystem::path& out);

/// The program `name` found on PATH (an executable regular file), if any.
std::optional<std::filesystem::path> find_on_path(const std::string& name);

/// `text` quoted for a POSIX shell: one word that the shell reads back as exactly `text`.
std::string shell_quote(const std::string& text);

}  // namespace talus::study
