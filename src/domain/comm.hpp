#pragma once
/// Everything that moves particles between "owners": periodic wrapping, removal at open
/// boundaries, ghost images, and ghost forces back to owners. Serial (periodic images as ghosts)
/// now; an MPI implementation replaces it without touching the force loops, which only ever see
/// owned particles first and ghosts after them in ParticleStore.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/kick.hpp"
#include "core/particle_store.hpp"
#include "domain/box.hpp"

namespace talus {

struct ExchangeResult {
  std::size_t removed = 0;  // particles whose centre left the box along a non-periodic axis
  Real removed_mass = 0;    // kg
  /// The particles that moved to another process, by id: departed[s] went by route s of this
  /// exchange (Comm::route: a neighbour, 0 below and 1 above along the split axis, or, after the
  /// cuts moved, every rank by its number). Their contact histories follow them
  /// (System::move_histories, through route).
  std::vector<std::vector<ParticleId>> departed;
};

/// What a process has sent since it started: point-to-point messages to its neighbours and their
/// bytes, collective calls, and the time spent inside MPI (transfers and waiting for the other
/// ranks), s.
struct CommTraffic {
  std::uint64_t messages = 0, bytes = 0, collectives = 0;
  double mpi_s = 0;
};

/// Appends v's bytes to a message, and reads them back in the same order (the messages of one
/// build between processes of one build: no conversion).
template <class T>
void put_bytes(std::vector<std::byte>& out, const T& v) {
  const auto* b = reinterpret_cast<const std::byte*>(&v);
  out.insert(out.end(), b, b + sizeof(T));
}
template <class T>
T take_bytes(const std::byte*& in) {
  T v;
  std::memcpy(&v, in, sizeof(T));
  in += sizeof(T);
  return v;
}

/// Bytes to or from each of the two neighbours of a distributed Comm (0 below, 1 above).
using NeighbourBytes = std::array<std::vector<std::byte>, 2>;

/// Where the j-side terms of a ghost go: to owned particle `index` of this process (a periodic
/// image held here), or, from a ghost that another process sent (or an image of one), back to
/// neighbour `slot` as entry `index` of the list that process sent this one.
struct GhostOrigin {
  int slot = -1;  // -1: here
  std::uint32_t index = 0;
};

/// Rows of (id, `width` Reals), gathered from every process and put in increasing id (stable:
/// rows of one id keep their order); the order of every sum over particles.
struct IdRows {
  std::vector<ParticleId> id;
  std::vector<Real> values;  // width a row
  std::size_t width = 1;
  void add(ParticleId i, std::initializer_list<Real> v) {
    id.push_back(i);
    values.insert(values.end(), v);
  }
  std::size_t size() const { return id.size(); }
  const Real* row(std::size_t k) const { return values.data() + k * width; }
};
/// Sorts the rows by id (stable).
void sort_by_id(IdRows& rows);
/// Wraps owned particles back into the box along its periodic axes; returns, for each, whether
/// its centre is outside along a non-periodic one (to be removed).
std::vector<std::uint8_t> wrap_into_box(ParticleStore& ps, const Box& box);

class Comm {
 public:
  virtual ~Comm() = default;
  /// Wraps owned particles across periodic boundaries and removes those outside the box.
  /// Ghosts must have been cleared.
  virtual ExchangeResult exchange(ParticleStore& ps, const Box& box) = 0;
  /// Creates ghosts: every particle whose image lies within `cutoff` of the box, on periodic axes.
  virtual void build_ghosts(ParticleStore& ps, const Box& box, Real cutoff) = 0;
  /// Refreshes ghost positions and velocities from their owners (every step between rebuilds).
  virtual void update_ghosts(ParticleStore& ps) = 0;
  /// Adds forces and torques accumulated on ghosts to their owners.
  virtual void reverse_forces(ParticleStore& ps) = 0;
  /// Whether every ghost is an image of an owned particle of this process. Then no message is
  /// needed: System moves the images owner by owner inside its integration pass
  /// (ParticleStore::update_image_positions over a share of owners), and the pair loop reads an
  /// image's velocity and spin from its owner and adds the image's terms to the owner directly,
  /// which saves two passes over the particles, and their thread barriers, every step.
  virtual bool local_images() const { return false; }
  /// Whether the pair loop may treat a ghost k as particle ghost_owner[k - n] (read its velocity
  /// and spin there, give it its terms): the images held here of particles held here (and, on
  /// MPI ranks, of ghosts from a neighbour, whose owner entry names that ghost, and the
  /// neighbours' ghosts themselves, whose entry names themselves).
  virtual bool fold_images() const { return local_images(); }
  /// Moves the images held here of owned particles [begin, end) with them: positions only (the
  /// pair loop reads an image's velocity and spin at its source, fold_images). System's kick calls
  /// it for its share of the owners, the thread that has just moved them, so the images cost no
  /// pass of their own (update_ghosts refreshes the rest). SerialComm: call
  /// ParticleStore::ensure_indexed() first, outside the threads.
  virtual void move_images(ParticleStore& /*ps*/, std::size_t /*begin*/, std::size_t /*end*/) {}

