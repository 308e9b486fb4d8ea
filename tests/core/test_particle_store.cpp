// ParticleStore's ghosts: made at once (add_ghosts, the periodic Comm's way) they are the ghosts
// that add_ghost one by one and index_ghosts make, array for array, in any thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/parallel.hpp"
#include "core/particle_store.hpp"

namespace talus {
namespace {

ParticleStore owned(std::size_t n) {
  ParticleStore s;
  for (std::size_t i = 0; i < n; ++i) {
    ParticleInit p;
    p.id = ParticleId{static_cast<std::uint32_t>(1000 + 7 * i)};
    p.position = {0.01 * static_cast<double>(i), 1.0 / static_cast<double>(i + 3), 0.5};
    p.velocity = {0.1 * static_cast<double>(i), -1.0, 0.25};
    p.angular_velocity = {1.0, 2.0 / static_cast<double>(i + 1), -3.0};
    p.radius = 0.004 + 1e-5 * static_cast<double>(i % 5);
    p.density = 2650;
    p.fixed = i % 7 == 3;
    s.add(p);
  }
  return s;
}

// The arrays start on cache lines (LineArray), whatever their length and however they grew or
// were copied: the kick's eight-particle loads and the threads' shares rely on it.
TEST(ParticleStore, EveryArrayStartsOnACacheLine) {
  auto on_line = [](const void* p) { return reinterpret_cast<std::uintptr_t>(p) % 64 == 0; };
  for (const std::size_t n : {1u, 3u, 100u, 7166u, 40000u}) {
    ParticleStore s = owned(n);
    const ParticleStore copy = s;
    for (const ParticleStore* p : {static_cast<const ParticleStore*>(&s), &copy}) {
      const std::pair<const char*, const void*> arrays[] = {{"id", p->id.data()},
                                                            {"x", p->x.data()},
                                                            {"v", p->v.data()},
                                                            {"omega", p->omega.data()},
                                                            {"f", p->f.data()},
                                                            {"torque", p->torque.data()},
                                                            {"radius", p->radius.data()},
                                                            {"mass", p->mass.data()},
                                                            {"inv_mass", p->inv_mass.data()},
                                                            {"inv_inertia", p->inv_inertia.data()},
                                                            {"material", p->material.data()},
                                                            {"fixed", p->fixed.data()}};
      for (const auto& [name, data] : arrays) EXPECT_TRUE(on_line(data)) << name << ", " << n << " particles";
    }
  }
}

// alike(): one sphere of one material, none fixed, ghosts included; any one particle that differs
// in material, radius, density (its mass) or fixed flag, owned or ghost, makes the store unlike.
TEST(ParticleStore, AlikeOnlyWhenEveryParticleIsTheSameFreeSphere) {
  auto store = [](std::size_t odd, int what) {
    ParticleStore s;
    for (std::size_t i = 0; i < 40; ++i) {
      ParticleInit p;
      p.id = ParticleId{static_cast<std::uint32_t>(i)};
      p.position = {0.01 * static_cast<double>(i), 0, 0};
      p.radius = 0.004;
      p.density = 2650;
      if (i == odd) {
        if (what == 0) p.material = 1;
        if (what == 1) p.radius = std::nextafter(0.004, 1.0);
        if (what == 2) p.density = 2650.5;
        if (what == 3) p.fixed = true;
      }
      s.add(p);
    }
    return s;
  };
  EXPECT_FALSE(ParticleStore{}.alike());
  ParticleStore same = store(40, 0);
  EXPECT_TRUE(same.alike());
  same.add_ghost(5, {0.1, 0, 0});
  EXPECT_TRUE(same.alike());
  for (int what = 0; what < 4; ++what)
    for (const std::size_t odd : {0u, 17u, 39u})
      EXPECT_FALSE(store(odd, what).alike()) << what << ", " << odd;
  // the ghosts count too: one that differs (set here by hand) makes the whole unlike
  same.radius.back() = 0.005;
  EXPECT_FALSE(same.alike());
}

TEST(ParticleStore, GhostsMadeAtOnceEqualThoseMadeOneByOne) {
  constexpr std::size_t kOwned = 5000;
  // Owners out of order and repeated (edge and corner images: one owner, several shifts).
  std::vector<std::uint32_t> owner;
  std::vector<Vec3> shift;
  for (std::size_t c = 0; c < 9000; ++c) {
    owner.push_back(static_cast<std::uint32_t>((c * 7919) % kOwned));
    shift.push_back({c % 3 == 0 ? 0.3 : -0.3, c % 2 ? 0.0 : 0.2, 0.0});
  }
  ParticleStore one = owned(kOwned);
  for (std::size_t c = 0; c < owner.size(); ++c) one.add_ghost(owner[c], shift[c]);
  one.index_ghosts();
  const std::size_t saved = parallel_min_items();
  parallel_min_items() = 0;  // thread the fill
  ParticleStore all = owned(kOwned);
  all.add_ghosts(owner, shift);
  parallel_min_items() = saved;

  ASSERT_EQ(all.size(), one.size());
  EXPECT_EQ(all.ghost_owner, one.ghost_owner);
  EXPECT_EQ(all.ghost_shift, one.ghost_shift);
  EXPECT_EQ(all.images_offset, one.images_offset);
  EXPECT_EQ(all.id, one.id);
  EXPECT_EQ(all.x, one.x);
  EXPECT_EQ(all.v, one.v);
  EXPECT_EQ(all.omega, one.omega);
  EXPECT_EQ(all.f, one.f);
  EXPECT_EQ(all.torque, one.torque);
  EXPECT_EQ(all.radius, one.radius);
  EXPECT_EQ(all.mass, one.mass);
  EXPECT_EQ(all.inv_mass, one.inv_mass);
  EXPECT_EQ(all.inv_inertia, one.inv_inertia);
  EXPECT_EQ(all.material, one.material);
  EXPECT_EQ(all.fixed, one.fixed);
}

}  // namespace
}  // namespace talus
