// The parts of the Slurm submission that need no cluster: a text quoted for the batch script is
// read back by a real shell as exactly that text, whatever it holds; programs are found on PATH as
// a shell finds them; bad submission options are refused before sbatch is looked for.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "study/slurm.hpp"
#include "study/study.hpp"

namespace talus::study {
namespace {

namespace fs = std::filesystem;

// What /bin/sh prints for `printf %s <word>`: the word as the shell reads it back.
std::string shell_reads(const std::string& word) {
  const fs::path script = fs::temp_directory_path() / ("talus_quote_" + std::to_string(::getpid()) + ".sh");
  std::ofstream(script) << "printf %s " << word << "\n";
  std::string out;
  FILE* p = popen(("/bin/sh " + script.string()).c_str(), "r");  // the script's own text, fixed here
  std::array<char, 256> buf{};
  for (std::size_t n; p && (n = fread(buf.data(), 1, buf.size(), p)) > 0;) out.append(buf.data(), n);
  if (p) pclose(p);
  fs::remove(script);
  return out;
}

TEST(SlurmParts, AQuotedWordIsReadBackAsItIs) {
  for (const std::string text :
       {"plain", "it's", "a b\tc", "$(touch PWNED)", "`touch PWNED`", "'\\''", "\"$HOME\"",
        "semi;colon && or || pipe | x", "new\nline", "%A_%a", "-dash", "*", "~"})
    EXPECT_EQ(shell_reads(shell_quote(text)), text) << text;
  EXPECT_FALSE(fs::exists("PWNED"));
}

TEST(SlurmParts, FindsProgramsOnPathOnly) {
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  ::setenv("PATH", "/nonexistent:/bin:/usr/bin", 1);
  const auto sh = find_on_path("sh");
  ASSERT_TRUE(sh.has_value());
  EXPECT_TRUE(sh->is_absolute());
  EXPECT_FALSE(find_on_path("talus-no-such-program").has_value());
  ::setenv("PATH", "/nonexistent", 1);
  EXPECT_FALSE(find_on_path("sh").has_value());
  ::setenv("PATH", saved.c_str(), 1);
}

TEST(SlurmParts, BadOptionsAreRefusedBeforeAnythingIsWritten) {
  const fs::path dir = fs::temp_directory_path() / ("talus_slurm_opts_" + std::to_string(::getpid()));
  Study s;
  SlurmOptions opt;
  opt.out = dir;
  const auto refused = [&](const std::string& expected) {
    try {
      submit_to_slurm(s, opt);
      ADD_FAILURE() << "not refused: " << expected;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir));
  };
  opt.time = "ten minutes";
  refused("--time = 'ten minutes' is not a Slurm time limit");
  opt.time = "1-00:10:00";
  opt.ranks_per_case = 0;
  refused("--ranks-per-case = 0 (expected 1 or more)");
  opt.ranks_per_case = 1;
  opt.sbatch_args = {"qos=long"};
  refused("--sbatch-arg = 'qos=long' (expected one sbatch option");
}

}  // namespace
}  // namespace talus::study
