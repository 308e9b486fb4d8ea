#include "core/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstring>

#include "core/error.hpp"

namespace talus {

std::string read_input_file(const std::filesystem::path& path, std::string_view what,
                            std::uintmax_t max_bytes) {
  auto refuse = [&](std::string_view verb, const std::string& why) {
    throw InputError(fmt::format("cannot {} {} '{}': {}", verb, what, path.string(), why));
  };
  // One descriptor for the checks and the read: the file checked is the file read, even while
  // another process renames a new version over the path (io::write_file_atomic).
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) refuse("open", std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) refuse("read", std::strerror(errno));
  if (!S_ISREG(st.st_mode))
    refuse("read", fmt::format("it is {}, not a regular file",
                               S_ISDIR(st.st_mode) ? "a directory" : "a device, pipe or socket"));
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes)
    throw InputError(fmt::format("{} '{}' is refused: {} bytes, more than the {} bytes allowed for it", what,
                                 path.string(), st.st_size, max_bytes));
  std::string bytes;
  bytes.reserve(static_cast<std::size_t>(st.st_size));
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      refuse("read", std::strerror(errno));
    }
    if (n == 0) break;
    bytes.append(buf, static_cast<std::size_t>(n));
    if (bytes.size() > max_bytes)  // it grew while read
      throw InputError(fmt::format("{} '{}' is refused: more than the {} bytes allowed for it", what,
                                   path.string(), max_bytes));
  }
  return bytes;
}

std::string input_excerpt(std::string_view text, std::size_t max) {
  std::string out;
  for (std::size_t k = 0; k < text.size() && k < max; ++k) {
    const auto ch = static_cast<unsigned char>(text[k]);
    if (ch >= 0x20 && ch < 0x7F)
      out += static_cast<char>(ch);
    else
      out += fmt::format("\\x{:02X}", ch);
  }
  if (text.size() > max) out += fmt::format("... ({} bytes)", text.size());
  return out;
}

}  // namespace talus
