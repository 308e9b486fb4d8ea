#pragma once
/// Checkpoint bytes: plain values and vectors of trivially copyable types, written exactly as they
/// are in memory (a checkpoint is read back by the same build on the same kind of machine), in
/// named sections. Each section carries its length and an XXH3-64 checksum of its bytes, checked
/// before any of it is read, so that a damaged file is refused naming the part that is damaged;
/// every count read is checked against the bytes its section has left before anything is
/// allocated; the loaders check every index they read (ParticleStore, PairList, WallContactList).
///
/// File: "TALUSCKP", the format version (u32), then sections, each [name length (u32)][name]
/// [payload length (u64)][checksum (u64)][payload], the last one named "end" and empty.
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/error.hpp"

namespace talus {

/// The checksum of a section (XXH3, 64 bits).
std::uint64_t checksum64(std::string_view bytes);

class BinaryWriter {
 public:
  /// Starts section `name` (ending the one before).
  void section(std::string name);
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    append(&v, sizeof(T));
  }
  template <class T, class Alloc>
  void vector(const std::vector<T, Alloc>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    value(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) append(v.data(), v.size() * sizeof(T));
  }
  void string(const std::string& s) {
    value(static_cast<std::uint64_t>(s.size()));
    append(s.data(), s.size());
  }
  /// The whole file: header, the sections, the end mark.
  std::string finish();

 private:
  void append(const void* p, std::size_t n);
  void close_section();
  std::string out_, name_, payload_;
  bool open_ = false;
};

class BinaryReader {
 public:
  /// The bytes of a whole file; `what` names it in errors (a path).
  BinaryReader(std::string bytes, std::string what);
  /// Moves to the next section, which must be `name`; its length and checksum are checked here.
  void section(const std::string& name);
  /// Checks that the section read last was read to its end and that the file ends here.
  void finish();

  template <class T>
  T value() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v{};
    take(&v, sizeof(T));
    return v;
  }
  template <class T, class Alloc>
  void vector(std::vector<T, Alloc>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto n = value<std::uint64_t>();
    if (n > left() / sizeof(T))
      fail("an array claims " + std::to_string(n) + " elements, more than the section holds");
    v.resize(n);
    if (n) take(v.data(), n * sizeof(T));
  }
  std::string string() {
    const auto n = value<std::uint64_t>();
    if (n > left()) fail("a string claims " + std::to_string(n) + " bytes, more than the section holds");
    std::string s(n, '\0');
    if (n) take(s.data(), n);
    return s;
  }
  /// Throws InputError: the file, the section being read and `why`.
  [[noreturn]] void fail(const std::string& why) const;

 private:
  std::size_t left() const { return end_ - at_; }
  void take(void* p, std::size_t n) {
    if (n > left()) fail("truncated (it ends inside a value)");
    std::memcpy(p, bytes_.data() + at_, n);
    at_ += n;
  }
  std::string bytes_, what_, section_;
  std::size_t at_ = 0, end_ = 0;  // the current section's bytes: [at_, end_)
  std::size_t next_ = 0;          // where the next section's frame begins
};

}  // namespace talus
