#include "io/builtin_configs.hpp"

namespace talus::config {

// Keep identical to examples/pile.toml (tests/io/test_config.cpp checks it): edit the example,
// then paste it between the delimiters.
std::string_view builtin_pile_config() {
  static constexpr std::string_view text = R"toml(# talus built-in demo: a pile of sand-like spheres poured onto a floor.
#
# 1500 spheres of radius 2 mm are placed at random in a box above an infinite floor (z = 0) and
# fall under gravity. The domain is periodic in x and y (0.1 m x 0.1 m), so the deposit is a slab
# of a wider bed. The grains land about 0.1 s in and have settled well before the end at 1 s.
# `talus run` without a file runs this text (src/io/builtin_configs.cpp holds the same text).
# Every key is described in docs/config.md.

[simulation]
duration = 1.0                  # s
# No time_step: it is time_step_fraction (default 0.02) of the shortest contact time.
seed = 12345

[domain]
lo = [0.0, 0.0, -0.01]          # m
hi = [0.1, 0.1, 0.1]            # m
periodic = [true, true, false]

[gravity]
vector = [0.0, 0.0, -9.81]      # m/s^2

[[material]]
name = "sand"
density = 2650.0                # kg/m^3

[[material]]
name = "floor"                  # wall material: no density needed

[[contact]]
materials = ["sand", "sand"]
normal = "hooke"
normal_stiffness = 1.0e4        # N/m
restitution = 0.5
friction = 0.5
rolling = "cdt"
rolling_friction = 0.1

[[contact]]
materials = ["sand", "floor"]
normal = "hooke"
normal_stiffness = 1.0e4        # N/m
restitution = 0.5
friction = 0.5
rolling = "cdt"
rolling_friction = 0.1

[[insert]]
name = "pour"
kind = "random"
material = "sand"
# One radius in from the periodic faces, so no two spheres overlap across them.
lo = [0.002, 0.002, 0.005]      # m
hi = [0.098, 0.098, 0.065]      # m
count = 1500
radius = 0.002                  # m

[[wall]]
name = "floor"
kind = "plane"
material = "floor"
point = [0.0, 0.0, 0.0]         # m
normal = [0.0, 0.0, 1.0]        # particles live above

[output]
interval = 0.01                 # s
vtk_interval = 0.05             # s
)toml";
  return text;
}

}  // namespace talus::config
