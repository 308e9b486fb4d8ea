#pragma once
/// Run configurations as TOML text, for the tests and the micro-benchmarks (header-only, no test
/// framework: bench/ includes it too). One copy of the usual set-up, a particle material and a
/// wall material with Hooke contacts between them (`granular`), plus builders of the other tables;
/// every key can be overridden or removed, so a test states only what it changes. The text goes
/// through config::load_config_string like a user's file.
///
///   toml::Config c = toml::granular({.kn = 1e8});
///   c.set("simulation.duration", 0.01).domain({0, 0, -0.01}, {0.1, 0.1, 0.1});
///   c.add(toml::plane_wall("floor", "steel"));
///   c.add(toml::insert("cloud", "random", "grain", lo, hi).set("count", 900));
///   const std::string text = c.text();
#include <fmt/format.h>

#include <array>
#include <concepts>
#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/vec3.hpp"

namespace talus::test_support::toml {

/// A TOML value, as its text.
class Value {
 public:
  /// A float, always written as one (with a '.' or an exponent) and exact (shortest round trip).
  Value(double x) : text_(fmt::format("{}", x)) {  // NOLINT: implicit by design
    if (text_.find_first_of(".eni") == std::string::npos) text_ += ".0";
  }
  template <std::integral I>
  requires(!std::same_as<I, bool>) Value(I i) : text_(fmt::format("{}", i)) {}  // NOLINT
  Value(bool b) : text_(b ? "true" : "false") {}                                // NOLINT
  /// A quoted string (no escapes needed in the tests' names and paths).
  Value(const char* s) : text_(fmt::format("\"{}\"", s)) {}  // NOLINT
  Value(const std::string& s) : Value(s.c_str()) {}          // NOLINT
  /// [x, y, z] of floats.
  Value(const Vec3& v)  // NOLINT
      : text_(fmt::format("[{}, {}, {}]", Value(v.x).text(), Value(v.y).text(), Value(v.z).text())) {}
  /// An array of the given values.
  static Value array(const std::vector<Value>& items) {
    std::string t = "[";
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (i > 0) t += ", ";
      t += items[i].text();
    }
    t += ']';
    return raw(std::move(t));
  }
  /// Text taken as it is.
  static Value raw(std::string text) {
    Value v(0);
    v.text_ = std::move(text);
    return v;
  }
  const std::string& text() const { return text_; }
  bool operator==(const Value& o) const { return text_ == o.text_; }

 private:
  std::string text_;
};

/// One table: [name] or, for an entry of an array of tables, [[name]]; its keys in order.
struct Table {
  std::string name;
  bool array = false;
  std::vector<std::pair<std::string, Value>> entries;

  Table(std::string n, bool is_array, std::initializer_list<std::pair<std::string, Value>> kv = {})
      : name(std::move(n)), array(is_array), entries(kv) {}

  /// Sets `key` (replacing its value where it is already set).
  Table& set(const std::string& key, const Value& v) {
    for (auto& [k, old] : entries)
      if (k == key) {
        old = v;
        return *this;
      }
    entries.emplace_back(key, v);
    return *this;
  }
  Table& erase(const std::string& key) {
    std::erase_if(entries, [&](const auto& e) { return e.first == key; });
    return *this;
  }
  const Value* find(const std::string& key) const {
    for (const auto& [k, v] : entries)
      if (k == key) return &v;
    return nullptr;
  }
  std::string text() const {
    std::string t = array ? fmt::format("[[{}]]\n", name) : fmt::format("[{}]\n", name);
    for (const auto& [k, v] : entries) t += fmt::format("{} = {}\n", k, v.text());
    return t;
  }
};

/// A whole configuration: its tables in order.
class Config {
 public:
  std::vector<Table> tables;

  /// The [name] table, added at the end where absent.
  Table& table(const std::string& name) {
    for (auto& t : tables)
      if (!t.array && t.name == name) return t;
    return tables.emplace_back(name, false);
  }
  /// Adds a table (an entry of an array of tables, or a whole [table]).
  Config& add(Table t) {
    tables.push_back(std::move(t));
    return *this;
  }
  /// The entry of [[name]] whose `key` is `v`; throws std::out_of_range where there is none.
  Table& entry(const std::string& name, const std::string& key, const Value& v) {
    for (auto& t : tables)
      if (t.array && t.name == name && t.find(key) && *t.find(key) == v) return t;
    throw std::out_of_range(fmt::format("no [[{}]] with {} = {}", name, key, v.text()));
  }
  Table& material(const std::string& name) { return entry("material", "name", name); }
  Table& contact(const std::string& a, const std::string& b) {
    return entry("contact", "materials", Value::array({a, b}));
  }
  Table& insert(const std::string& name) { return entry("insert", "name", name); }
  Table& wall(const std::string& name) { return entry("wall", "name", name); }

