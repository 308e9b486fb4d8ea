#include "io/csv_writer.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <iterator>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace talus::io {

std::string csv_escape(const std::string& cell) {
  if (cell.find_first_of(",\"\r\n") == std::string::npos) return cell;
  std::string out = "\"";
  for (char c : cell) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

CsvWriter::CsvWriter(const std::filesystem::path& path, std::vector<std::string> columns)
    : path_(path), columns_(std::move(columns)) {
  if (columns_.empty()) throw Error("CSV '" + path_.string() + "': no columns given");
  if (writes_files()) file_.reset(std::fopen(path_.c_str(), "w"));
  if (!file_ && writes_files()) {
    throw Error("cannot create CSV '" + path_.string() + "': " + std::strerror(errno));
  }
  std::string line;
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    if (c) line += ',';
    line += csv_escape(columns_[c]);
  }
  write_line(line);
}

CsvWriter CsvWriter::resume(const std::filesystem::path& path, std::vector<std::string> columns,
                            std::uintmax_t size) {
  if (!writes_files()) return CsvWriter(path, std::move(columns), size);  // counts, as the writer does
  std::error_code ec;
  const std::uintmax_t have = std::filesystem::file_size(path, ec);
  if (ec || have < size)
    throw InputError(fmt::format("cannot resume CSV '{}': {} (the checkpoint expects at least {} bytes)",
                                 path.string(), ec ? ec.message() : fmt::format("only {} bytes", have),
                                 size));
  std::filesystem::resize_file(path, size);
  CsvWriter w(path, std::move(columns), size);
  return w;
}

CsvWriter::CsvWriter(const std::filesystem::path& path, std::vector<std::string> columns, std::uintmax_t size)
    : path_(path), columns_(std::move(columns)), size_(size) {
  if (!writes_files()) return;
  file_.reset(std::fopen(path_.c_str(), "a"));
  if (!file_) throw Error("cannot append to CSV '" + path_.string() + "': " + std::strerror(errno));
}

void CsvWriter::check_count(std::size_t n) const {
  if (n != columns_.size()) {
    throw Error(fmt::format("CSV '{}': row has {} values, expected {} (one per column)", path_.string(), n,
                            columns_.size()));
  }
}

void CsvWriter::row(std::span<const double> values) {
  check_count(values.size());
  std::string line;
  line.reserve(values.size() * 24);
  for (std::size_t c = 0; c < values.size(); ++c) {
    if (c) line += ',';
    fmt::format_to(std::back_inserter(line), "{:.17g}", values[c]);
  }
  write_line(line);
}

void CsvWriter::row_mixed(std::span<const std::string> cells) {
  check_count(cells.size());
  std::string line;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    if (c) line += ',';
    line += csv_escape(cells[c]);
  }
  write_line(line);
}

void CsvWriter::write_line(const std::string& line) {
  if (!file_) {  // a process that writes no files (writes_files) counts the bytes alone
    size_ += line.size() + 1;
    return;
  }
  if (std::fwrite(line.data(), 1, line.size(), file_.get()) != line.size() ||
      std::fputc('\n', file_.get()) == EOF) {
    throw Error("cannot write CSV '" + path_.string() + "': " + std::strerror(errno));
  }
  size_ += line.size() + 1;
  flush();
}

void CsvWriter::flush() {
  if (file_ && std::fflush(file_.get()) != 0) {
    throw Error("cannot flush CSV '" + path_.string() + "': " + std::strerror(errno));
  }
}

}  // namespace talus::io
