#pragma once
/// Text placed inside XML or HTML (VTK file names, the report's names and cells): the five
/// characters with a meaning in markup as entities, so a name shows as text, never as markup.
#include <string>
#include <string_view>

namespace talus::io {

inline std::string xml_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace talus::io
