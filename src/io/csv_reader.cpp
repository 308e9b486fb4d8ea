#include "io/csv_reader.hpp"

#include <algorithm>
#include <limits>
#include <utility>

#include <fmt/format.h>

#include "core/error.hpp"

namespace talus::io {

namespace {

// Cuts the first line off `text`, without its line break and the CR of a CRLF.
std::string_view take_line(std::string_view& text) {
  const std::size_t eol = std::min(text.find('\n'), text.size());
  std::string_view line = text.substr(0, eol);
  text.remove_prefix(std::min(eol + 1, text.size()));
  if (line.ends_with('\r')) line.remove_suffix(1);
  return line;
}

}  // namespace

CsvReader::CsvReader(std::string_view text, std::string source)
    : rest_(text), source_(std::move(source)), empty_(text.empty()) {
  header_ = take_line(rest_);
  if (header_.starts_with("\xEF\xBB\xBF")) header_.remove_prefix(3);
  line_ = header_;
}

bool CsvReader::next_line() {
  while (!rest_.empty()) {
    line_ = take_line(rest_);
    ++line_no_;
    if (!trim_cell(line_).empty()) return true;
  }
  return false;
}

void CsvReader::refuse(std::string_view problem, std::string_view expected) const {
  fail(fmt::format("{} (expected {})", problem, expected));
}

void CsvReader::fail(std::string_view message) const {
  throw InputError(fmt::format("{}: line {}: {}", source_, line_no_, message));
}

std::vector<std::string_view> split_csv_line(std::string_view line, std::size_t max_cells) {
  std::vector<std::string_view> cells;
  for (;;) {
    const std::size_t comma = line.find(',');
    if (comma == std::string_view::npos || cells.size() + 1 >= max_cells) {
      cells.push_back(line);
      return cells;
    }
    cells.push_back(line.substr(0, comma));
    line.remove_prefix(comma + 1);
  }
}

std::string_view trim_cell(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

std::vector<double> CsvTable::column(std::string_view name) const {
  std::size_t c = 0;
  while (c < cols.size() && cols[c] != name) ++c;
  std::vector<double> out;
  out.reserve(rows.size());
  for (const auto& row : rows)
    out.push_back(c < cols.size() ? row[c] : std::numeric_limits<double>::quiet_NaN());
  return out;
}

CsvTable parse_csv_table(std::string_view text, const std::string& source) {
  CsvTable t;
  CsvReader in(text, source);
  if (in.empty()) return t;
  for (const std::string_view name : split_csv_line(in.header(), std::numeric_limits<std::size_t>::max()))
    t.cols.emplace_back(name);
  const std::size_t n = t.cols.size();
  while (in.next_line()) {
    const std::vector<std::string_view> cells = split_csv_line(in.line(), n + 1);
    if (cells.size() > n)
      in.refuse(fmt::format("more values than the header's {} columns", n), "one cell a column");
    if (cells.size() < n)
      in.refuse(fmt::format("{} values where the header has {} columns", cells.size(), n),
                "one cell a column");
    std::vector<double> row(n, std::numeric_limits<double>::quiet_NaN());
    for (std::size_t c = 0; c < n; ++c)
      if (double v = 0; parse_cell(trim_cell(cells[c]), v)) row[c] = v;
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace talus::io
