// The flume's measurements on arranged particles: regions, flow depth, front, mass ledger
// (removal classification, crossings over the crest), deadzone surface and bulk density.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "analysis/deadzone.hpp"
#include "analysis/front.hpp"
#include "analysis/overflow.hpp"
#include "analysis/regions.hpp"
#include "core/particle_store.hpp"
#include "core/sphere.hpp"
#include "support/dem.hpp"

namespace {

using namespace talus;
using namespace talus::analysis;

constexpr Real kRho = 2650;

void add(ParticleStore& ps, std::uint32_t id, Vec3 x, Vec3 v = {}, Real r = 0.004) {
  ps.add(test_support::sphere(id, x, r, kRho, 0, v));
}

/// A simple cubic block of spheres touching (spacing 2r): nx x ny x nz from (x0, 0, 0).
ParticleStore cubic_block(int nx, int ny, int nz, Real r, Real x0 = 0, Vec3 v = {}) {
  ParticleStore ps;
  std::uint32_t id = 1;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        add(ps, id++, {x0 + (2 * i + 1) * r, (2 * j + 1) * r, (2 * k + 1) * r}, v, r);
  return ps;
}

TEST(Regions, TiltedSlabHoldsWhatLiesBetweenItsPlanes) {
  // A slab upstream of a vertical barrier on a 26 degree channel: normal (cos, 0, sin).
  const Real t = 26 * std::numbers::pi / 180;
  const Slab u{{1.0, 0, 0}, {std::cos(t), 0, std::sin(t)}, -0.04, 0.0};
  EXPECT_NEAR(u.x_extent(), 0.04 / std::cos(t), 1e-15);
  EXPECT_NEAR(u.x_min_on_base(), 1.0 - 0.04 / std::cos(t), 1e-15);
  EXPECT_TRUE(u.contains({0.98, 0.01, 0.0}));
  EXPECT_FALSE(u.contains({1.001, 0.01, 0.0}));
  // Higher up the barrier leans upstream: at z = 0.1 the slab ends at x = 1 - 0.1 tan(theta).
  EXPECT_TRUE(u.contains({1.0 - 0.1 * std::tan(t) - 0.001, 0, 0.1}));
  EXPECT_FALSE(u.contains({1.0 - 0.1 * std::tan(t) + 0.001, 0, 0.1}));
}

TEST(Regions, StatsSumEnergyAndSpeeds) {
  ParticleStore ps;
  add(ps, 1, {0.5, 0, 0.01}, {1, 0, 0});
  add(ps, 2, {0.5, 0, 0.02}, {0, 0, 3});
  add(ps, 3, {2.0, 0, 0.01}, {5, 0, 0});  // outside
  const Slab s{{0.4, 0, 0}, {1, 0, 0}, 0.0, 0.2};
  const RegionStats r = region_stats(ps, s);
  const Real m = talus::sphere_mass(0.004, kRho);
  EXPECT_EQ(r.count, 2u);
  EXPECT_NEAR(r.ke_translational, 0.5 * m * (1 + 9), 1e-15);
  EXPECT_DOUBLE_EQ(r.mean_speed, 2.0);
  EXPECT_DOUBLE_EQ(r.max_speed, 3.0);
}

TEST(FlowDepth, CubicBedIsAsDeepAsItsLayers) {
  // 5 layers of a simple cubic packing (solid fraction pi/6 = 0.52 in each layer of height 2r).
  const Real r = 0.004;
  const ParticleStore ps = cubic_block(10, 4, 5, r);
  const Slab s{{0.0, 0, 0}, {1, 0, 0}, 0.0, 20 * r};
  EXPECT_NEAR(flow_depth(ps, s, 8 * r, 2 * r, 0.2), 5 * 2 * r, 1e-12);
  // A threshold above pi/6: not even the first layer is dense enough.
  EXPECT_EQ(flow_depth(ps, s, 8 * r, 2 * r, 0.6), 0.0);
}

TEST(FlowStation, DepthAveragedVelocityOfALinearProfile) {
  // 5 layers of a simple cubic packing moving as a simple shear, v_x = c z: the depth average
  // (1/h) int_0^h v_x dz of the layer centres z_k = (2k + 1) r is c (5 r); a grain above the
  // surface (saltating, too sparse to count as flow) and one outside the station do not count.
  const Real r = 0.004, c = 50;
  ParticleStore ps;
  std::uint32_t id = 1;
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 10; ++i) {
        const Real z = (2 * k + 1) * r;
        add(ps, id++, {(2 * i + 1) * r, (2 * j + 1) * r, z}, {c * z, 0, 0}, r);
      }
  add(ps, id++, {5 * r, r, 30 * r}, {100, 0, 0}, r);   // above the surface
  add(ps, id++, {50 * r, r, 3 * r}, {-100, 0, 0}, r);  // downstream of the station
  const Slab s{{10 * r, 0, 0}, {1, 0, 0}, -10 * r, 10 * r};
  const StationStats q = flow_station(ps, s, 8 * r, 2 * r, 0.2);
  EXPECT_NEAR(q.depth, 10 * r, 1e-12);
  EXPECT_EQ(q.count, 200u);
  EXPECT_NEAR(q.velocity, c * 5 * r, 1e-12);
  // No flow (the layers too sparse for the threshold): no depth, no velocity.
  const StationStats none = flow_station(ps, s, 8 * r, 2 * r, 0.6);
  EXPECT_EQ(none.depth, 0.0);
  EXPECT_EQ(none.count, 0u);
  EXPECT_EQ(none.velocity, 0.0);
}

