// Particle insertion through the configuration: random (count, solid fraction, polydisperse),
// lattice (dense), CSV file; and the errors for an insert that cannot be met and for a file
// particle through a wall.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>
#include <string>

#include "core/error.hpp"
#include "io/config.hpp"
#include "io/particle_csv.hpp"
#include "scenario/build.hpp"
#include "support/configs.hpp"
#include "support/dem.hpp"
#include "support/refusal.hpp"

namespace {

using namespace talus;
using namespace talus::test_support;

/// A config with a 10 cm box (floor plane at z = 0), one particle material "grain", and `inserts`.
std::string config_with(std::vector<toml::Table> inserts) {
  toml::Config c = toml::granular();
  c.set("simulation.duration", 0.01).domain({0, 0, -0.01}, {0.1, 0.1, 0.1});
  c.add(toml::plane_wall("floor", "steel"));
  for (auto& t : inserts) c.add(std::move(t));
  return c.text();
}

std::vector<ParticleInit> inserted(const std::string& text, const std::string& base_dir = ".") {
  const auto cfg = config::load_config_string(text, "<insert test>", base_dir);
  auto built = build_system(cfg);
  const ParticleStore& ps = built.system->particles();
  std::vector<ParticleInit> out;
  for (std::size_t i = 0; i < ps.n_owned(); ++i) {
    ParticleInit p;
    p.id = ps.id[i];
    p.position = ps.x[i];
    p.velocity = ps.v[i];
    p.radius = ps.radius[i];
    out.push_back(p);
  }
  return out;
}

/// Expects building `text` to fail with a ConfigError whose message holds each of `parts`.
void expect_refused(const std::string& text, std::initializer_list<std::string_view> parts,
                    const std::string& base_dir = ".") {
  talus::test_support::expect_refused<ConfigError>([&] { inserted(text, base_dir); }, parts,
                                                   "expected ConfigError");
}

/// Smallest gap |x_i - x_j| - r_i - r_j over all pairs (negative: an overlap), m.
Real min_gap(const std::vector<ParticleInit>& ps) {
  Real gap = std::numeric_limits<Real>::infinity();
  for (std::size_t i = 0; i < ps.size(); ++i)
    for (std::size_t j = i + 1; j < ps.size(); ++j)
      gap = std::min(gap, norm(ps[i].position - ps[j].position) - ps[i].radius - ps[j].radius);
  return gap;
}

Real volume(const std::vector<ParticleInit>& ps) {
  Real v = 0;
  for (const auto& p : ps) v += 4.0 / 3.0 * std::numbers::pi * p.radius * p.radius * p.radius;
  return v;
}

void expect_inside(const std::vector<ParticleInit>& ps, const Vec3& lo, const Vec3& hi) {
  for (const auto& p : ps)
    for (int a = 0; a < 3; ++a) {
      ASSERT_GE(p.position[a] - p.radius, lo[a] - 1e-15) << "particle " << p.id.value << " axis " << a;
      ASSERT_LE(p.position[a] + p.radius, hi[a] + 1e-15) << "particle " << p.id.value << " axis " << a;
    }
}

TEST(Insertion, RandomCountReachedWithoutOverlaps) {
  // 900 spheres of 2 mm in (5 cm)^3: solid fraction 0.24.
  const auto ps =
      inserted(config_with({toml::insert("cloud", "random", "grain", {0.02, 0.02, 0.02}, {0.07, 0.07, 0.07})
                                .set("count", 900)
                                .set("radius", 0.002)
                                .set("velocity", Vec3{0.1, -0.2, 0.3})}));
  ASSERT_EQ(ps.size(), 900u);
  EXPECT_GE(min_gap(ps), 0.0);
  expect_inside(ps, {0.02, 0.02, 0.02}, {0.07, 0.07, 0.07});
  std::set<std::uint32_t> ids;
  for (const auto& p : ps) {
    ids.insert(p.id.value);
    EXPECT_EQ(p.velocity, (Vec3{0.1, -0.2, 0.3}));
  }
  EXPECT_EQ(ids.size(), 900u) << "unique ids";
}

TEST(Insertion, RandomSolidFractionAndPolydisperseRadii) {
  const Vec3 lo{0.0, 0.0, 0.0}, hi{0.06, 0.06, 0.05};
  const Real box = 0.06 * 0.06 * 0.05;
  {
    // Monodisperse: N = round(phi V / v), so phi is met to half a sphere's volume.
    const auto ps = inserted(config_with(
        {toml::insert("mono", "random", "grain", lo, hi).set("solid_fraction", 0.25).set("radius", 0.0015)}));
    const Real v1 = 4.0 / 3.0 * std::numbers::pi * 0.0015 * 0.0015 * 0.0015;
    expect_abs("random insert: solid fraction 0.25 (monodisperse)", volume(ps) / box, 0.25, 0.5 * v1 / box);
    EXPECT_GE(min_gap(ps), 0.0);
    expect_inside(ps, lo, hi);
    for (const auto& p : ps) EXPECT_GE(p.position.z, p.radius) << "clear of the floor";
  }
  {
    // Polydisperse, radii uniform in [1, 2] mm: N = round(phi V / <v>); the drawn volume scatters
    // by cv(r^3) / sqrt(N) = 0.54 / sqrt(N) (1.6 % here): 5 % is three sigma.
    const auto ps = inserted(config_with({toml::insert("poly", "random", "grain", lo, hi)
                                              .set("solid_fraction", 0.2)
                                              .set("radius_min", 0.001)
                                              .set("radius_max", 0.002)
                                              .set("seed", 3)}));
    ASSERT_GT(ps.size(), 1000u);
    expect_rel("random insert: solid fraction 0.2 (polydisperse)", volume(ps) / box, 0.2, 0.05);
    EXPECT_GE(min_gap(ps), 0.0);
    expect_inside(ps, lo, hi);
    Real rmin = 1, rmax = 0, rsum = 0;
    for (const auto& p : ps) {
      rmin = std::min(rmin, p.radius);
      rmax = std::max(rmax, p.radius);
      rsum += p.radius;
    }
    EXPECT_GE(rmin, 0.001);
    EXPECT_LE(rmax, 0.002);
    EXPECT_LT(rmin, 0.00102) << "the draw covers the range";
    EXPECT_GT(rmax, 0.00198);
    // mean of U[1, 2] mm is 1.5 mm, sigma of the mean 0.29 mm / sqrt(N)
    const Real n = static_cast<Real>(ps.size());
    expect_abs("random insert: mean radius (m)", rsum / n, 0.0015, 4 * 0.000289 / std::sqrt(n));
  }
}

TEST(Insertion, LatticeIsDenseAndNonOverlapping) {
  // FCC at the default spacing a = 2 sqrt(2) 1.02 R: phi = 4 (4/3 pi R^3) / a^3 = 0.698.
  const Real r = 0.002;
  const auto ps = inserted(config_with({toml::insert("bed", "lattice", "grain", {0, 0, 0}, {0.04, 0.04, 0.1})
                                            .set("count", 2000)
                                            .set("radius", r)}));
  ASSERT_EQ(ps.size(), 2000u);
  EXPECT_GE(min_gap(ps), 0.0);
  expect_inside(ps, {0, 0, 0}, {0.04, 0.04, 0.1});
  // Solid fraction inside a box of whole lattice cells away from the region's faces: the sites
  // start at lo + R, the box starts a quarter cell before the second cell, n cells wide.
  const Real a = 2 * std::numbers::sqrt2 * 1.02 * r;
  const int nc = 4;
  const Vec3 b0 = Vec3{r, r, r} + Vec3{a, a, a} * 0.75;
  const Vec3 b1 = b0 + Vec3{a, a, a} * nc;
  std::size_t inside = 0;
  for (const auto& p : ps) {
    bool in = true;
    for (int ax = 0; ax < 3; ++ax) in = in && p.position[ax] >= b0[ax] && p.position[ax] < b1[ax];
    inside += in ? 1 : 0;
  }
  EXPECT_EQ(inside, 4u * nc * nc * nc) << "four sites per cell";
  const Real phi = static_cast<Real>(inside) * 4.0 / 3.0 * std::numbers::pi * r * r * r / std::pow(nc * a, 3);
  EXPECT_GT(phi, 0.55);
  expect_rel("lattice insert: local solid fraction", phi,
             4 * 4.0 / 3.0 * std::numbers::pi * r * r * r / (a * a * a), 1e-12);
  // Filled from the floor up: 2000 spheres at phi = 0.698 over 4 cm x 4 cm need 6.0 cm.
  Real zmin = 1, ztop = 0;
  for (const auto& p : ps) {
    zmin = std::min(zmin, p.position.z);
    ztop = std::max(ztop, p.position.z);
  }
  EXPECT_LT(zmin, r + 0.1 * r) << "the lowest layer sits on the region's floor";
  EXPECT_LT(ztop, 0.07) << "the count occupies the lowest layers, not the whole region";
}

TEST(Insertion, CsvFileOfTheBenchmarkBed) {
  const std::filesystem::path csv = std::filesystem::path(TALUS_SOURCE_DIR) / "bench" / "start.csv";
  ASSERT_TRUE(std::filesystem::exists(csv)) << csv << " is missing from this checkout";
  toml::Config c = toml::granular({.grain = "sand", .wall = "base", .kn = 1e8});
  c.set("simulation.duration", 0.01)
      .domain({0, 0, -0.002}, {0.6, 0.0667, 0.4}, {true, true, false})
      .add(toml::file_insert("bed", "sand", csv.lexically_normal().string()))
      .add(toml::plane_wall("base", "base"));
  const auto ps = inserted(c.text());
  const auto file = io::read_particles_csv(csv);
  ASSERT_EQ(ps.size(), 7166u);
  ASSERT_EQ(file.size(), 7166u);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ASSERT_EQ(ps[i].id, file[i].id);
    ASSERT_EQ(ps[i].position, file[i].position);
    ASSERT_EQ(ps[i].velocity, file[i].velocity);
    ASSERT_EQ(ps[i].radius, file[i].radius);
  }
}