  /// "table.key" = v: sets key in [table] (the table's name may contain dots: "a.b.key").
  Config& set(const std::string& dotted, const Value& v) {
    const auto dot = dotted.rfind('.');
    if (dot == std::string::npos) throw std::invalid_argument("set: expected table.key");
    table(dotted.substr(0, dot)).set(dotted.substr(dot + 1), v);
    return *this;
  }
  /// Sets `key` in every entry of [[name]] (e.g. a setting of all the contacts).
  Config& set_all(const std::string& name, const std::string& key, const Value& v) {
    for (auto& t : tables)
      if (t.array && t.name == name) t.set(key, v);
    return *this;
  }
  /// Removes the [name] table and every [[name]] entry.
  Config& remove(const std::string& name) {
    std::erase_if(tables, [&](const Table& t) { return t.name == name; });
    return *this;
  }
  /// [domain] lo, hi, and periodic where given.
  Config& domain(const Vec3& lo, const Vec3& hi) {
    table("domain").set("lo", lo).set("hi", hi);
    return *this;
  }
  Config& domain(const Vec3& lo, const Vec3& hi, std::array<bool, 3> periodic) {
    domain(lo, hi).table("domain").set("periodic", Value::array({periodic[0], periodic[1], periodic[2]}));
    return *this;
  }

  std::string text() const {
    std::string t;
    for (const auto& table : tables) {
      if (!t.empty()) t += '\n';
      t += table.text();
    }
    return t;
  }
};

/// [[material]] `name`, with a density where > 0 (a wall material needs none).
inline Table material(const std::string& name, double density = 0) {
  Table t("material", true, {{"name", name}});
  if (density > 0) t.set("density", density);
  return t;
}
/// [[material]] with Young's modulus and Poisson ratio.
inline Table elastic_material(const std::string& name, double density, double youngs, double poisson) {
  return material(name, density).set("youngs_modulus", youngs).set("poisson_ratio", poisson);
}
/// [[contact]] between a and b, Hooke with k_n given (the config's default law); the other keys
/// (restitution, friction, rolling, ...) at the config's defaults until set.
inline Table hooke_contact(const std::string& a, const std::string& b, double kn) {
  return Table("contact", true, {{"materials", Value::array({a, b})}, {"normal_stiffness", kn}});
}
/// [[contact]] between a and b, Hertz from the materials' moduli, restitution e.
inline Table hertz_contact(const std::string& a, const std::string& b, double e) {
  return Table("contact", true,
               {{"materials", Value::array({a, b})}, {"normal", "hertz"}, {"restitution", e}});
}
/// [[wall]] of kind plane (the default kind) through `point` with normal `normal`.
inline Table plane_wall(const std::string& name, const std::string& material, const Vec3& point = {0, 0, 0},
                        const Vec3& normal = {0, 0, 1}) {
  return Table("wall", true, {{"name", name}, {"material", material}, {"point", point}, {"normal", normal}});
}
/// [[insert]] of `kind` (random, lattice) into the box lo..hi; count or solid_fraction, radius or
/// radius_min/radius_max still to set.
inline Table insert(const std::string& name, const std::string& kind, const std::string& material,
                    const Vec3& lo, const Vec3& hi) {
  return Table("insert", true,
               {{"name", name}, {"kind", kind}, {"material", material}, {"lo", lo}, {"hi", hi}});
}
/// [[insert]] of kind file.
inline Table file_insert(const std::string& name, const std::string& material, const std::string& path) {
  return Table("insert", true, {{"name", name}, {"kind", "file"}, {"material", material}, {"path", path}});
}

/// The usual granular set-up.
struct Granular {
  std::string grain = "grain";  // particle material
  std::string wall = "steel";   // wall material; empty: none (and no grain-wall contact)
  double density = 2650;        // kg/m^3, of `grain`
  double kn = 1e4;              // N/m, Hooke k_n of both contacts
};
/// [[material]] grain (with its density) and wall, [[contact]] grain-grain and grain-wall (Hooke,
/// k_n), nothing else: no [simulation], [domain], walls or inserts yet.
inline Config granular(const Granular& g = {}) {
  Config c;
  c.add(material(g.grain, g.density));
  if (!g.wall.empty()) c.add(material(g.wall));
  c.add(hooke_contact(g.grain, g.grain, g.kn));
  if (!g.wall.empty()) c.add(hooke_contact(g.grain, g.wall, g.kn));
  return c;
}

}  // namespace talus::test_support::toml
