#pragma once
/// Whole-file reads and crash-safe whole-file writes: a result file is either its old content or
/// its new content, never half of one.
#include <filesystem>
#include <string>
#include <string_view>

namespace talus::io {

/// Writes `content` to "<path>.tmp.<pid>", fsyncs it, renames it over `path` and fsyncs the
/// directory, so readers of `path` see the old file or the new one, whole. The directory must
/// exist. Throws talus::Error naming the path and the errno text; the temporary is removed then.
/// Not for two threads of one process writing the same path at once (they share the temp name).
void write_file_atomic(const std::filesystem::path& path, std::string_view content);
/// Whether this process writes files (true unless set): on a run over MPI ranks rank 0 does and
/// the others, which compute the same results, do not (write_file_atomic and CsvWriter do
/// nothing there).
bool writes_files();
void set_writes_files(bool writes);

/// The temporary name write_file_atomic uses for `path`: "<path>.tmp.<pid>".
std::filesystem::path atomic_temp_path(const std::filesystem::path& path);

/// Reads the whole file (read_input_file: a regular file within the data size limit). Throws
/// talus::InputError naming the path and why.
std::string read_file(const std::filesystem::path& path);

}  // namespace talus::io
