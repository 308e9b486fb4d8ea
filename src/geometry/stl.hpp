#pragma once
/// STL triangle meshes (ASCII and binary) for mesh walls.
#include <string>
#include <string_view>
#include <vector>

#include "core/vec3.hpp"

namespace talus::geometry {

/// One mesh triangle; vertices in m. The winding is kept as read (STL facets are counter-clockwise
/// seen from outside), but nothing here depends on it.
struct Triangle {
  Vec3 a, b, c;
};

/// Reads an STL file, ASCII or binary. The format is decided by content, not by the leading
/// "solid" (binary headers may start with it too): ASCII when the file starts with "solid" and
/// holds no NUL byte, binary otherwise, whose size must then be 84 + 50 n for the n triangles
/// declared in the header. Facet normals are ignored (recompute them from the vertices).
/// Throws talus::InputError naming the file and the fault: unreadable or empty file, size mismatch
/// (binary: checked before anything is allocated), syntax error with its line number (ASCII), a
/// non-finite coordinate, a zero-area triangle, or no triangles at all.
std::vector<Triangle> read_stl(const std::string& path);
/// The same from the file's bytes; `path` names it in messages.
std::vector<Triangle> parse_stl(std::string_view data, const std::string& path);

}  // namespace talus::geometry
