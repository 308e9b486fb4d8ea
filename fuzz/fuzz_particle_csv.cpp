// Fuzz target: the particle CSV reader (io::parse_particles_csv, which read_particles_csv and the
// report's final_state.csv use). What it accepts must be what its header promises: finite
// values, radius > 0, ids unique and at most kMaxCsvParticleId.
#include <cmath>
#include <set>

#include "core/error.hpp"
#include "fuzz_common.hpp"
#include "io/particle_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<talus::io::CsvParticle> ps;
  try {
    ps = talus::io::parse_particles_csv(talus::fuzz::as_text(data, size), "fuzz.csv");
  } catch (const talus::InputError& e) {
    talus::fuzz::refused(e);
    return 0;
  }
  std::set<std::uint32_t> ids;
  for (const auto& p : ps) {
    if (!(p.radius > 0) || !std::isfinite(p.radius) || !talus::is_finite(p.position) ||
        !talus::is_finite(p.velocity) || !talus::is_finite(p.angular_velocity))
      talus::fuzz::broken("a particle with a non-finite value or radius <= 0");
    if (p.id.value > talus::io::kMaxCsvParticleId || !ids.insert(p.id.value).second)
      talus::fuzz::broken("an id above the limit, or twice");
  }
  return 0;
}
