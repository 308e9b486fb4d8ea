// System::advance(k) fuses the half-kicks of neighbouring steps: it must give exactly the
// trajectory of k calls to step().
#include <gtest/gtest.h>

#include <string>

#include "engine/system.hpp"
#include "io/config.hpp"
#include "scenario/build.hpp"

namespace talus {
namespace {

std::unique_ptr<System> pour() {
  const std::string path = std::string(TALUS_SOURCE_DIR) + "/tests/data/pour.toml";
  auto built = build_system(config::load_config_file(path));
  built.system->setup();
  return std::move(built.system);
}

TEST(SystemAdvance, SameBitsAsSingleSteps) {
  auto a = pour(), b = pour();
  for (int s = 0; s < 300; ++s) a->step();
  for (const int chunk : {1, 7, 50, 242}) b->advance(chunk);
  ASSERT_EQ(a->step_count(), 300);
  ASSERT_EQ(b->step_count(), 300);
  EXPECT_GT(a->n_builds(), 2u) << "the run must rebuild its lists on the way";
  const ParticleStore &pa = a->particles(), &pb = b->particles();
  ASSERT_EQ(pa.n_owned(), pb.n_owned());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < pa.n_owned(); ++i)
    if (!(pa.id[i] == pb.id[i] && pa.x[i] == pb.x[i] && pa.v[i] == pb.v[i] && pa.omega[i] == pb.omega[i] &&
          pa.f[i] == pb.f[i]))
      ++differ;
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(a->kinetic_energy().translational, b->kinetic_energy().translational);
}

TEST(SystemAdvance, ZeroStepsChangeNothing) {
  auto a = pour();
  const Vec3 v0 = a->particles().v[0];
  a->advance(0);
  EXPECT_EQ(a->step_count(), 0);
  EXPECT_EQ(a->particles().v[0], v0);
}

}  // namespace
}  // namespace talus
