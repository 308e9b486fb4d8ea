#pragma once
/// Reading the CSV files talus writes and reads (particle files, a run's timeseries.csv and
/// deadzone_*.csv): a header line, then rows of cells split at every comma (these files quote no
/// cell). One reader for every such file, so that each treats line ends, blank lines and damaged
/// lines alike, and each refusal names the file, the line and what was expected.
#include <charconv>
#include <cstddef>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace talus::io {

/// Walks CSV text line by line. Line 1 is the header, whatever it holds; after it, lines that hold
/// nothing but spaces and tabs are skipped. A CR before a line break and a UTF-8 byte-order mark
/// at the start are not part of any line.
class CsvReader {
 public:
  /// `source` names the file in messages (a path, or e.g. "particle CSV 'path'").
  CsvReader(std::string_view text, std::string source);

  /// Line 1 (empty for an empty text).
  std::string_view header() const { return header_; }
  /// Whether the text is empty (no header either).
  bool empty() const { return empty_; }

  /// Moves to the next line that is not blank; false at the end of the text.
  bool next_line();
  /// The current line (the header before the first next_line) and its number, from 1.
  std::string_view line() const { return line_; }
  std::size_t line_number() const { return line_no_; }

  /// Throws InputError: "SOURCE: line N: PROBLEM (expected EXPECTED)", N the current line's.
  [[noreturn]] void refuse(std::string_view problem, std::string_view expected) const;
  /// Throws InputError: "SOURCE: line N: MESSAGE", for a message that says what was expected itself.
  [[noreturn]] void fail(std::string_view message) const;

  const std::string& source() const { return source_; }

 private:
  std::string_view rest_;
  std::string source_;
  std::string_view header_, line_;
  std::size_t line_no_ = 1;
  bool empty_ = false;
};

/// `line` split at every comma into at most `max_cells` cells (max_cells >= 1): the last cell of a
/// longer line holds the rest of it, so a damaged line is refused by its count without a vector
/// as long as the line.
std::vector<std::string_view> split_csv_line(std::string_view line, std::size_t max_cells);

/// `text` without leading and trailing spaces and tabs.
std::string_view trim_cell(std::string_view text);

/// Parses the whole of `text` (no spaces; a leading '+' allowed) as a number of type T (a double,
/// or an integer type); false when it is not one or anything is left over. "nan" and "inf" are
/// doubles.
template <class T>
bool parse_cell(std::string_view text, T& out) {
  if (text.starts_with('+')) text.remove_prefix(1);
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end;
}

/// A CSV of numbers with a header of column names, as the report reads a case's timeseries.csv
/// and deadzone_*.csv: a cell that is not a number (text, empty, "nan", out of range) reads as
/// NaN.
struct CsvTable {
  std::vector<std::string> cols;
  std::vector<std::vector<double>> rows;
  /// The column, NaN for each row when the file has no such column.
  std::vector<double> column(std::string_view name) const;
};
/// Throws InputError naming `source`, the line and the count when a row has more or fewer cells
/// than the header has columns. An empty text is a table without columns.
CsvTable parse_csv_table(std::string_view text, const std::string& source);

}  // namespace talus::io
