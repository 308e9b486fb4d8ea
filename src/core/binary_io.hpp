#pragma once
/// Raw binary streams for checkpoints: plain values and vectors of trivially copyable types,
/// written exactly as they are in memory (a checkpoint is read back by the same build on the same
/// kind of machine; the header records what is needed to refuse anything else).
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.hpp"

namespace talus {

class BinaryWriter {
 public:
  explicit BinaryWriter(std::ostream& os) : os_(os) {}
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    os_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T, class Alloc>
  void vector(const std::vector<T, Alloc>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    value(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) os_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
  void string(const std::string& s) {
    value(static_cast<std::uint64_t>(s.size()));
    os_.write(s.data(), static_cast<std::streamsize>(s.size()));
  }

 private:
  std::ostream& os_;
};

class BinaryReader {
 public:
  /// `what` names the source in errors (a file path).
  BinaryReader(std::istream& is, std::string what) : is_(is), what_(std::move(what)) {}
  template <class T>
  T value() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v{};
    read(reinterpret_cast<char*>(&v), sizeof(T));
    return v;
  }
  template <class T, class Alloc>
  void vector(std::vector<T, Alloc>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto n = value<std::uint64_t>();
    if (n > kMaxElements) fail("an array claims " + std::to_string(n) + " elements");
    v.resize(n);
    if (n) read(reinterpret_cast<char*>(v.data()), n * sizeof(T));
  }
  std::string string() {
    const auto n = value<std::uint64_t>();
    if (n > kMaxElements) fail("a string claims " + std::to_string(n) + " bytes");
    std::string s(n, '\0');
    if (n) read(s.data(), n);
    return s;
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw Error("checkpoint " + what_ + " is unreadable: " + why);
  }

 private:
  static constexpr std::uint64_t kMaxElements = std::uint64_t{1} << 36;
  void read(char* p, std::size_t n) {
    is_.read(p, static_cast<std::streamsize>(n));
    if (static_cast<std::size_t>(is_.gcount()) != n) fail("truncated");
  }
  std::istream& is_;
  std::string what_;
};

}  // namespace talus
