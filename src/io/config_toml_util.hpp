#pragma once
/// Helpers for reading TOML into the typed config (config.cpp): type-checked access to one table
/// with messages in the `[location] key = value (expected ...)` form, unknown-key detection with
/// "did you mean" suggestions, and `--set` overrides. Shared by the config readers (src/io) and the study
/// reader (src/study).
#include <toml++/toml.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/types.hpp"
#include "core/vec3.hpp"

namespace talus::config::detail {

/// `s` in double quotes with TOML basic-string escapes, for messages.
std::string quote(std::string_view s);
/// The shortest decimal text that reads back as exactly `x`.
std::string show_real(Real x);
/// A vector as `[x, y, z]`.
std::string show_vec3(const Vec3& v);
/// A TOML node as it would be written in TOML (strings quoted, arrays as `[a, b]`).
std::string show(const toml::node& n);
/// "a string", "an integer", ... for type-mismatch messages.
std::string_view type_name(const toml::node& n);

/// Optimal-string-alignment edit distance (insertions, deletions, substitutions, transpositions).
std::size_t edit_distance(std::string_view a, std::string_view b);
/// The candidate closest to `word` within edit distance 2 (first one on ties), if any.
std::optional<std::string_view> closest(std::string_view word,
                                        const std::vector<std::string_view>& candidates);

/// Read access to one TOML table (possibly absent: then every key is absent) whose messages are
/// prefixed by `location`, e.g. "[material.sand]". Every accessor type-checks; numbers must be
/// finite; an integer is accepted where a float is expected, not the other way round.
class Reader {
 public:
  Reader(const toml::table* table, std::string location);

  const std::string& location() const { return location_; }
  const toml::node* get(std::string_view key) const;
  bool has(std::string_view key) const { return get(key) != nullptr; }

  /// Throws on the first key not in `allowed`, suggesting the closest allowed key.
  void check_keys(const std::vector<std::string_view>& allowed) const;

  std::optional<Real> real(std::string_view key) const;
  std::optional<std::int64_t> integer(std::string_view key) const;
  std::optional<bool> boolean(std::string_view key) const;
  std::optional<std::string> string(std::string_view key) const;
  std::optional<Vec3> vec3(std::string_view key) const;
  std::optional<std::vector<Vec3>> vec3_list(std::string_view key) const;
  /// An array of finite numbers (integers accepted), possibly empty.
  std::optional<std::vector<Real>> real_list(std::string_view key) const;
  std::optional<std::array<bool, 3>> bool3(std::string_view key) const;
  /// A string that must be one of `choices` (their TOML names).
  template <typename E>
  std::optional<E> choice(std::string_view key,
                          const std::vector<std::pair<std::string_view, E>>& choices) const;
  /// A sub-table (`[a.b]`), or nullptr when absent.
  const toml::table* table(std::string_view key) const;
  /// An array of tables (`[[a.b]]`), or nullptr when absent.
  const toml::array* table_array(std::string_view key) const;

  /// "<location> key = <value as written> (expected <expected>)".
  [[noreturn]] void fail(std::string_view key, std::string_view expected) const;
  /// "<location> missing required key 'key' (expected <expected>)".
  [[noreturn]] void missing(std::string_view key, std::string_view expected) const;
  /// "<location> <message>".
  [[noreturn]] void error(std::string_view message) const;

 private:
  [[noreturn]] void fail_choice(std::string_view key, const std::vector<std::string_view>& names) const;

  const toml::table* table_;
  std::string location_;
};

template <typename E>
std::optional<E> Reader::choice(std::string_view key,
                                const std::vector<std::pair<std::string_view, E>>& choices) const {
  const auto s = string(key);
  if (!s) return std::nullopt;
  std::vector<std::string_view> names;
  for (const auto& [name, value] : choices) {
    if (*s == name) return value;
    names.push_back(name);
  }
  fail_choice(key, names);
}

/// TOML text from toml++'s writer with every float token rewritten in its shortest exact form
/// (toml++ as built here writes 17 significant digits: 0.1 becomes 0.10000000000000001). Strings
/// are left alone; each float reads back as the same double.
std::string shortest_floats(std::string_view toml_text);

/// Applies one `--set` override ("a.b.c=value") to the parsed document. The value is read as a
/// TOML value, else taken as a string. Path segments through an array of tables select an element
/// by index ("material.0") or by its `name` ("material.sand"); contacts also match "a-b" and
/// inserts their default name "insert<N>". Missing tables are created, so a key outside the
/// schema reaches the unknown-key check. Throws ConfigError for a malformed override.
void apply_override(toml::table& root, std::string_view override_text);

}  // namespace talus::config::detail
