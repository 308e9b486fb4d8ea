// Micro-benchmarks of the hot loops (Google Benchmark): pair forces, wall forces, neighbour build,
// a whole step, and steps as a run advances them,
// at 1e4, 1e5 and 1e6 particles of the chute benchmark's physics (Hooke 1e8 N/m, history, CDT).
// Run: build/release/bench/talus_bench [--benchmark_filter=Pair]
// Items per second = particles per second of one pass.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>

#include <fmt/format.h>

#include "contact/pair_forces.hpp"
#include "core/system.hpp"
#include "geometry/wall_contacts.hpp"
#include "io/config.hpp"
#include "scenario/build.hpp"

namespace {

// A periodic, dense lattice bed on a plane, with a small random velocity field, advanced a few
// steps so that contacts (and histories) exist. The benchmarks that advance the bed each have
// their own (use), so that each size starts from the same state whatever ran before.
talus::System& bed(std::int64_t n, const std::string& use = "passes") {
  static std::map<std::pair<std::string, std::int64_t>, std::unique_ptr<talus::System>> cache;
  auto& slot = cache[{use, n}];
  if (slot) return *slot;
  const double r = 0.004, phi = 0.6;
  const double volume = static_cast<double>(n) * 4.0 / 3.0 * M_PI * r * r * r / phi;
  const double depth = 0.1, side = std::sqrt(volume / depth);
  const std::string toml = fmt::format(R"(
[simulation]
time_step = 5e-7
steps = 10
[domain]
lo = [0.0, 0.0, -0.002]
hi = [{side}, {side}, 0.5]
periodic = [true, true, false]
[gravity]
vector = [4.29603727, 0.0, -8.80818169]
[[material]]
name = "sand"
density = 2650.0
[[material]]
name = "base"
[[contact]]
materials = ["sand", "sand"]
normal_stiffness = 1e8
restitution = 0.5
friction = 0.7
rolling = "cdt"
rolling_friction = 0.7
[[contact]]
materials = ["sand", "base"]
normal_stiffness = 1e8
restitution = 0.5
friction = 0.416
rolling = "cdt"
rolling_friction = 0.7
[[insert]]
name = "bed"
kind = "lattice"
material = "sand"
lo = [0.0, 0.0, 0.0]
hi = [{side}, {side}, 0.3]
count = {n}
radius = {r}
velocity = [0.5, 0.0, -0.05]
[[wall]]
name = "base"
kind = "plane"
material = "base"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[neighbor]
skin = 0.001
)",
                                       fmt::arg("side", side), fmt::arg("n", n), fmt::arg("r", r));
  auto built = talus::build_system(talus::config::load_config_string(toml, "<bench>"));
  slot = std::move(built.system);
  slot->setup();
  for (int s = 0; s < 200; ++s) slot->step();  // let the bed settle into contact
  return *slot;
}

void BM_PairForces(benchmark::State& st) {
  auto& sys = bed(st.range(0));
  auto& pl = const_cast<talus::PairList&>(sys.pair_list());
  for (auto _ : st) {
    const auto c = talus::compute_pair_forces(sys.particles(), pl, sys.contacts(), talus::NormalKind::hooke,
                                              talus::RollingKind::cdt, sys.dt());
    benchmark::DoNotOptimize(c);
  }
  st.SetItemsProcessed(st.iterations() * st.range(0));
}

void BM_WallForces(benchmark::State& st) {
  auto& sys = bed(st.range(0));
  auto& wl = const_cast<talus::WallContactList&>(sys.wall_contact_list());
  std::vector<talus::Vec3> per_wall;
  for (auto _ : st) {
    const auto c = talus::compute_wall_forces(sys.particles(), wl, sys.walls(), sys.contacts(),
                                              talus::NormalKind::hooke, talus::RollingKind::cdt, sys.dt(),
                                              per_wall);
    benchmark::DoNotOptimize(c);
  }
  st.SetItemsProcessed(st.iterations() * st.range(0));
}

// The stepping benchmarks run the same steps at every size (fixed iterations and repetitions):
// the bed settles as it is stepped, and sizes compared at different stages of that would not do
// the same work per particle.
constexpr int kWindowSteps = 200, kWindows = 5;

void BM_Step(benchmark::State& st) {
  auto& sys = bed(st.range(0), "step");
  for (auto _ : st) sys.step();
  st.SetItemsProcessed(st.iterations() * st.range(0));
}

// Steps as a run takes them (System::advance over many steps: the second half-kick of one step
// and the first of the next are one pass, and with threads the steps between rebuilds run in one
// parallel region). BM_Step above is one step per call, with both half-kicks as separate passes.
void BM_Advance(benchmark::State& st) {
  auto& sys = bed(st.range(0), "advance");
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
  auto& sys = bed(st.range(0));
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

}  // namespace

BENCHMARK(BM_PairForces)->Arg(10'000)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WallForces)->Arg(10'000)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NeighborBuild)->Arg(10'000)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Step)
    ->Arg(10'000)->Arg(100'000)->Arg(1'000'000)
    ->Iterations(kWindowSteps)->Repetitions(kWindows)->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Advance)
    ->Arg(10'000)->Arg(100'000)->Arg(1'000'000)
    ->Iterations(kWindowSteps / 20)->Repetitions(kWindows)->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMillisecond);
