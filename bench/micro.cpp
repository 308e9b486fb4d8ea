// Micro-benchmarks of the hot loops (Google Benchmark): pair forces, wall forces, neighbour build,
// a whole step, and steps as a run advances them, at 1e4, 1e5 and 1e6 particles of the chute
// benchmark's physics (Hooke 1e8 N/m, history, CDT), on two beds (below: bed=0 a lattice that
// hardly touches, bed=1 a packing in contact).
// Run: build/release/bench/talus_bench [--benchmark_filter=Advance]; TALUS_SIMD=avx2 (or another
// target of talus --version) runs the vector loops on that target instead of the widest.
// Items per second = particles per second of one pass.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <tuple>

#include "contact/pair_forces.hpp"
#include "core/kick.hpp"
#include "core/parallel.hpp"
#include "core/simd.hpp"
#include "engine/system.hpp"
#include "geometry/wall_contacts.hpp"
#include "io/config.hpp"
#include "scenario/build.hpp"
#include "support/configs.hpp"

namespace {

// The SIMD target, chosen before any benchmark runs.
const bool kTargetChosen = [] {
  const char* target = std::getenv("TALUS_SIMD");
  talus::simd::use(target ? target : "best");
  std::fprintf(stderr, "SIMD target: %s\n", talus::simd::active().c_str());
  return true;
}();

// The two beds, on a plane, periodic in x and y, of the chute benchmark's physics:
// - lattice: spheres 2 % of a diameter apart on a face-centred cubic lattice (the insertion's), all
//   moving alike at (0.5, 0, -0.05) m/s. They fall together and hardly touch (no closed pair, a
//   few wall contacts per 1e4 particles): the cost is the kick, the due checks and memory.
// - packed: spheres on a face-centred cubic packing, touching their twelve neighbours (the box
//   holds a whole number of cells, so there is no seam), about 0.08 m deep, sliding at 0.5 m/s over
//   the floor with up to 1e-5 m/s a component of noise on top (by id, the same at every size).
//   Gravity closes the contacts that carry the weight and the floor's friction shears the bed:
//   some 4.4 closed pairs per particle (8.8 contacts each); the contact law is the cost, as in a
//   pile at rest.
// Each is advanced 200 steps before it is measured. The benchmarks that advance a bed each have
// their own (use), so that each size starts from the same state whatever ran before.
enum class Bed { lattice = 0, packed = 1 };

talus::System& bed(std::int64_t n, Bed kind, const std::string& use = "passes") {
  static std::map<std::tuple<std::string, std::int64_t, Bed>, std::unique_ptr<talus::System>> cache;
  auto& slot = cache[{use, n, kind}];
  if (slot) return *slot;
  const double r = 0.004;
  // packed: the packing's cell edge (nearest neighbours at a / sqrt(2)), a box side of whole cells
  const double a = std::sqrt(2.0) * 2 * r, noise_amplitude = 1e-5;  // m, m/s
  std::int64_t cells = 0;
  double side = 0;
  if (kind == Bed::packed) {
    const double depth = 0.08;
    cells = std::llround(std::sqrt(static_cast<double>(n) * a / (4 * depth)));
    side = static_cast<double>(cells) * a;
  } else {
    const double phi = 0.6, depth = 0.1;
    side = std::sqrt(static_cast<double>(n) * 4.0 / 3.0 * M_PI * r * r * r / phi / depth);
  }
  namespace toml = talus::test_support::toml;
  toml::Config bed_config = toml::granular({.grain = "sand", .wall = "base", .kn = 1e8});
  bed_config.set("simulation.time_step", 5e-7).set("simulation.steps", 10);
  bed_config.domain({0, 0, -0.002}, {side, side, 0.5}, {true, true, false});
  bed_config.set("gravity.vector", talus::Vec3{4.29603727, 0.0, -8.80818169});
  bed_config.set_all("contact", "restitution", 0.5)
      .set_all("contact", "rolling", "cdt")
      .set_all("contact", "rolling_friction", 0.7);
  bed_config.contact("sand", "sand").set("friction", 0.7);
  bed_config.contact("sand", "base").set("friction", 0.416);
  bed_config.add(toml::insert("bed", "lattice", "sand", {0, 0, 0}, {side, side, 0.3})
                     .set("count", n)
                     .set("radius", r)
                     .set("velocity", talus::Vec3{0.5, 0.0, -0.05}));
  bed_config.add(toml::plane_wall("base", "base"));
  bed_config.set("neighbor.skin", 0.001);
  auto built = talus::build_system(talus::config::load_config_string(bed_config.text(), "<bench>"));
  slot = std::move(built.system);
  if (kind == Bed::packed) {
    // The insertion's lattice gives the particles (ids, masses); they are moved onto the packing.
    // splitmix64 of (id, component): a uniform number in [-1, 1)
    auto noise = [](std::uint64_t id, int c) {
      std::uint64_t h = (3 * id + static_cast<std::uint64_t>(c) + 1) * 0x9E3779B97F4A7C15ull;
      h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ull;
      h = (h ^ (h >> 27)) * 0x94D049BB133111EBull;
      h ^= h >> 31;
      return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0;
    };
    talus::ParticleStore& ps = slot->particles();
    const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
    std::size_t q = 0;
    for (std::int64_t k = 0; q < ps.n_owned(); ++k)  // half-cell layers from the floor up
      for (std::int64_t j = 0; j < cells; ++j)
        for (std::int64_t i = 0; i < cells; ++i)
          for (const auto& b : basis) {
            if (q == ps.n_owned() || std::llround(2 * b[2]) != k % 2) continue;
            ps.x[q] = {(static_cast<double>(i) + b[0]) * a, (static_cast<double>(j) + b[1]) * a,
                       r + static_cast<double>(k / 2) * a + b[2] * a};
            const std::uint64_t id = ps.id[q].value;
            ps.v[q] = {0.5 + noise_amplitude * noise(id, 0), noise_amplitude * noise(id, 1),
                       noise_amplitude * noise(id, 2)};
            ++q;
          }
  }
  slot->setup();
  for (int s = 0; s < 200; ++s) slot->step();  // packed: gravity closes the contacts
  return *slot;
}

Bed bed_of(const benchmark::State& st) { return static_cast<Bed>(st.range(1)); }

void BM_PairForces(benchmark::State& st) {
  auto& sys = bed(st.range(0), bed_of(st));
  auto& pl = const_cast<talus::PairList&>(sys.pair_list());
  for (auto _ : st) {
    const auto c = talus::compute_pair_forces(sys.particles(), pl, sys.contacts(), talus::NormalKind::hooke,
                                              talus::RollingKind::cdt, sys.dt());
    benchmark::DoNotOptimize(c);
  }
  st.SetItemsProcessed(st.iterations() * st.range(0));
}

void BM_WallForces(benchmark::State& st) {
  auto& sys = bed(st.range(0), bed_of(st));
  auto& wl = const_cast<talus::WallContactList&>(sys.wall_contact_list());
  std::vector<talus::Vec3> per_wall;
  for (auto _ : st) {
    const auto c =
        talus::compute_wall_forces(sys.particles(), wl, sys.walls(), sys.contacts(), talus::NormalKind::hooke,
                                   talus::RollingKind::cdt, sys.dt(), per_wall);
    benchmark::DoNotOptimize(c);
  }
  st.SetItemsProcessed(st.iterations() * st.range(0));
}

// The stepping benchmarks run the same steps at every size (fixed iterations and repetitions):
// the bed settles as it is stepped, and sizes compared at different stages of that would not do
// the same work per particle.
constexpr int kWindowSteps = 200, kWindows = 5;

void BM_Step(benchmark::State& st) {
  auto& sys = bed(st.range(0), bed_of(st), "step");
  for (auto _ : st) sys.step();
  st.SetItemsProcessed(st.iterations() * st.range(0));
}

// Steps as a run takes them (System::advance over many steps: the second half-kick of one step
// and the first of the next are one pass, and with threads the steps between rebuilds run in one
// parallel region). BM_Step above is one step per call, with both half-kicks as separate passes.
void BM_Advance(benchmark::State& st) {
  auto& sys = bed(st.range(0), bed_of(st), "advance");
  constexpr std::int64_t kSteps = 20;
  sys.timers().reset();
  for (auto _ : st) sys.advance(kSteps);
  const double particle_steps = static_cast<double>(st.iterations() * kSteps * st.range(0));
  st.SetItemsProcessed(static_cast<std::int64_t>(particle_steps));
  // Each phase in nanoseconds per particle-step: the one that grows with n is the one to look at.
  for (int p = 0; p < static_cast<int>(talus::Phase::output); ++p)
    st.counters[std::string(talus::kPhaseNames[static_cast<std::size_t>(p)]) + "_ns"] =
        1e9 * sys.timers().get(static_cast<talus::Phase>(p)) / particle_steps;
  // the work per particle, which should not depend on n
  const double n = static_cast<double>(st.range(0));
  st.counters["pair_contacts"] = static_cast<double>(sys.pair_contacts()) / n;
  st.counters["wall_contacts"] = static_cast<double>(sys.wall_contacts()) / n;
  st.counters["list_entries"] = static_cast<double>(sys.pair_list().n_pairs()) / n;
}

void BM_NeighborBuild(benchmark::State& st) {
  auto& sys = bed(st.range(0), bed_of(st));
  talus::CellGrid grid;
  talus::PairList pl;
  const double cutoff = 2 * sys.max_radius() + sys.settings().skin;
  // One untimed build first: at 1e6 the run has a single iteration, which would otherwise time
  // the first touch of the list's memory rather than the build.
  grid.build(sys.particles().x, cutoff);
  pl.build(sys.particles(), grid, sys.settings().skin);
  for (auto _ : st) {
    grid.build(sys.particles().x, cutoff);
    pl.build(sys.particles(), grid, sys.settings().skin);
    benchmark::DoNotOptimize(pl.n_pairs());
  }
  st.SetItemsProcessed(st.iterations() * st.range(0));
}

// The memory floor of the kick: one pass that reads and writes the bytes the kick does and does
// next to nothing with them (x, v, omega, F, T read and written; the three masses and the build's
// positions in single precision read: 276 bytes a particle), over arrays laid out as
// ParticleStore's. Where the arrays sit in cache (1e4) it runs at the caches' speed; at 1e6 it
// streams from memory, and its rate there is about the most that a step touching those bytes
// once can reach at that size (the kick itself comes within a few per cent of it).
void BM_KickBytes(benchmark::State& st) {
  static_assert(sizeof(talus::Vec3) == 3 * sizeof(double), "the passes below read Vec3s as doubles");
  const auto n = static_cast<std::size_t>(st.range(0)) / 8 * 8;
  talus::LineArray<talus::Vec3> x(n, {1, 2, 3}), v(n, {0.5, 0, -0.05}), w(n), f(n, {0, 0, -1}), t(n);
  talus::LineArray<double> m(n, 1e-3), inv_m(n, 1e3), inv_i(n, 1e8);
  talus::LineArray<float> x0(3 * n, 1.0f);
  double* __restrict const px = &x[0].x;
  double* __restrict const pv = &v[0].x;
  double* __restrict const pw = &w[0].x;
  double* __restrict const pf = &f[0].x;
  double* __restrict const pt = &t[0].x;
  // 0 * (a value read) is not folded away (it is not 0 for every double), so each value is
  // loaded, and what is written is what was read: the pass repeats without drift or denormals.
  const double zero = 0.0;
  for (auto _ : st) {
    double sums[8] = {};
    float sums0[24] = {};
    for (std::size_t i = 0; i < n; i += 8) {  // eight particles: a line of each scalar array
      for (std::size_t j = 0; j < 8; ++j) sums[j] += m[i + j] + inv_m[i + j] + inv_i[i + j];
      for (std::size_t j = 0; j < 24; ++j) sums0[j] += x0[3 * i + j];
      for (std::size_t j = 3 * i; j < 3 * i + 24; ++j) {  // three lines of each Vec3 array
        px[j] += pv[j] * zero;
        pv[j] += pf[j] * zero;
        pw[j] += pt[j] * zero;
        pf[j] += pf[j] * zero;
        pt[j] += pt[j] * zero;
      }
    }
    benchmark::DoNotOptimize(sums);
    benchmark::DoNotOptimize(sums0);
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(n));
  st.SetBytesProcessed(st.iterations() * static_cast<std::int64_t>(n) * 276);
}

// The half-kick pass itself (core/kick.cpp, both half-kicks fused as a run takes them) over the
// same arrays as BM_KickBytes, on the vector target chosen (TALUS_SIMD): against BM_KickBytes,
// what the kick adds to the memory floor.
void BM_Kick(benchmark::State& st) {
  const auto n = static_cast<std::size_t>(st.range(0)) / 8 * 8;
  talus::LineArray<talus::Vec3> x(n, {1, 2, 3}), v(n, {0.5, 0, -0.05}), w(n), f(n, {0, 0, -1}), t(n);
  talus::LineArray<double> m(n, 1e-3), inv_m(n, 1e3), inv_i(n, 1e8);
  talus::LineArray<talus::Vec3f> x0(n, talus::Vec3f{1, 2, 3});
  const talus::KickArrays a{x.data(),     v.data(),     w.data(), f.data(), t.data(),
                            inv_m.data(), inv_i.data(), m.data(), x0.data()};
  // g = 0 and F = m g: velocities and positions stay put to the last bit, pass after pass
  const talus::KickParams p{1e-7, {0, 0, 0}, 1.0, 1e4};
  for (auto _ : st) {
    const talus::KickFlags r = talus::kick_drift(true, 0, n, a, p);
    benchmark::DoNotOptimize(r);
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(n));
}

// Threads meeting back to back at the fused step loop's barrier (core/parallel.hpp): the time
// of one meeting, which a step of the fused loop pays twice. Run with two threads:
// --benchmark_filter=BM_Meeting.
void BM_Meeting(benchmark::State& st) {
  static talus::SpinBarrier barrier(2);  // every run gives both threads the same iterations
  const int t = st.thread_index();
  for (auto _ : st) barrier.wait(t);
}

}  // namespace

// Arguments: particles, bed (0 lattice, 1 packed).
void sizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"n", "bed"});
  for (const std::int64_t kind : {0, 1})
    for (const std::int64_t n : {10'000, 100'000, 1'000'000}) b->Args({n, kind});
}

BENCHMARK(BM_PairForces)->Apply(sizes)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Meeting)->Threads(2)->UseRealTime();
BENCHMARK(BM_KickBytes)->ArgName("n")->Arg(10'000)->Arg(100'000)->Arg(1'000'000);
BENCHMARK(BM_Kick)->ArgName("n")->Arg(10'000)->Arg(100'000)->Arg(1'000'000);
BENCHMARK(BM_WallForces)->Apply(sizes)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NeighborBuild)->Apply(sizes)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Step)
    ->Apply(sizes)
    ->Iterations(kWindowSteps)
    ->Repetitions(kWindows)
    ->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Advance)
    ->Apply(sizes)
    ->Iterations(kWindowSteps / 20)
    ->Repetitions(kWindows)
    ->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMillisecond);