TEST(Insertion, InsertThatCannotFitNamesTheInsert) {
  // 500 spheres of 5 mm cannot go into (5 cm)^3 (solid fraction 2.1).
  expect_refused(config_with({toml::insert("crowd", "random", "grain", {0, 0, 0}, {0.05, 0.05, 0.05})
                                  .set("count", 500)
                                  .set("radius", 0.005)}),
                 {"[insert.crowd]", "asks for 500 particles"});
  expect_refused(config_with({toml::insert("stack", "lattice", "grain", {0, 0, 0}, {0.05, 0.05, 0.05})
                                  .set("count", 2000)
                                  .set("radius", 0.004)}),
                 {"[insert.stack]", "of the 2000 particles"});
}

TEST(Insertion, FileParticleThroughAWallNamesParticleAndWall) {
  TempDir tmp("insert_wall");
  write_text(tmp / "bed.csv",
             "id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s\n"
             "1,0.01,0.01,0.005,0.004,0,0,0\n"
             "17,0.03,0.01,0.001,0.004,0,0,0\n"
             "3,0.05,0.01,0.02,0.004,0,0,0\n");
  const std::string text = config_with({toml::file_insert("bed", "grain", "bed.csv")});
  expect_refused(text, {"[insert.bed]", "particle id 17", "wall 'floor'"}, tmp.path().string());
  // The same file with the particle resting on the floor (overlap by the static deflection) loads.
  write_text(tmp / "bed.csv",
             "id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s\n"
             "1,0.01,0.01,0.005,0.004,0,0,0\n"
             "17,0.03,0.01,0.00399,0.004,0,0,0\n");
  EXPECT_EQ(inserted(text, tmp.path().string()).size(), 2u);
}

}  // namespace