TEST(FlowFront, MeanOfTheFarthestFractionIgnoresALoneGrain) {
  ParticleStore ps;
  for (std::uint32_t k = 0; k < 1000; ++k) add(ps, k + 1, {0.001 * k, 0, 0.01}, {2.0, 0, 0});
  add(ps, 2000, {0.9999, 0, 0.01}, {9.0, 0, 0});  // a grain bouncing ahead
  add(ps, 3000, {1.5, 0, 0.01}, {0, 0, 0});       // beyond the limit (downstream of the barrier)
  const Front f = flow_front(ps, 1.0, 0.01);      // the 10 farthest of 1001 upstream of x = 1
  EXPECT_EQ(f.count, 10u);
  // 0.9999 and 0.999 .. 0.991; velocities 9 and nine times 2.
  EXPECT_NEAR(f.position, (0.9999 + 0.001 * (999 + 998 + 997 + 996 + 995 + 994 + 993 + 992 + 991)) / 10,
              1e-12);
  EXPECT_NEAR(f.velocity, (9.0 + 9 * 2.0) / 10, 1e-12);
  EXPECT_LT(f.velocity, 3.0);  // the lone grain moves the front's velocity little
}

TEST(MassLedger, ClassifiesRemovalsAndCountsCrossingsOverTheCrest) {
  ParticleStore ps;
  add(ps, 1, {0.5, 0, 0.01});   // stays upstream
  add(ps, 2, {0.95, 0, 0.08});  // will go over the crest (x = 0.97, z = 0.06)
  add(ps, 3, {0.95, 0, 0.02});  // will pass below the crest (under the deflector), then be removed
  add(ps, 4, {1.2, 0, 0.01});   // downstream, will be removed through the end
  const Real m = ps.mass[0];
  MassLedger ledger(ps, 1.0, 0.97, 0.06);
  MassBalance b = ledger.update(ps);
  EXPECT_DOUBLE_EQ(b.in, 4 * m);
  EXPECT_DOUBLE_EQ(b.retained, 3 * m);
  EXPECT_DOUBLE_EQ(b.downstream, m);
  EXPECT_EQ(b.crossed, 0.0);

  // Move 2 over the crest, 3 under it; remove 4 (last seen downstream).
  ParticleStore next;
  add(next, 1, {0.5, 0, 0.01});
  add(next, 2, {1.05, 0, 0.09});
  add(next, 3, {0.99, 0, 0.02});
  b = ledger.update(next);
  EXPECT_DOUBLE_EQ(b.crossed, m);  // 2 only: 3 crossed x = 0.97 below z = 0.06
  EXPECT_DOUBLE_EQ(b.removed_downstream, m);
  EXPECT_DOUBLE_EQ(b.removed_elsewhere, 0.0);
  EXPECT_DOUBLE_EQ(b.overflow, 2 * m);  // 2 (present downstream) and 4 (removed downstream)
  EXPECT_DOUBLE_EQ(b.present + b.removed_downstream + b.removed_elsewhere, b.in);

  // 3 vanishes upstream of the foot: removed elsewhere; 2 comes back over the crest: negative.
  ParticleStore last;
  add(last, 1, {0.5, 0, 0.01});
  add(last, 2, {0.9, 0, 0.1});
  b = ledger.update(last);
  EXPECT_DOUBLE_EQ(b.crossed, -m);
  EXPECT_DOUBLE_EQ(b.crossed_total, 0.0);
  EXPECT_DOUBLE_EQ(b.removed_elsewhere, m);
  EXPECT_EQ(b.removed_count, 2u);
  EXPECT_DOUBLE_EQ(b.present + b.removed_downstream + b.removed_elsewhere, b.in);
  EXPECT_EQ(ledger.unaccounted(), 0u);

  ParticleStore stranger;
  add(stranger, 99, {0.5, 0, 0.01});
  ledger.update(stranger);
  EXPECT_EQ(ledger.unaccounted(), 1u);
}

