#include "core/binary_io.hpp"

#include <xxhash.h>

#include <fmt/format.h>

namespace talus {

namespace {
constexpr char kMagic[8] = {'T', 'A', 'L', 'U', 'S', 'C', 'K', 'P'};
// 9: particles in the cell sort's order with ids breaking ties within a cell, so the order that
// a format-8 run was in continues no run of this build (8: the last build's rounding margins.
// 6: the pair list's histories as one slot of Reals a pair, of the size the law declares. 5:
// shear and rolling arrays; sections with checksums. 4: one unchecked stream, the build's
// positions in single precision)
constexpr std::uint32_t kFormatVersion = 10;  // 10: the state by ids, the same on any number of ranks
constexpr const char* kEnd = "end";
}  // namespace

std::uint64_t checksum64(std::string_view bytes) { return XXH3_64bits(bytes.data(), bytes.size()); }

void BinaryWriter::append(const void* p, std::size_t n) {
  if (!open_) throw Error("checkpoint writer: a value written before any section");
  payload_.append(static_cast<const char*>(p), n);
}

void BinaryWriter::close_section() {
  if (!open_) return;
  auto put = [this](const auto& v) { out_.append(reinterpret_cast<const char*>(&v), sizeof(v)); };
  put(static_cast<std::uint32_t>(name_.size()));
  out_ += name_;
  put(static_cast<std::uint64_t>(payload_.size()));
  put(checksum64(payload_));
  out_ += payload_;
  payload_.clear();
  open_ = false;
}

void BinaryWriter::section(std::string name) {
  if (out_.empty()) {
    out_.append(kMagic, sizeof(kMagic));
    out_.append(reinterpret_cast<const char*>(&kFormatVersion), sizeof(kFormatVersion));
  }
  close_section();
  name_ = std::move(name);
  open_ = true;
}

std::string BinaryWriter::finish() {
  section(kEnd);
  close_section();
  return std::move(out_);
}

BinaryReader::BinaryReader(std::string bytes, std::string what)
    : bytes_(std::move(bytes)), what_(std::move(what)) {
  section_ = "header";
  if (bytes_.size() < sizeof(kMagic) + sizeof(std::uint32_t) ||
      std::memcmp(bytes_.data(), kMagic, sizeof(kMagic)) != 0)
    fail("not a talus checkpoint (expected a file that `talus run` wrote)");
  std::uint32_t version = 0;
  std::memcpy(&version, bytes_.data() + sizeof(kMagic), sizeof(version));
  if (version != kFormatVersion)
    fail(
        fmt::format("format version {} (this build reads version {}: resume it with the build that wrote it)",
                    version, kFormatVersion));
  next_ = sizeof(kMagic) + sizeof(version);
}

void BinaryReader::section(const std::string& name) {
  if (!section_.empty() && section_ != "header" && left() != 0)
    fail(fmt::format("{} bytes left unread", left()));
  const std::string previous = section_;
  section_ = name;
  at_ = end_ = next_;
  auto frame = [&](void* p, std::size_t n) {
    if (bytes_.size() - next_ < n) fail(fmt::format("the file ends at byte {} (truncated)", bytes_.size()));
    std::memcpy(p, bytes_.data() + next_, n);
    next_ += n;
  };
  std::uint32_t name_size = 0;
  frame(&name_size, sizeof(name_size));
  if (name_size > 64)
    fail(fmt::format("a section name of {} bytes where '{}' was expected (damaged)", name_size, name));
  std::string found(name_size, '\0');
  frame(found.data(), name_size);
  if (found != name)
    fail(fmt::format(
        "found section '{}' where '{}' was expected after '{}' (damaged, or another build's file)", found,
        name, previous));
  std::uint64_t size = 0, sum = 0;
  frame(&size, sizeof(size));
  frame(&sum, sizeof(sum));
  if (size > bytes_.size() - next_)
    fail(fmt::format("it claims {} bytes, the file has {} left (truncated or damaged)", size,
                     bytes_.size() - next_));
  const std::string_view payload(bytes_.data() + next_, size);
  if (checksum64(payload) != sum) fail("its checksum does not match its bytes (the file is damaged)");
  at_ = next_;
  end_ = next_ + size;
  next_ = end_;
}

void BinaryReader::finish() {
  section(kEnd);
  if (next_ != bytes_.size()) fail(fmt::format("{} bytes after the end mark", bytes_.size() - next_));
}

void BinaryReader::fail(const std::string& why) const {
  throw InputError(fmt::format("checkpoint {} is refused: section '{}': {}", what_, section_, why));
}

}  // namespace talus
