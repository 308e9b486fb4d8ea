#pragma once
/// The argument vector of a program run by fork and exec (no shell reads it): the cases of a
/// local sweep (study/sweep.cpp) and sbatch, squeue and sacct (study/slurm.cpp).
#include <filesystem>
#include <string>
#include <vector>

namespace talus::study {

class ProgramArgs {
 public:
  ProgramArgs(const std::filesystem::path& program, const std::vector<std::string>& args)
      : storage_{program.string()} {
    storage_.insert(storage_.end(), args.begin(), args.end());
    for (auto& a : storage_) argv_.push_back(a.data());
    argv_.push_back(nullptr);
  }
  // (argv_ points into storage_)
  ProgramArgs(const ProgramArgs&) = delete;
  ProgramArgs& operator=(const ProgramArgs&) = delete;
  /// For execv: argv()[0] is the program, the vector ends with a null pointer.
  char* const* argv() { return argv_.data(); }

 private:
  std::vector<std::string> storage_;
  std::vector<char*> argv_;
};

}  // namespace talus::study
