#include "io/config_toml_util.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace talus::config::detail {

std::string quote(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\u{:04X}", static_cast<unsigned>(c));
        } else {
          out += c;
        }
    }
  }
  out += '"';
  return out;
}

std::string show_real(Real x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::string s = fmt::format("{}", x);  // shortest text that reads back exactly
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string show_vec3(const Vec3& v) {
  return fmt::format("[{}, {}, {}]", show_real(v.x), show_real(v.y), show_real(v.z));
}

std::string show(const toml::node& n) {
  if (const auto* s = n.as_string()) return quote(s->get());
  if (const auto* i = n.as_integer()) return fmt::format("{}", i->get());
  if (const auto* f = n.as_floating_point()) return show_real(f->get());
  if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* a = n.as_array()) {
    std::string out = "[";
    for (std::size_t k = 0; k < a->size(); ++k) {
      if (k > 0) out += ", ";
      out += show(*a->get(k));
    }
    return out + "]";
  }
  if (const auto* t = n.as_table()) {
    std::string out = "{";
    bool first = true;
    for (const auto& [key, value] : *t) {
      out += first ? " " : ", ";
      first = false;
      out += fmt::format("{} = {}", key.str(), show(value));
    }
    return out + (first ? "}" : " }");
  }
  std::ostringstream os;  // dates and times
  n.visit([&](const auto& v) { os << v; });
  return os.str();
}

std::string_view type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    default:
      return "nothing";
  }
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

std::optional<std::string_view> closest(std::string_view word,
                                        const std::vector<std::string_view>& candidates) {
  std::optional<std::string_view> best;
  std::size_t best_distance = 3;  // suggestions only within distance 2
  for (const auto c : candidates) {
    const std::size_t dist = edit_distance(word, c);
    if (dist < best_distance) {
      best_distance = dist;
      best = c;
    }
  }
  return best;
}

// ---- Reader -------------------------------------------------------------------------------------

namespace {
std::string prefixed(const std::string& location, std::string_view message) {
  return location.empty() ? std::string(message) : fmt::format("{} {}", location, message);
}
std::string join(const std::vector<std::string_view>& words, std::string_view sep) {
  std::string out;
  for (std::size_t k = 0; k < words.size(); ++k) {
    if (k > 0) out += sep;
    out += words[k];
  }
  return out;
}
}  // namespace

Reader::Reader(const toml::table* table, std::string location)
    : table_(table), location_(std::move(location)) {}

const toml::node* Reader::get(std::string_view key) const { return table_ ? table_->get(key) : nullptr; }

void Reader::check_keys(const std::vector<std::string_view>& allowed) const {
  if (!table_) return;
  for (const auto& [key, value] : *table_) {
    const std::string_view k = key.str();
    if (std::find(allowed.begin(), allowed.end(), k) != allowed.end()) continue;
    const std::string what = location_.empty() ? "unknown top-level key" : "unknown key";
    if (const auto suggestion = closest(k, allowed)) {
      error(fmt::format("{} '{}' (did you mean '{}'?)", what, k, *suggestion));
    }
    error(fmt::format("{} '{}' (allowed keys: {})", what, k, join(allowed, ", ")));
  }
}

void Reader::fail(std::string_view key, std::string_view expected) const {
  const toml::node* n = get(key);
  const std::string value = n ? show(*n) : std::string("(absent)");
  error(fmt::format("{} = {} (expected {})", key, value, expected));
}

void Reader::missing(std::string_view key, std::string_view expected) const {
  error(fmt::format("missing required key '{}' (expected {})", key, expected));
}

void Reader::error(std::string_view message) const { throw ConfigError(prefixed(location_, message)); }

void Reader::fail_choice(std::string_view key, const std::vector<std::string_view>& names) const {
  std::vector<std::string> quoted;
  for (const auto nm : names) quoted.push_back(quote(nm));
  std::string expected = "one of ";
  for (std::size_t k = 0; k < quoted.size(); ++k) expected += (k > 0 ? ", " : "") + quoted[k];
  if (const auto suggestion = closest(*get(key)->value<std::string_view>(), names)) {
    expected += fmt::format("; did you mean {}?", quote(*suggestion));
  }
  fail(key, expected);
}

std::optional<Real> Reader::real(std::string_view key) const {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  Real x = 0;
  if (const auto* i = n->as_integer()) {
    x = static_cast<Real>(i->get());
  } else if (const auto* f = n->as_floating_point()) {
    x = f->get();
  } else {
    fail(key, fmt::format("a number, got {}", type_name(*n)));
  }
  if (!std::isfinite(x)) fail(key, "a finite number");
  return x;
}

std::optional<std::int64_t> Reader::integer(std::string_view key) const {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (const auto* i = n->as_integer()) return i->get();
  fail(key, fmt::format("an integer, got {}", type_name(*n)));
}

