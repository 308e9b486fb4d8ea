#pragma once
/// A CSV file written while the run goes: the header once, then every row appended and flushed,
/// so a run that stops (crash, kill, time limit) keeps every row it measured.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace talus::io {

class CsvWriter {
 public:
  /// Creates or truncates `path` and writes the header line. Columns are fixed from here on; there
  /// must be at least one. Throws talus::Error naming the path and the errno text.
  CsvWriter(const std::filesystem::path& path, std::vector<std::string> columns);
  /// Continues a file a stopped run wrote (resume): cut back to `size` bytes (where its
  /// checkpoint was taken; rows written after it are dropped) and appended to from there. Throws
  /// talus::Error when the file is missing or shorter than `size`.
  static CsvWriter resume(const std::filesystem::path& path, std::vector<std::string> columns,
                          std::uintmax_t size);
  /// Bytes written so far (what a checkpoint records).
  std::uintmax_t size() const { return size_; }

  /// Appends one row of numbers, each as %.17g (round-trips exactly), and flushes it.
  /// Throws talus::Error when values.size() differs from the column count.
  void row(std::span<const double> values);
  /// Appends one row of pre-formatted cells (e.g. a text 'stage' column) and flushes it. Cells
  /// holding a comma, quote or line break are quoted as RFC 4180 says. Throws on a count mismatch.
  void row_mixed(std::span<const std::string> cells);
  /// Flushes buffered output to the operating system (row() already does).
  void flush();

  const std::vector<std::string>& columns() const { return columns_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  CsvWriter(const std::filesystem::path& path, std::vector<std::string> columns, std::uintmax_t size);
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  void write_line(const std::string& line);
  void check_count(std::size_t n) const;

  std::filesystem::path path_;
  std::vector<std::string> columns_;
  std::unique_ptr<std::FILE, Closer> file_;
  std::uintmax_t size_ = 0;
};

/// `cell` as it must appear in a CSV line: unchanged, or quoted with inner quotes doubled when it
/// holds a comma, a quote or a line break.
std::string csv_escape(const std::string& cell);

}  // namespace talus::io
