// Determinism (docs/ARCHITECTURE.md "Determinism", docs/verification.md R7): the same run gives
// the same bytes for any thread count; and contact history is keyed by particle ids, so a
// neighbour rebuild (with the cell-order sort that permutes the particles) in the middle of a
// contact changes nothing at all.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "core/parallel.hpp"
#include "io/config.hpp"
#include "scenario/runner.hpp"
#include "support/dem.hpp"

namespace {

using namespace talus;
using namespace talus::test_support;

// The pour of tests/data/pour.toml (3,100 spheres, periodic in x and y): big enough that the
// threaded loops run over owned particles, ghosts, pairs and walls.
const std::string kPourPath = std::string(TALUS_SOURCE_DIR) + "/tests/data/pour.toml";

struct ThreadsGuard {
  int threads = omp_get_max_threads();
  std::size_t min_items = parallel_min_items();
  ~ThreadsGuard() {
    omp_set_num_threads(threads);
    parallel_min_items() = min_items;
  }
};

TEST(Determinism, SameBytesForAnyThreadCount) {
  // In process with every loop threaded however small (parallel_min_items = 0), 1 and 3 threads;
  // and the talus binary with --threads 2 (default threading threshold). Two threads on a 2-core
  // machine that is busy with other tests make libgomp's spinning barriers crawl, so the binary
  // runs with OMP_WAIT_POLICY=passive; the results may not depend on any of this.
  ThreadsGuard guard;
  parallel_min_items() = 0;
  const auto cfg = config::load_config_file(kPourPath);
  TempDir tmp("determinism");
  std::map<std::string, std::pair<std::string, std::string>> out;
  nlohmann::json summary1;
  for (const int threads : {1, 3}) {
    RunOptions opt;
    opt.out_dir = tmp / fmt::format("t{}", threads);
    opt.threads = threads;
    opt.progress = false;
    const auto summary = run_simulation(cfg, opt);
    EXPECT_EQ(summary["threads"].get<int>(), threads);
    if (threads == 1) summary1 = summary;
    out[fmt::format("{} threads in process", threads)] = {read_text(opt.out_dir / "timeseries.csv"),
                                                          read_text(opt.out_dir / "final_state.csv")};
  }
  {
    const std::string cmd = fmt::format("OMP_WAIT_POLICY=passive '{}' -q run '{}' --threads 2 --out '{}'",
                                        TALUS_BINARY, kPourPath, (tmp / "bin2").string());
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    out["2 threads, talus binary"] = {read_text(tmp / "bin2" / "timeseries.csv"),
                                      read_text(tmp / "bin2" / "final_state.csv")};
  }
  // The run must exercise what it claims to: contacts, rebuilds (with cell sorts), ghosts.
  EXPECT_EQ(summary1["particles"].get<std::size_t>(), 3100u);
  EXPECT_GT(summary1["neighbor_builds"].get<std::size_t>(), 5u);
  const auto& [ts1, final1] = out["1 threads in process"];
  ASSERT_GT(ts1.size(), 500u);
  ASSERT_GT(final1.size(), 3100u * 50);
  {
    // the "contacts" column (5th) of the last row
    const std::string last = ts1.substr(ts1.rfind('\n', ts1.size() - 2) + 1);
    std::size_t pos = 0;
    for (int c = 0; c < 4; ++c) pos = last.find(',', pos) + 1;
    EXPECT_GT(std::stod(last.substr(pos)), 500.0) << last;
  }
  for (const auto& [name, files] : out) {
    EXPECT_TRUE(files.first == ts1) << "timeseries.csv differs: " << name;
    EXPECT_TRUE(files.second == final1) << "final_state.csv differs: " << name;
  }
}

// ---- history across neighbour rebuilds
// -------------------------------------------------------------

constexpr Real kR = 0.004, kRho = 2650, kKn = 1e4;

/// A floor and a side wall y = 0, gravity down x and towards the side wall. Sphere 1 rubs the
/// side wall (friction 0.5), sphere 2 right behind it does not (friction 0), so sphere 2 keeps
/// pushing sphere 1 down the slope: a pair contact and three wall contacts that last the whole
/// run, with slip at the pair contact (sphere 1 spins about z as well). Sphere 3, far behind them,
/// is thrown over them and lands ahead, crossing their cells (cell order runs along x first), so
/// the cell-order sort permutes the particles while the pair is in contact.
Scene corner_train(Real skin) {
  Scene s;
  s.materials = {material("slow", kRho), material("fast", kRho), material("floor"), material("side")};
  s.contacts = {hooke("slow", "slow", kKn, 0.5, 0.4),  hooke("slow", "fast", kKn, 0.5, 0.4),
                hooke("fast", "fast", kKn, 0.5, 0.4),  hooke("slow", "floor", kKn, 0.5, 0.3),
                hooke("fast", "floor", kKn, 0.5, 0.3), hooke("slow", "side", kKn, 0.5, 0.5),
                hooke("fast", "side", kKn, 0.5, 0.0)};
  s.gravity = {2.0, -3.0, -9.0};
  s.box = Box{{-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5}, {false, false, false}};
  s.walls = {Wall::plane("floor", 2, {0, 0, 0}, {0, 0, 1}), Wall::plane("side", 3, {0, 0, 0}, {0, 1, 0})};
  s.settings.dt = hooke_contact_time(kKn, 0.5 * sphere_mass(kR, kRho), 0.5) / 50;
  s.settings.skin = skin;
  s.settings.sort_every = 1;
  // Inserted in an order the first sort changes.
  s.particles = {sphere(3, {-0.1, kR, kR}, kR, kRho, 1, {1.0, 0, 1.5}),
                 sphere(2, {-2 * kR, kR, kR}, kR, kRho, 1), sphere(1, {0, kR, kR}, kR, kRho, 0)};
  return s;
}

struct Snapshot {
  Vec3 x, v, w, f, t;
};

std::map<std::uint32_t, Snapshot> snapshot(const System& sys) {
  std::map<std::uint32_t, Snapshot> m;
  const ParticleStore& ps = sys.particles();
  for (std::size_t i = 0; i < ps.n_owned(); ++i)
    m[ps.id[i].value] = {ps.x[i], ps.v[i], ps.omega[i], ps.f[i], ps.torque[i]};
  return m;
}

std::vector<std::uint32_t> id_order(const System& sys) {
  std::vector<std::uint32_t> ids;
  for (std::size_t i = 0; i < sys.particles().n_owned(); ++i) ids.push_back(sys.particles().id[i].value);
  return ids;
}

TEST(Determinism, HistorySurvivesRebuildsAndSortsBitwise) {
  // Reference: a skin larger than any displacement, so the lists are built once and the history
  // never moves. Test: a small skin (rebuilds as the spheres move) plus a rebuild requested every
  // 997 steps; every rebuild re-sorts in cell order.
  auto ref = corner_train(1.0).build();
  auto sys = corner_train(0.3 * kR).build();
  const auto n = static_cast<std::int64_t>(std::llround(0.25 / sys->dt()));
  std::int64_t permuting_rebuilds = 0, pair_steps = 0, mismatches = 0, slipping_steps = 0;
  std::size_t requested = 0;
  for (std::int64_t k = 1; k <= n; ++k) {
    if (k % 997 == 0) {
      sys->request_rebuild();
      ++requested;
    }
    const auto before = id_order(*sys);
    const std::size_t builds = sys->n_builds();
    ref->step();
    sys->step();
    if (sys->n_builds() != builds && id_order(*sys) != before && sys->pair_contacts() == 1)
      ++permuting_rebuilds;
    if (ref->pair_contacts() == 1) ++pair_steps;
    const auto a = snapshot(*ref), b = snapshot(*sys);
    for (const auto& [id, s] : a) {
      const Snapshot& q = b.at(id);
      if (!(s.x == q.x && s.v == q.v && s.w == q.w && s.f == q.f && s.t == q.t)) {
        if (mismatches++ == 0)
          ADD_FAILURE() << "step " << k << ": particle " << id << " differs after a rebuild (x "
                        << s.x.x - q.x.x << ", " << s.x.y - q.x.y << ", " << s.x.z - q.x.z << ")";
      }
    }
    // the pair contact slips: relative velocity of the contact points along the tangent plane
    const ParticleStore& ps = ref->particles();
    const std::size_t i1 = index_of(ps, 1), i2 = index_of(ps, 2);
    const Vec3 nrm = (ps.x[i1] - ps.x[i2]) / norm(ps.x[i1] - ps.x[i2]);
    const Vec3 vrel = ps.v[i1] - ps.v[i2] - cross(ps.omega[i1] * kR + ps.omega[i2] * kR, nrm);
    if (norm(vrel - nrm * dot(vrel, nrm)) > 1e-3) ++slipping_steps;
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(ref->n_builds(), 1u) << "the reference never rebuilds";
  EXPECT_GT(sys->n_builds(), requested + 10) << "rebuilds from motion as well as requested";
  EXPECT_GE(pair_steps, n - 10) << "spheres 1 and 2 stay in contact throughout (from the first steps)";
  EXPECT_GT(permuting_rebuilds, 0) << "a rebuild during the contact permuted the particles";
  EXPECT_GT(slipping_steps, n / 10) << "the pair contact slips (history at the Coulomb limit)";
  EXPECT_GT(snapshot(*ref).at(1).x.x, 0.01) << "the pair rolled down the slope";
}

}  // namespace
