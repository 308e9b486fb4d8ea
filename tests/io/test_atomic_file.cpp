#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <thread>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "support/refusal.hpp"

namespace fs = std::filesystem;
using talus::io::atomic_temp_path;
using talus::io::read_file;
using talus::io::write_file_atomic;

namespace {

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("talus_atomic_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

std::size_t count_entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

}  // namespace

TEST_F(AtomicFile, RoundTripsContentIncludingBinaryBytes) {
  std::string content = "line one\nline two\n";
  content += std::string("\0\xff\x01", 3);
  const fs::path p = dir_ / "a.txt";
  write_file_atomic(p, content);
  EXPECT_EQ(read_file(p), content);

  write_file_atomic(p, "");
  EXPECT_EQ(read_file(p), "");
  EXPECT_EQ(fs::file_size(p), 0u);
}

TEST_F(AtomicFile, LeavesNoTemporaryBehind) {
  const fs::path p = dir_ / "b.csv";
  write_file_atomic(p, "x\n");
  write_file_atomic(p, "y\n");
  EXPECT_FALSE(fs::exists(atomic_temp_path(p)));
  EXPECT_EQ(count_entries(dir_), 1u);
}

TEST_F(AtomicFile, TemporaryIsNamedAfterPathAndPid) {
  const fs::path p = dir_ / "c.vtp";
  EXPECT_EQ(atomic_temp_path(p).string(), p.string() + ".tmp." + std::to_string(::getpid()));
  // The temporary lives beside the target: rename is atomic only within one file system.
  EXPECT_EQ(atomic_temp_path(p).parent_path(), p.parent_path());
}

TEST_F(AtomicFile, ReplacesTargetWholeByRename) {
  const fs::path p = dir_ / "d.txt";
  write_file_atomic(p, std::string(100000, 'o'));
  // A reader holding the old file keeps reading the old inode: the file is replaced, not
  // rewritten in place (truncate-and-write would show it the new or a truncated content).
  FILE* old = std::fopen(p.c_str(), "r");
  ASSERT_NE(old, nullptr);
  write_file_atomic(p, "new");
  std::string seen(100000, '\0');
  const std::size_t got = std::fread(seen.data(), 1, seen.size(), old);
  std::fclose(old);
  EXPECT_EQ(got, 100000u);
  EXPECT_EQ(seen, std::string(100000, 'o'));
  EXPECT_EQ(read_file(p), "new");
}

TEST_F(AtomicFile, ConcurrentReaderSeesOnlyOldOrNewWhole) {
  const fs::path p = dir_ / "e.txt";
  const std::string a(64 * 1024, 'a');
  const std::string b(48 * 1024, 'b');
  write_file_atomic(p, a);
  std::atomic<bool> done{false};
  std::atomic<int> bad{0}, reads{0};
  std::thread reader([&] {
    while (!done.load()) {
      const std::string s = read_file(p);
      if (s != a && s != b) ++bad;
      ++reads;
    }
  });
  for (int i = 0; i < 100; ++i) write_file_atomic(p, i % 2 ? a : b);
  done = true;
  reader.join();
  EXPECT_EQ(bad.load(), 0) << "a reader saw a partial file in " << reads.load() << " reads";
  EXPECT_GT(reads.load(), 0);
}

TEST_F(AtomicFile, ReadErrorNamesPathAndErrno) {
  const fs::path p = dir_ / "missing.txt";
  talus::test_support::expect_refused<talus::Error>([&] { read_file(p); },
                                                    {p.string(), "No such file or directory"},
                                                    "read_file of a missing file did not throw");
  EXPECT_THROW(read_file(dir_), talus::Error);  // a directory is not a file
}

TEST_F(AtomicFile, WriteErrorNamesPathAndLeavesNothing) {
  const fs::path p = dir_ / "no_such_dir" / "f.txt";
  talus::test_support::expect_refused<talus::Error>([&] { write_file_atomic(p, "x"); },
                                                    {p.string(), "No such file or directory"},
                                                    "write into a missing directory did not throw");
  EXPECT_EQ(count_entries(dir_), 0u);
}

TEST_F(AtomicFile, FailedRenameKeepsOldContentAndRemovesTemporary) {
  // The target is a non-empty directory: rename fails after the temporary has been written.
  const fs::path p = dir_ / "g";
  fs::create_directories(p / "inside");
  EXPECT_THROW(write_file_atomic(p, "x"), talus::Error);
  EXPECT_TRUE(fs::is_directory(p / "inside"));
  EXPECT_FALSE(fs::exists(atomic_temp_path(p)));
}
