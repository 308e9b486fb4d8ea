// System::save_state / resume: a system that resumes from a saved state continues exactly as the
// one that saved it, and a state that does not fit its configuration is refused with why.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "core/system.hpp"
#include "io/config.hpp"
#include "scenario/build.hpp"

namespace talus {
namespace {

std::unique_ptr<System> built_pour(const std::vector<std::string>& sets = {}) {
  const std::string path = std::string(TALUS_SOURCE_DIR) + "/tests/data/pour.toml";
  return std::move(build_system(config::load_config_file(path, sets)).system);
}

std::size_t differing(const ParticleStore& a, const ParticleStore& b) {
  if (a.n_owned() != b.n_owned()) return std::max(a.n_owned(), b.n_owned());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.n_owned(); ++i)
    if (!(a.id[i] == b.id[i] && a.x[i] == b.x[i] && a.v[i] == b.v[i] && a.omega[i] == b.omega[i] &&
          a.f[i] == b.f[i] && a.torque[i] == b.torque[i]))
      ++differ;
  return differ;
}

TEST(SystemState, ResumedRunHasTheSameBits) {
  auto a = built_pour();
  a->setup();
  a->advance(150);
  BinaryWriter w;
  a->save_state(w);
  const std::string saved = w.finish();
  // The gate of a flume is removed at a time decided while running: the lifetime travels too.
  a->advance(100);
  const std::size_t builds_before = a->n_builds();
  a->set_wall_lifetime(0, -1e30, a->time() + 20 * a->dt());
  a->advance(40);

  auto b = built_pour();
  BinaryReader r(saved, "<memory>");
  b->resume(r);
  EXPECT_EQ(b->step_count(), 150);
  b->advance(100);
  EXPECT_EQ(b->n_builds(), builds_before);
  b->set_wall_lifetime(0, -1e30, b->time() + 20 * b->dt());
  b->advance(40);
  EXPECT_GT(builds_before, 3u) << "the run must rebuild its lists on the way";
  EXPECT_EQ(a->removed_count(), b->removed_count());
  EXPECT_EQ(a->n_builds(), b->n_builds());
  EXPECT_EQ(differing(a->particles(), b->particles()), 0u);
  EXPECT_EQ(a->kinetic_energy().translational, b->kinetic_energy().translational);
  EXPECT_EQ(a->pair_contacts(), b->pair_contacts());
}

TEST(SystemState, RefusesAnotherTimeStep) {
  auto a = built_pour();
  a->setup();
  BinaryWriter w;
  a->save_state(w);
  const std::string saved = w.finish();
  auto b = built_pour({"simulation.time_step=2e-6"});
  BinaryReader r(saved, "ck.bin");
  try {
    b->resume(r);
    FAIL() << "a checkpoint with another time step was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("time step"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ck.bin"), std::string::npos) << e.what();
  }
}

TEST(SystemState, RefusesTruncatedAndForeignFiles) {
  auto a = built_pour();
  a->setup();
  BinaryWriter w;
  a->save_state(w);
  const std::string saved = w.finish();
  const std::string& bytes = saved;
  BinaryReader r1(bytes.substr(0, bytes.size() / 2), "cut.bin");
  EXPECT_THROW(built_pour()->resume(r1), InputError);
  try {
    BinaryReader r2("time_s,step\n0,0\n", "foreign.bin");
    FAIL() << "a CSV file was accepted as a checkpoint";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a talus checkpoint"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace talus
