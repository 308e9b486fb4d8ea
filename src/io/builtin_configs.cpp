#include "io/builtin_configs.hpp"

namespace talus::config {

// Keep identical to examples/quick_look.toml (tests/io/test_config.cpp checks it): edit the
// example, then paste it between the delimiters.
std::string_view builtin_quick_look_config() {
  static constexpr std::string_view text =
      R"toml(# talus built-in case: a quick look at run A90-L07-H07 of Ng et al. (2017), dry sand
# down a 26 degree flume into a 100 mm barrier with a 70 mm orthogonal deflector.
#
# The paper's geometry and hopper (0.3 m^2 of side area, as 0.02 m^3 over 0.2/3 m), with coarser,
# softer grains so it runs in a few minutes on 2 cores: diameter 16 mm instead of 8 mm, a periodic
# width of 3 diameters (0.048 m instead of 0.2/3 m), so 4,000 spheres hold about the paper's solid
# volume per metre of width (45,000 of 8 mm over 0.2/3 m); normal stiffness 1e6 N/m instead of
# 1e8 N/m, time step 5e-6 s instead of 5e-7 s; 1 s of flow after impact instead of 2 s. Friction, rolling
# resistance, restitution and density are the paper's. The full-resolution case is
# examples/ng2017/angle_A90-L07-H07.toml.
# `talus run` without a file runs this text (src/io/builtin_configs.cpp holds the same text).
# Every key is described in docs/config.md and docs/flume.md.

[simulation]
time_step = 5.0e-6              # s (contact time about 1.6e-4 s)
seed = 2017

[[material]]
name = "sand"
density = 2650.0                # kg/m^3

[[material]]
name = "wall"                   # channel, hopper, gate, barrier and deflector

[[contact]]
materials = ["sand", "sand"]
normal = "hooke"
normal_stiffness = 1.0e6        # N/m (paper: 1e8)
tangential_stiffness = 1.0e6    # N/m
restitution = 0.5
friction = 0.7002               # tan 35 deg
rolling = "cdt"
rolling_friction = 0.7

[[contact]]
materials = ["sand", "wall"]
normal = "hooke"
normal_stiffness = 1.0e6
tangential_stiffness = 1.0e6
restitution = 0.5
friction = 0.4163               # tan 22.6 deg
rolling = "cdt"
rolling_friction = 0.7

[flume]
material = "sand"
wall_material = "wall"
particles = 4000
radius = 0.008                  # m
slope_deg = 26.0
gravity = 9.8                   # m/s^2
width = 0.048                   # m, periodic
hopper_length = 0.5             # m; hopper_volume defaults to 0.3 m^2 x width
gate_to_barrier = 0.8           # m
channel_after_barrier = 1.0     # m
barrier_height = 0.1            # m, B
deflector_angle_deg = 90.0      # orthogonal plate
deflector_length = 0.07         # m, l (L = 70 mm, R_c = 65.9 mm)
fill_solid_fraction = 0.35
fill_friction = 0.1             # denser pour (docs/flume.md: full friction settles near 1400 kg/m^3)
fill_rolling_friction = 0.0
settle_ke_per_particle = 2.0e-7 # J (rms speed about 8 mm/s for these grains)
tilt_duration = 0.2             # s
tilt_hold = 0.1                 # s
run_after_impact = 1.0          # s
deadzone_times = [0.56, 1.2]    # s after gate removal (paper Fig. 8: 0.56 s and 1.7 s)
picture_times = [0.2, 0.4, 0.56, 1.0]

[output]
interval = 0.01                 # s
)toml";
  return text;
}

}  // namespace talus::config
