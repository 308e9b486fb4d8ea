// The state of a run after N steps, every particle's in id order and the totals, as hexadecimal
// floats: what tests/mpi/test_ranks.sh compares, to the bit, between one process and 1-4 MPI ranks.
//   state_dump CONFIG STEPS OUT [--threads T] [--set key=value ...]
#include <omp.h>

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "domain/comm.hpp"
#include "io/config.hpp"
#include "scenario/build.hpp"

namespace {

int dump(int argc, char** argv) {
  if (argc < 4) {
    fmt::print(stderr, "usage: state_dump CONFIG STEPS OUT [--threads T] [--set key=value ...]\n");
    return 2;
  }
  std::vector<std::string> sets;
  for (int a = 4; a + 1 < argc; a += 2) {
    const std::string flag = argv[a];
    if (flag == "--threads")
      omp_set_num_threads(std::stoi(argv[a + 1]));
    else if (flag == "--set")
      sets.emplace_back(argv[a + 1]);
  }
  const auto cfg = talus::config::load_config_file(argv[1], sets);
  auto built = talus::build_system(cfg);
  talus::System& sys = *built.system;
  sys.setup();
  sys.advance(std::stoll(argv[2]));
  const talus::Energy e = sys.kinetic_energy();
  const auto walls = sys.wall_force();
  const std::size_t pairs = sys.pair_contacts(), wall_contacts = sys.wall_contacts(), n = sys.n_particles();
  const talus::ParticleStore& ps = sys.particles();
  talus::IdRows rows;
  rows.width = 15;
  for (std::size_t i = 0; i < ps.n_owned(); ++i) {
    const auto &x = ps.x[i], &v = ps.v[i], &w = ps.omega[i], &f = ps.f[i], &t = ps.torque[i];
    rows.add(ps.id[i], {x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z, f.x, f.y, f.z, t.x, t.y, t.z});
  }
  sys.comm().collect_by_id(rows);
  if (sys.comm().rank() != 0) return 0;
  std::FILE* out = std::fopen(argv[3], "w");
  if (!out) throw std::runtime_error(fmt::format("cannot write {}", argv[3]));
  fmt::print(out, "particles {} removed {} builds {} pair_contacts {} wall_contacts {}\n", n,
             sys.removed_count(), sys.n_builds(), pairs, wall_contacts);
  fmt::print(out, "ke {:a} {:a} removed_mass {:a}\n", e.translational, e.rotational, sys.removed_mass());
  for (const auto& w : walls) fmt::print(out, "wall {:a} {:a} {:a}\n", w.x, w.y, w.z);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    fmt::print(out, "{}", rows.id[k].value);
    for (std::size_t c = 0; c < rows.width; ++c) fmt::print(out, " {:a}", rows.row(k)[c]);
    fmt::print(out, "\n");
  }
  std::fclose(out);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  talus::processes::start(argc, argv);
  int rc = 0;
  try {
    rc = dump(argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "state_dump (rank {}): {}\n", talus::processes::rank(), e.what());
    talus::processes::abort_all(1);
    rc = 1;
  }
  talus::processes::finish();
  return rc;
}
