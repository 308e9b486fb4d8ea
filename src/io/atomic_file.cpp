#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "core/error.hpp"
#include "core/input_file.hpp"

namespace talus::io {

namespace {

std::string errno_text(int err) { return std::strerror(err); }

[[noreturn]] void fail(const std::string& what, const std::filesystem::path& path, int err) {
  throw Error(what + " '" + path.string() + "': " + errno_text(err));
}

/// Closes a file descriptor on scope exit unless released.
struct FdGuard {
  int fd = -1;
  ~FdGuard() {
    if (fd >= 0) ::close(fd);
  }
  int release() {
    const int f = fd;
    fd = -1;
    return f;
  }
};

}  // namespace

std::filesystem::path atomic_temp_path(const std::filesystem::path& path) {
  std::filesystem::path tmp = path;
  tmp += ".tmp." + std::to_string(static_cast<long long>(::getpid()));
  return tmp;
}

namespace {
bool g_writes_files = true;
}  // namespace

bool writes_files() { return g_writes_files; }
void set_writes_files(bool writes) { g_writes_files = writes; }

void write_file_atomic(const std::filesystem::path& path, std::string_view content) {
  if (!g_writes_files) return;
  const std::filesystem::path tmp = atomic_temp_path(path);
  FdGuard guard{::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)};
  if (guard.fd < 0) fail("cannot create temporary file for", path, errno);

  // From here on any failure removes the temporary before throwing.
  auto abandon = [&](const std::string& what, int err) {
    if (guard.fd >= 0) ::close(guard.release());
    ::unlink(tmp.c_str());
    fail(what, path, err);
  };

  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(guard.fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      abandon("cannot write", errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(guard.fd) != 0) abandon("cannot fsync", errno);
  if (::close(guard.release()) != 0) abandon("cannot close", errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) abandon("cannot rename temporary file onto", errno);

  // The rename itself is durable only once the directory entry is on disk.
  std::filesystem::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  FdGuard dguard{::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)};
  if (dguard.fd < 0) fail("cannot open directory of", path, errno);
  // Some file systems do not support fsync on directories (EINVAL); the data is in place anyway.
  if (::fsync(dguard.fd) != 0 && errno != EINVAL) fail("cannot fsync directory of", path, errno);
}

std::string read_file(const std::filesystem::path& path) {
  return read_input_file(path, "file", kMaxDataInputBytes);
}

}  // namespace talus::io
