// System::save_state / resume: a system that resumes from a saved state continues exactly as the
// one that saved it, and a state that does not fit its configuration is refused with why.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "engine/system.hpp"
#include "io/config.hpp"
#include "scenario/build.hpp"
#include "support/refusal.hpp"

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

// The skin test and the travel bound's margins are the last build's, from its positions: a resumed
// system keeps them, not ones from the positions it resumes with (which would move the limit of
// the skin test and so, for a sphere just at it, the step of the next rebuild).
TEST(SystemState, ResumeKeepsTheMarginsOfTheLastBuild) {
  auto a = built_pour();
  a->setup();
  a->advance(150);
  const ParticleStore& ps = a->particles();
  // (skin_limit2 depends on the extent and the skin only)
  const TravelMargins now =
      travel_margins(std::span<const Vec3>(ps.x.data(), ps.x.size()), a->settings().skin, 0);
  ASSERT_NE(now.skin_limit2, a->margins().skin_limit2)
      << "the test needs positions whose extent has changed since the last build";
  BinaryWriter w;
  a->save_state(w);
  const std::string saved = w.finish();
  auto b = built_pour();
  BinaryReader r(saved, "<memory>");
  b->resume(r);
  EXPECT_EQ(b->margins().drift, a->margins().drift);
  EXPECT_EQ(b->margins().skin_limit2, a->margins().skin_limit2);
  EXPECT_EQ(b->margins().recheck, a->margins().recheck);
}

TEST(SystemState, RefusesAnotherTimeStep) {
  auto a = built_pour();
  a->setup();
  BinaryWriter w;
  a->save_state(w);
  const std::string saved = w.finish();
  auto b = built_pour({"simulation.time_step=2e-6"});
  BinaryReader r(saved, "ck.bin");
  talus::test_support::expect_refused<Error>([&] { b->resume(r); }, {"time step", "ck.bin"},
                                             "a checkpoint with another time step was accepted");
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
  talus::test_support::expect_refused<InputError>(
      [] { BinaryReader r2("time_s,step\n0,0\n", "foreign.bin"); }, {"not a talus checkpoint"},
      "a CSV file was accepted as a checkpoint");
}

// Found by fuzz_checkpoint: a checkpoint whose particle id had one bit flipped (to 2^31) was
// accepted, and the first rebuild sized the saved contact histories by the largest id
// (PairList::save_history: 16 GB, the fuzzer's 10 s timeout while filling them). Ids are
// checked on loading now: at most kMaxParticleId, each once.
TEST(SystemState, RefusesIdsThatAreHugeOrTwice) {
  auto a = built_pour();
  a->setup();
  ASSERT_GT(a->particles().n_ghost(), 0u);
  auto saved_with = [&](auto&& edit) {
    ParticleStore& ps = a->particles();
    const ParticleStore kept = ps;
    edit(ps);
    BinaryWriter w;
    a->save_state(w);
    ps = kept;
    return w.finish();
  };
  auto refusal = [&](const std::string& bytes) {
    try {
      BinaryReader r(bytes, "ck.bin");
      built_pour()->resume(r);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    ADD_FAILURE() << "accepted";
    return std::string();
  };
  const std::string huge = refusal(saved_with([](ParticleStore& ps) { ps.id[0].value = 1u << 31; }));
  EXPECT_NE(huge.find("ck.bin"), std::string::npos) << huge;
  EXPECT_NE(huge.find("id 2147483648 (expected at most 16777215)"), std::string::npos) << huge;
  const std::string twice = refusal(saved_with([](ParticleStore& ps) { ps.id[1] = ps.id[0]; }));
  EXPECT_NE(twice.find("two particles have id"), std::string::npos) << twice;
}

// A state saved while a rebuild is pending (a wall's lifetime changed, particles added) keeps no
// lists of its last build to make again: the resumed system's next step builds, with the saved
// histories put back, as the one that saved it does.
TEST(SystemState, ResumesAStateWhoseNextStepRebuilds) {
  auto a = built_pour();
  a->setup();
  a->advance(120);
  a->set_wall_lifetime(0, -1e30, a->time() + 30 * a->dt());
  BinaryWriter w;
  a->save_state(w);
  const std::string saved = w.finish();
  const std::size_t builds = a->n_builds();
  a->advance(60);
  EXPECT_GT(a->n_builds(), builds);

  auto b = built_pour();
  BinaryReader r(saved, "<memory>");
  b->resume(r);
  b->advance(60);
  EXPECT_EQ(a->n_builds(), b->n_builds());
  EXPECT_EQ(differing(a->particles(), b->particles()), 0u);
  EXPECT_EQ(a->pair_contacts(), b->pair_contacts());
}

}  // namespace
}  // namespace talus
