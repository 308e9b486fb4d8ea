#pragma once
/// Typed reading functions shared by the config parsers (config.cpp, config_flume.cpp): required
/// keys, ranges, declared materials, existing files. Internal to src/io.
#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/config.hpp"
#include "io/config_toml_util.hpp"

namespace talus::config::detail {

using Keys = std::vector<std::string_view>;

inline bool contains(const Keys& keys, std::string_view k) {
  return std::find(keys.begin(), keys.end(), k) != keys.end();
}

inline std::string join(const Keys& words) {
  std::string out;
  for (const auto w : words) {
    if (!out.empty()) out += ", ";
    out += w;
  }
  return out;
}

inline void expect(const Reader& r, std::string_view key, bool ok, std::string_view expected) {
  if (!ok) r.fail(key, expected);
}

/// A key that must be present, read with `get` (one of Reader's accessors).
template <typename T, typename Get>
T required(const Reader& r, std::string_view key, std::string_view expected, Get get) {
  auto v = (r.*get)(key);
  if (!v) r.missing(key, expected);
  return *std::move(v);
}

inline Real required_real(const Reader& r, std::string_view key, std::string_view expected) {
  return required<Real>(r, key, expected, &Reader::real);
}
inline Vec3 required_vec3(const Reader& r, std::string_view key, std::string_view expected) {
  return required<Vec3>(r, key, expected, &Reader::vec3);
}

inline void set_positive(const Reader& r, std::string_view key, std::string_view unit, Real& out) {
  if (const auto v = r.real(key)) {
    expect(r, key, *v > 0, fmt::format("{} > 0{}", key, unit));
    out = *v;
  }
}
inline void set_non_negative(const Reader& r, std::string_view key, Real& out) {
  if (const auto v = r.real(key)) {
    expect(r, key, *v >= 0, fmt::format("{} >= 0", key));
    out = *v;
  }
}
inline std::optional<Real> optional_positive(const Reader& r, std::string_view key, std::string_view unit) {
  const auto v = r.real(key);
  if (v) expect(r, key, *v > 0, fmt::format("{} > 0{}", key, unit));
  return v;
}
inline std::optional<std::uint64_t> optional_seed(const Reader& r) {
  const auto v = r.integer("seed");
  if (!v) return std::nullopt;
  expect(r, "seed", *v >= 0, "seed >= 0");
  return static_cast<std::uint64_t>(*v);
}

/// Keys present in `r`'s table that belong to the table's schema but not to the chosen kind.
inline void check_kind_keys(const Reader& r, const toml::table& t, std::string_view kind,
                            const Keys& kind_keys) {
  for (const auto& [key, value] : t) {
    if (!contains(kind_keys, key.str())) {
      r.error(fmt::format("key '{}' does not apply to kind = {} (keys for {}: {})", key.str(), quote(kind),
                          kind, join(kind_keys)));
    }
  }
}

/// "[<table>.<name>]" when the element has a non-empty string `name`, else "[<table>.<k>]".
inline std::string element_location(std::string_view table, const toml::table& t, std::size_t k) {
  if (const auto name = t["name"].value<std::string_view>(); name && !name->empty()) {
    return fmt::format("[{}.{}]", table, *name);
  }
  return fmt::format("[{}.{}]", table, k);
}

inline std::string resolve_path(const std::string& base_dir, const std::string& p) {
  std::filesystem::path path(p);
  if (path.is_relative()) path = std::filesystem::path(base_dir) / path;
  std::error_code ec;
  const std::filesystem::path abs = std::filesystem::absolute(path, ec);
  return (ec ? path : abs).lexically_normal().string();
}

/// A file-path key: required, resolved against base_dir, and the file must exist.
inline std::string existing_path_key(const Reader& r, std::string_view key, const std::string& base_dir) {
  const std::string p =
      required<std::string>(r, key, "a file path (relative to the config file)", &Reader::string);
  expect(r, key, !p.empty(), "a non-empty file path");
  const std::string resolved = resolve_path(base_dir, p);
  std::error_code ec;
  expect(r, key, std::filesystem::is_regular_file(resolved, ec),
         fmt::format("an existing file; resolved to '{}'", resolved));
  return resolved;
}

/// The `path` key of inserts and STL walls.
inline std::string existing_path(const Reader& r, const std::string& base_dir) {
  return existing_path_key(r, "path", base_dir);
}

inline const Material* find_material(const std::vector<Material>& ms, std::string_view name) {
  for (const auto& m : ms) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

/// The `material` key: required, and the name of a declared material.
inline std::string declared_material(const Reader& r, const std::vector<Material>& ms) {
  const std::string name =
      required<std::string>(r, "material", "the name of a declared [[material]]", &Reader::string);
  if (find_material(ms, name)) return name;
  Keys names;
  for (const auto& m : ms) names.push_back(m.name);
  std::string expected = names.empty() ? std::string("a declared material (none is declared)")
                                       : fmt::format("a declared material: {}", join(names));
  if (const auto s = detail::closest(name, names)) expected += fmt::format("; did you mean '{}'?", *s);
  r.fail("material", expected);
}

/// Parses the [flume] table (config_flume.cpp): key-level checks (types, ranges, conflicting
/// deflector keys); checks that need the derived geometry run when the flume is planned.
Flume parse_flume(const Reader& top, const std::vector<Material>& materials, const std::string& base_dir);

}  // namespace talus::config::detail