std::optional<bool> Reader::boolean(std::string_view key) const {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (const auto* b = n->as_boolean()) return b->get();
  fail(key, fmt::format("true or false, got {}", type_name(*n)));
}

std::optional<std::string> Reader::string(std::string_view key) const {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (const auto* s = n->as_string()) return s->get();
  fail(key, fmt::format("a string, got {}", type_name(*n)));
}

namespace {
// An array of exactly three finite numbers (integers accepted).
std::optional<Vec3> as_vec3(const toml::node& n) {
  const auto* a = n.as_array();
  if (!a || a->size() != 3) return std::nullopt;
  Vec3 v;
  for (int k = 0; k < 3; ++k) {
    const toml::node& e = *a->get(static_cast<std::size_t>(k));
    if (const auto* i = e.as_integer()) {
      v[k] = static_cast<Real>(i->get());
    } else if (const auto* f = e.as_floating_point()) {
      v[k] = f->get();
    } else {
      return std::nullopt;
    }
    if (!std::isfinite(v[k])) return std::nullopt;
  }
  return v;
}
}  // namespace

std::optional<Vec3> Reader::vec3(std::string_view key) const {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (auto v = as_vec3(*n)) return v;
  fail(key, "an array of 3 finite numbers [x, y, z]");
}

std::optional<std::vector<Vec3>> Reader::vec3_list(std::string_view key) const {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const auto* a = n->as_array();
  if (!a) fail(key, fmt::format("an array of [x, y, z] points, got {}", type_name(*n)));
  std::vector<Vec3> out;
  for (std::size_t k = 0; k < a->size(); ++k) {
    const auto v = as_vec3(*a->get(k));
    if (!v) {
      fail(key, fmt::format("an array of [x, y, z] points; element {} is not 3 finite numbers", k));
    }
    out.push_back(*v);
  }
  return out;
}

std::optional<std::vector<Real>> Reader::real_list(std::string_view key) const {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const auto* a = n->as_array();
  if (!a) fail(key, fmt::format("an array of numbers, got {}", type_name(*n)));
  std::vector<Real> out;
  for (std::size_t k = 0; k < a->size(); ++k) {
    const toml::node& e = *a->get(k);
    Real x = 0;
    if (const auto* i = e.as_integer()) {
      x = static_cast<Real>(i->get());
    } else if (const auto* f = e.as_floating_point()) {
      x = f->get();
    } else {
      fail(key, fmt::format("an array of numbers; element {} is {}", k, type_name(e)));
    }
    if (!std::isfinite(x)) fail(key, fmt::format("an array of finite numbers; element {} is not", k));
    out.push_back(x);
  }
  return out;
}

std::optional<std::array<bool, 3>> Reader::bool3(std::string_view key) const {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const auto* a = n->as_array();
  std::array<bool, 3> out{};
  bool ok = a && a->size() == 3;
  for (std::size_t k = 0; ok && k < 3; ++k) {
    const auto* b = a->get(k)->as_boolean();
    ok = b != nullptr;
    if (ok) out[k] = b->get();
  }
  if (!ok) fail(key, "an array of 3 booleans [x, y, z]");
  return out;
}

const toml::table* Reader::table(std::string_view key) const {
  const toml::node* n = get(key);
  if (!n) return nullptr;
  if (const auto* t = n->as_table()) return t;
  fail(key, fmt::format("a table, got {}", type_name(*n)));
}

const toml::array* Reader::table_array(std::string_view key) const {
  const toml::node* n = get(key);
  if (!n) return nullptr;
  const auto* a = n->as_array();
  if (a && std::all_of(a->begin(), a->end(), [](const toml::node& e) { return e.is_table(); })) {
    return a;
  }
  fail(key,
       fmt::format("an array of tables, written [[...]], got {}", a ? "an array of values" : type_name(*n)));
}

std::string shortest_floats(std::string_view text) {
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  const auto word = [&](char c) {
    return digit(c) || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == '-' || c == '+' ||
           c == '.';
  };
  std::string out;
  out.reserve(text.size());
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\'' || c == '"') {  // copy a string verbatim (basic strings may hold \" escapes)
      std::size_t j = i + 1;
      while (j < text.size() && text[j] != c) j += (c == '"' && text[j] == '\\') ? 2 : 1;
      j = std::min(j + 1, text.size());
      out.append(text.substr(i, j - i));
      i = j;
      continue;
    }
    const bool starts_number =
        digit(c) || ((c == '-' || c == '+') && i + 1 < text.size() && digit(text[i + 1]));
    if (!starts_number || (i > 0 && word(text[i - 1]))) {
      out += c;
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < text.size() && word(text[j])) ++j;
    const std::string_view token = text.substr(i, j - i);
    Real x = 0;
    const char* first = token.data() + (token[0] == '+' ? 1 : 0);
    const auto [ptr, ec] = std::from_chars(first, token.data() + token.size(), x);
    const bool is_float =
        token.find_first_of(".eE") != std::string_view::npos && token.find('_') == std::string_view::npos;
    if (is_float && ec == std::errc() && ptr == token.data() + token.size()) {
      out += show_real(x);
    } else {
      out.append(token);
    }
    i = j;
  }
  return out;
}