  // Collectives: every process calls them at the same point with its own part; on one process
  // they return their argument.
  /// This process among all of them.
  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  /// Whether particles live on several processes (a ghost's terms then travel as records).
  virtual bool distributed() const { return false; }
  /// The union of every process's kick flags: moved and bad of any, the box of all velocities.
  virtual void combine(KickFlags&) {}
  virtual Real max_all(Real v) { return v; }
  virtual bool any(bool b) { return b; }
  virtual std::uint64_t sum_all(std::uint64_t v) { return v; }
  /// The smallest lo and largest hi over every process, coordinate by coordinate.
  virtual void bounds(Vec3& /*lo*/, Vec3& /*hi*/) {}
  /// Every process's rows, on every process, in increasing id (sort_by_id).
  virtual void gather_by_id(IdRows& rows) { sort_by_id(rows); }
  /// Every process's rows on rank 0 alone, in increasing id; the others' become empty. With
  /// share_first, a sum in id order that rank 0 adds up and sends, where gather_by_id would put
  /// every row on every rank.
  virtual void collect_by_id(IdRows& rows) { sort_by_id(rows); }
  /// Rank 0's `values` on every process (each passes as many).
  virtual void share_first(std::span<Real> /*values*/) {}
  /// Every process's bytes, on every process, one after the other in rank order.
  virtual std::vector<std::byte> gather_bytes(const std::vector<std::byte>& mine) { return mine; }
  /// Every process's bytes one after the other in rank order, on rank 0 alone (the others get
  /// none): what the files need, without a copy of it on every rank.
  virtual std::vector<std::byte> collect_bytes(const std::vector<std::byte>& mine) { return mine; }
  /// Sends to[s] to neighbour s and returns what each neighbour sent this one (distributed only).
  virtual NeighbourBytes swap(const NeighbourBytes& /*to*/) { return {}; }
  /// Sends to[s] by route s of the last exchange (ExchangeResult::departed) and returns what came
  /// by each (distributed only).
  virtual std::vector<std::vector<std::byte>> route(const std::vector<std::vector<std::byte>>& /*to*/) {
    return {};
  }
  /// Moves the cuts between the processes' subdomains so that each holds an equal share of the
  /// measured work, when the busiest holds more than `threshold` times the mean: `work_s` is
  /// this process's compute time since the last call, shared among its particles at `owned` in
  /// proportion to `weight` (their estimated cost; equal shares when empty) -- the time measured,
  /// as LAMMPS' `balance ... weight time`, placed where the contacts are. The particles move at
  /// the next exchange. Returns the imbalance found (the busiest's work over the mean; 1 on one
  /// process). Collective; every process gets the same cuts.
  virtual Real balance(std::span<const Vec3> /*owned*/, std::span<const std::uint32_t> /*weight*/,
                       double /*work_s*/, Real /*min_width*/, Real /*threshold*/) {
    return 1;
  }
  /// Before the first exchange, while every process holds the same particles (at `x`): the
  /// cuts at equal shares of them, each subdomain at least `min_width` wide, so that a case that
  /// starts in one corner of its box (a flume's hopper) starts balanced. Every process computes
  /// the same cuts from the same particles; later calls, and a box without particles, change
  /// nothing.
  virtual void start_cuts(std::span<const Vec3> /*x*/, Real /*min_width*/) {}
  /// Where this process's subdomain starts and ends along the split axis (the box on one).
  virtual std::array<Real, 2> subdomain() const {
    return {-std::numeric_limits<Real>::infinity(), std::numeric_limits<Real>::infinity()};
  }
  /// Where each ghost's j-side terms go (distributed only; valid until the next build_ghosts).
  virtual const std::vector<GhostOrigin>& ghost_origins() const { return no_origins_; }
  /// For each owned particle, whether it has a ghost here or on a neighbour, whose terms come
  /// back as records (distributed only; valid until the next build_ghosts).
  virtual const std::vector<std::uint8_t>& exported() const { return no_flags_; }
  /// The owned particles whose ghosts neighbour `slot` holds, in the order it appended them: a
  /// record that comes back from it names its ghost by this list's entry (distributed only).
  virtual const std::vector<std::uint32_t>& sent_to(int /*slot*/) const { return no_indices_; }
  /// Messages, bytes and time so far (zero on one process).
  virtual CommTraffic traffic() const { return {}; }
  /// The rank whose message is `text` (the lowest rank that has one) broadcasts it to all.
  virtual std::string first_message(const std::string& text) { return text; }

 private:
  std::vector<GhostOrigin> no_origins_;
  std::vector<std::uint8_t> no_flags_;
  std::vector<std::uint32_t> no_indices_;
};

/// Single-process communication: ghosts are periodic images of this process's own particles.
class SerialComm final : public Comm {
 public:
  ExchangeResult exchange(ParticleStore& ps, const Box& box) override;
  void build_ghosts(ParticleStore& ps, const Box& box, Real cutoff) override;
  void update_ghosts(ParticleStore& ps) override { ps.update_ghosts(); }
  /// Nothing to add: the images hold no force (their terms went to their owners, local_images).
  void reverse_forces(ParticleStore&) override {}
  bool local_images() const override { return true; }
  void move_images(ParticleStore& ps, std::size_t begin, std::size_t end) override {
    ps.update_image_positions(begin, end);
  }
};

/// The Comm of this process: MpiComm over MPI_COMM_WORLD once processes::start has initialised
/// MPI (a run under mpirun, in a build with TALUS_MPI), SerialComm otherwise.
std::unique_ptr<Comm> make_comm(const Box& box);

/// The process's part in a run over MPI ranks.
namespace processes {
/// Whether this build runs over MPI ranks (TALUS_MPI at build time).
bool built_with_mpi();
/// Initialises MPI when this process was started by mpirun (or srun) and the build has MPI;
/// returns whether it did. Call once, first thing in main.
bool start(int& argc, char**& argv);
/// Finalises MPI if start initialised it (normal exit).
void finish();
/// Ends every rank at once after an error on this one (MPI_Abort), so that none waits for ever
/// on a message this one will not send; does nothing without MPI.
void abort_all(int code);
/// Waits until every rank has come here (nothing without MPI).
void barrier();
/// This process's rank and the number of ranks (0 and 1 without MPI).
int rank();
int count();
}  // namespace processes

}  // namespace talus
