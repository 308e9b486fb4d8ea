// Fuzz target: the STL reader, binary and ASCII (geometry::parse_stl, which read_stl uses). What
// it accepts must be at least one triangle, every vertex finite.
#include "core/error.hpp"
#include "fuzz_common.hpp"
#include "geometry/stl.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<talus::geometry::Triangle> tris;
  try {
    tris = talus::geometry::parse_stl(talus::fuzz::as_text(data, size), "fuzz.stl");
  } catch (const talus::InputError& e) {
    talus::fuzz::refused(e);
    return 0;
  }
  if (tris.empty()) talus::fuzz::broken("no triangles");
  for (const auto& t : tris)
    if (!talus::is_finite(t.a) || !talus::is_finite(t.b) || !talus::is_finite(t.c))
      talus::fuzz::broken("a non-finite vertex");
  return 0;
}
