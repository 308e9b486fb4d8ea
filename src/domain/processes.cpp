// The run's processes: one, or MPI ranks (TALUS_HAVE_MPI).
#include <cstdlib>

#include "domain/comm.hpp"

#ifdef TALUS_HAVE_MPI
#include <mpi.h>

#include "domain/comm_mpi.hpp"
#endif

namespace talus {

namespace {
bool g_started = false;
}  // namespace

namespace processes {

bool built_with_mpi() {
#ifdef TALUS_HAVE_MPI
  return true;
#else
  return false;
#endif
}

bool start(int& argc, char**& argv) {
#ifdef TALUS_HAVE_MPI
  // mpirun (OpenMPI) and srun (PMI/PMIx) name the process's rank in its environment; a talus
  // started any other way runs alone, without initialising MPI.
  const bool launched = std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") ||
                        std::getenv("PMIX_RANK") || std::getenv("SLURM_STEP_NUM_TASKS");
  if (!launched) return false;
  // Open MPI's shared-memory transport sends a message of up to 4 KiB at once (eager) by default,
  // and a larger one by a handshake and a copy across processes (rendezvous). A step's ghost
  // update and force records are each tens of KiB between ranks on one node (a few hundred
  // boundary particles), so each would wait for the handshake: at 32 KiB the flume's 2 ranks
  // spent 0.37 s waiting at the ghost update of 70,000 steps, against 0.92 s (docs/performance.md).
  // A value the user set (mpirun --mca, or the environment) stands.
  setenv("OMPI_MCA_btl_vader_eager_limit", "32768", /*overwrite=*/0);
  int provided = 0;
  // Only the master thread calls MPI (between the parallel regions of a step).
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  g_started = true;
  return true;
#else
  (void)argc;
  (void)argv;
  return false;
#endif
}

void finish() {
#ifdef TALUS_HAVE_MPI
  if (g_started) MPI_Finalize();
  g_started = false;
#endif
}

void abort_all(int code) {
#ifdef TALUS_HAVE_MPI
  if (g_started && count() > 1) MPI_Abort(MPI_COMM_WORLD, code);
#else
  (void)code;
#endif
}

void barrier() {
#ifdef TALUS_HAVE_MPI
  if (g_started) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

int rank() {
  int r = 0;
#ifdef TALUS_HAVE_MPI
  if (g_started) MPI_Comm_rank(MPI_COMM_WORLD, &r);
#endif
  return r;
}

int count() {
  int n = 1;
#ifdef TALUS_HAVE_MPI
  if (g_started) MPI_Comm_size(MPI_COMM_WORLD, &n);
#endif
  return n;
}

}  // namespace processes

std::unique_ptr<Comm> make_comm(const Box& box) {
#ifdef TALUS_HAVE_MPI
  if (g_started) return std::make_unique<MpiComm>(MPI_COMM_WORLD, box);
#endif
  (void)box;
  return std::make_unique<SerialComm>();
}

}  // namespace talus
