// The order particles come in must not change a bit of the run: the cell sort orders them by
// cell and, within a cell, by id (CellGrid::sort_cells_by_id), so the particles' order in memory,
// and with it every force sum's order (the pair list's rows and pairs, the j sides), is a function
// of their positions and ids; totals (energy, wall forces, mass) are summed in id order
// (ParticleStore::by_id). Here the same pour starts from three storage orders, re-sorted at every
// build (and from two, every third), and every particle's state, force and torque, the energy and
// the wall force agree to the bit, particle by particle (matched by id). Between sorts the
// particles keep the last sort's order, so a run's bits depend on sort_every as well; with
// sort_every = 0 (never sorted) they keep the order they came in, and the sums follow it.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <initializer_list>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "engine/system.hpp"
#include "io/config.hpp"
#include "scenario/build.hpp"

namespace talus {
namespace {

enum class Start { as_built, reversed, shuffled };

std::unique_ptr<System> pour(int sort_every, Start start) {
  const std::string path = std::string(TALUS_SOURCE_DIR) + "/tests/data/pour.toml";
  auto built =
      build_system(config::load_config_file(path, {fmt::format("neighbor.sort_every={}", sort_every)}));
  ParticleStore& ps = built.system->particles();
  std::vector<std::uint32_t> perm(ps.n_owned());
  std::iota(perm.begin(), perm.end(), 0u);
  if (start == Start::reversed) std::reverse(perm.begin(), perm.end());
  if (start == Start::shuffled) std::shuffle(perm.begin(), perm.end(), std::mt19937(7));
  ps.permute_owned(perm);
  return std::move(built.system);  // set up by the caller, after it has seen the order
}

// The indices of `ps` by id (ids are 1..n in the pour).
std::vector<std::size_t> index_by_id(const ParticleStore& ps) {
  std::vector<std::size_t> at(ps.n_owned() + 1, 0);
  for (std::size_t i = 0; i < ps.n_owned(); ++i) at.at(ps.id[i].value) = i;
  return at;
}

// How many particles differ in any bit of position, velocity, spin, force or torque.
std::size_t differing(const ParticleStore& a, const ParticleStore& b) {
  if (a.n_owned() != b.n_owned()) return std::max(a.n_owned(), b.n_owned());
  const auto ia = index_by_id(a), ib = index_by_id(b);
  std::size_t differ = 0;
  for (std::size_t id = 1; id < ia.size(); ++id) {
    const std::size_t i = ia[id], k = ib[id];
    if (!(a.x[i] == b.x[k] && a.v[i] == b.v[k] && a.omega[i] == b.omega[k] && a.f[i] == b.f[k] &&
          a.torque[i] == b.torque[k]))
      ++differ;
  }
  return differ;
}

// The same pour at one sort interval from the order it was built in and from `others`: the same
// bits, particle by particle.
void expect_same_bits_from_every_start(int sort_every, std::initializer_list<Start> others) {
  auto ref = pour(sort_every, Start::as_built);
  std::vector<std::unique_ptr<System>> runs;
  for (const Start start : others) {
    runs.push_back(pour(sort_every, start));
    // They start stored differently (a sort that kept the order it was given would leave them
    // so, and their sums in different orders).
    ASSERT_NE(ref->particles().id[0], runs.back()->particles().id[0]);
  }
  ref->setup();
  ref->advance(300);
  ASSERT_GT(ref->n_builds(), 2u) << "the run must rebuild its lists on the way";
  ASSERT_GT(ref->pair_contacts(), 300u) << "the bed must be in contact for the sums to have many terms";
  for (const auto& s : runs) {
    s->setup();
    s->advance(300);
    EXPECT_EQ(differing(ref->particles(), s->particles()), 0u) << "sort_every = " << sort_every;
    EXPECT_EQ(ref->pair_contacts(), s->pair_contacts());
    EXPECT_EQ(ref->wall_contacts(), s->wall_contacts());
    EXPECT_EQ(ref->kinetic_energy().translational, s->kinetic_energy().translational);
    EXPECT_EQ(ref->kinetic_energy().rotational, s->kinetic_energy().rotational);
    EXPECT_EQ(ref->wall_force(), s->wall_force());
    EXPECT_EQ(ref->particles().owned_mass(), s->particles().owned_mass());
  }
}

TEST(SystemLayout, SameBitsWhateverTheOrderTheParticlesCameIn) {
  expect_same_bits_from_every_start(1, {Start::reversed, Start::shuffled});
  expect_same_bits_from_every_start(3, {Start::shuffled});
}

TEST(SystemLayout, ByIdListsTheOwnedParticlesInIncreasingId) {
  auto s = pour(0, Start::shuffled);  // never sorted: the shuffled order
  const ParticleStore& ps = s->particles();
  const std::vector<std::uint32_t> order = ps.by_id();
  ASSERT_EQ(order.size(), ps.n_owned());
  for (std::size_t k = 0; k + 1 < order.size(); ++k) EXPECT_LT(ps.id[order[k]], ps.id[order[k + 1]]);
}

}  // namespace
}  // namespace talus