// ---- overrides ----------------------------------------------------------------------------------

namespace {

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const auto p = s.find(sep, start);
    out.push_back(trim(s.substr(start, p == std::string_view::npos ? p : p - start)));
    if (p == std::string_view::npos) break;
    start = p + 1;
  }
  return out;
}

// The element of an array of tables named by `segment`: an index, a `name`, a contact "a-b", or
// an insert's default name "insert<N>".
toml::table* select_element(toml::array& arr, std::string_view array_path, std::string_view segment,
                            std::string_view override_text) {
  std::size_t index = 0;
  const auto [ptr, ec] = std::from_chars(segment.data(), segment.data() + segment.size(), index);
  if (ec == std::errc() && ptr == segment.data() + segment.size()) {
    if (index >= arr.size()) {
      throw ConfigError(fmt::format("override '{}': [[{}]] has no element {} (it has {})", override_text,
                                    array_path, index, arr.size()));
    }
    if (auto* t = arr.get(index)->as_table()) return t;
  } else {
    for (std::size_t k = 0; k < arr.size(); ++k) {
      auto* t = arr.get(k)->as_table();
      if (!t) continue;
      if (const auto name = (*t)["name"].value<std::string_view>()) {
        if (*name == segment) return t;
      } else if (array_path == "insert" && segment == fmt::format("insert{}", k)) {
        return t;
      }
      if (const auto* m = (*t)["materials"].as_array(); m && m->size() == 2) {
        const auto a = m->get(0)->value<std::string_view>();
        const auto b = m->get(1)->value<std::string_view>();
        if (a && b && (segment == fmt::format("{}-{}", *a, *b) || segment == fmt::format("{}-{}", *b, *a))) {
          return t;
        }
      }
    }
    throw ConfigError(
        fmt::format("override '{}': no [[{}]] element named '{}'", override_text, array_path, segment));
  }
  throw ConfigError(
      fmt::format("override '{}': element {} of '{}' is not a table", override_text, segment, array_path));
}

}  // namespace

void apply_override(toml::table& root, std::string_view override_text) {
  const auto eq = override_text.find('=');
  const auto malformed = [&](std::string_view why) {
    return ConfigError(
        fmt::format("override '{}' is malformed ({}; expected key=value, e.g. simulation.duration=0.5)",
                    override_text, why));
  };
  if (eq == std::string_view::npos) throw malformed("no '='");
  const std::string_view key = trim(override_text.substr(0, eq));
  const std::string_view value_text = trim(override_text.substr(eq + 1));
  const auto segments = split(key, '.');
  for (const auto s : segments) {
    if (s.empty()) throw malformed("empty key segment");
  }

  // The value as TOML ("0.5", "[true, false, false]", "\"hertz\""), else as a bare string.
  toml::table parsed;
  bool is_toml = false;
  try {
    parsed = toml::parse(fmt::format("v = {}\n", value_text), std::string_view{"<override>"});
    is_toml = parsed.size() == 1 && parsed.contains("v");
  } catch (const toml::parse_error&) {
    is_toml = false;
  }

  toml::table* current = &root;
  std::string path;
  std::size_t k = 0;
  while (k + 1 < segments.size()) {
    const std::string_view seg = segments[k];
    if (!path.empty()) path += '.';
    path += seg;
    toml::node* child = current->get(seg);
    if (!child) {
      current = current->insert(seg, toml::table{}).first->second.as_table();
      ++k;
    } else if (auto* t = child->as_table()) {
      current = t;
      ++k;
    } else if (auto* a = child->as_array()) {
      if (k + 2 >= segments.size()) {
        throw ConfigError(
            fmt::format("override '{}': '{}' is an array of tables; address a key of one element, e.g. "
                        "{}.0.<key>=<value> or {}.<name>.<key>=<value>",
                        override_text, path, path, path));
      }
      current = select_element(*a, path, segments[k + 1], override_text);
      path += '.';
      path += segments[k + 1];
      k += 2;
    } else {
      throw ConfigError(
          fmt::format("override '{}': '{}' is {}, not a table", override_text, path, type_name(*child)));
    }
  }
  const std::string_view last = segments.back();
  if (is_toml) {
    parsed.get("v")->visit([&](auto& v) { current->insert_or_assign(last, std::move(v)); });
  } else {
    current->insert_or_assign(last, std::string(value_text));
  }
}

}  // namespace talus::config::detail
