#pragma once
/// One case of a study run alone, by its index: `talus sweep STUDY --out DIR --case I`, the
/// building block that a Slurm job array (study/slurm.hpp), PBS, GNU parallel or any other
/// scheduler runs once per case. The case runs in this process (under mpirun or srun over its
/// ranks) into DIR/cases/<name>/ exactly as the local sweep runs it, so the folder ends the same:
/// a done case is left alone, a stopped one resumes from its checkpoint, any other starts afresh.
#include <cstddef>
#include <filesystem>

#include "study/study.hpp"
#include "study/sweep.hpp"

namespace talus::study {

struct CaseRunOptions {
  std::filesystem::path out = "study";
  int threads = 0;  // 0: OpenMP's default (OMP_NUM_THREADS, which a Slurm task sets)
  bool retry_failed = false;
  bool progress = true;
};

/// How the case stands after the call: done (now or before), failed (before: it is not run
/// again without retry_failed). Throws InputError for an index out of range, a folder of another
/// study or of another version of this one (study.json's fingerprint), and a case whose settled
/// hopper's case has not settled yet (naming that case: run it first); rethrows the run's
/// StoppedError (checkpoint written: run the same command again to resume) and its failures,
/// after writing the case's failed.json as the local sweep does.
CaseState run_study_case(Study study, long long index, const CaseRunOptions& opt);

}  // namespace talus::study