TEST(MassLedger, RestoredFromACheckpointGoesOnAsTheOriginal) {
  ParticleStore ps;
  add(ps, 1, {0.5, 0, 0.01});
  add(ps, 2, {0.95, 0, 0.08});
  add(ps, 3, {1.2, 0, 0.01});
  MassLedger original(ps, 1.0, 0.97, 0.06);
  ParticleStore moved;
  add(moved, 1, {0.5, 0, 0.01});
  add(moved, 2, {1.05, 0, 0.09});  // over the crest
  original.update(moved);

  BinaryWriter w;
  w.section("ledger");
  original.save(w);
  const std::string bytes = w.finish();
  // Built from other particles (the restored System's): the saved tracks replace them.
  MassLedger restored(moved, 1.0, 0.97, 0.06);
  BinaryReader r(bytes, "ledger");
  r.section("ledger");
  restored.restore(r);
  r.finish();

  ParticleStore back;
  add(back, 2, {0.9, 0, 0.1});  // back over the crest; 1 removed upstream
  const MassBalance a = original.update(back), b = restored.update(back);
  EXPECT_EQ(a.crossed, b.crossed);
  EXPECT_EQ(a.crossed_total, b.crossed_total);
  EXPECT_EQ(a.in, b.in);
  EXPECT_EQ(a.removed_downstream, b.removed_downstream);
  EXPECT_EQ(a.removed_elsewhere, b.removed_elsewhere);
  EXPECT_EQ(a.removed_count, b.removed_count);
  EXPECT_EQ(a.overflow, b.overflow);
  EXPECT_EQ(b.removed_count, 2u);
  EXPECT_EQ(restored.unaccounted(), original.unaccounted());
}

TEST(Deadzone, SurfaceOfStaticGrainsFromTheBarrierUpstream) {
  const Real r = 0.004;
  // A static wedge against the barrier at x = 1: column k (from the barrier) holds 4 - k layers;
  // a moving layer rides on top; a static heap far upstream is cut off by the gap.
  ParticleStore ps;
  std::uint32_t id = 1;
  for (int k = 0; k < 4; ++k)
    for (int layer = 0; layer < 4 - k; ++layer)
      add(ps, id++, {1.0 - (2 * k + 1) * r, r, (2 * layer + 1) * r}, {}, r);
  for (int k = 0; k < 4; ++k)
    add(ps, id++, {1.0 - (2 * k + 1) * r, r, (2 * (4 - k) + 1) * r}, {1.0, 0, 0}, r);
  add(ps, id++, {0.5, r, r}, {}, r);
  const auto line = deadzone_surface(ps, 0.0, 1.0, 2 * r, 0.01);
  ASSERT_EQ(line.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(line[k].x, 1.0 - (2 * k + 1) * r, 1e-12);
    EXPECT_NEAR(line[k].z, (4 - k) * 2 * r, 1e-12);
    EXPECT_EQ(line[k].count, static_cast<std::size_t>(4 - k));
  }
}

TEST(BulkDensity, SimpleCubicPackingIsPiOverSixOfTheSolid) {
  const Real r = 0.004;
  const ParticleStore ps = cubic_block(20, 5, 10, r, -0.16);
  // 20 columns of 2r along x, width 5 x 2r, surface at the top of the 10th layer.
  EXPECT_NEAR(bulk_density(ps, -0.16, 0.0, 10 * r, 2 * r), kRho * std::numbers::pi / 6, 1e-9 * kRho);
}

}  // namespace
