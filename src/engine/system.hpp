#pragma once
/// The simulated system and its step. System owns the parts (particles, box, communication,
/// contact laws, walls, gravity, neighbour lists) and advances them with velocity Verlet:
///
///   integrate first half (v += F/m dt/2; x += v dt; same for rotation)
///   walls appear or vanish at their times
///   if a particle moved more than skin/2 (or the walls changed): exchange, sort, ghosts, lists
///   else: update ghosts
///   zero forces; gravity; pair forces; ghost forces back to owners; wall forces
///   integrate second half; check for NaN / runaway velocity
#include <algorithm>
#include <array>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "contact/contact_table.hpp"
#include "core/gravity.hpp"
#include "core/kick.hpp"
#include "core/parallel.hpp"
#include "core/particle_store.hpp"
#include "core/timers.hpp"
#include "domain/box.hpp"
#include "domain/comm.hpp"
#include "engine/load_balance.hpp"
#include "engine/travel_bound.hpp"
#include "geometry/wall.hpp"
#include "geometry/wall_contacts.hpp"
#include "neighbor/cell_grid.hpp"
#include "neighbor/pair_list.hpp"

namespace talus {

struct SystemSettings {
  Real dt = 1e-6;      // s
  Real skin = 1e-3;    // m
  int sort_every = 1;  // neighbour builds between cell-order sorts (0: never)
  // Over MPI ranks, the cuts between the slabs move by measured work at the first build this
  // many steps after the last check (0: never), when the busiest rank has more than
  // balance_threshold times the mean work (Comm::balance).
  std::int64_t balance_every = 1000;
  Real balance_threshold = 1.05;
  Real max_velocity = 100;  // m/s
};

struct Energy {
  Real translational = 0;  // J, owned particles
  Real rotational = 0;     // J
};

class System {
 public:
  System(Box box, ContactTable contacts, std::vector<Wall> walls, GravitySchedule gravity,
         SystemSettings settings, std::unique_ptr<Comm> comm = std::make_unique<SerialComm>());

  /// Builds lists and computes the forces at the current state; call once before step().
  void setup();
  /// Writes the whole dynamic state, the same on any number of processes: every owned particle
  /// in increasing id (with the forces of the last evaluation), its position at the last build,
  /// every contact history by particle ids, the clock, counters, gravity and wall lifetimes
  /// (collective over ranks, and written whole on rank 0 alone, which writes the file: the other
  /// ranks' writers get the particles and histories of none; system_state.cpp). A System built
  /// from the same configuration that reads it with resume() instead of setup(), on any number
  /// of processes, continues bit for bit as this one would.
  void save_state(BinaryWriter& w) const;
  /// Instead of setup(): restores a state written by save_state(), and builds the lists of the
  /// last build again from its positions (the same lists, order and ghosts on any number of
  /// processes). Throws InputError naming what does not match this System's configuration.
  void resume(BinaryReader& r);
  /// Gravity from now on (the flume tilts when its hopper has settled).
  void set_gravity(GravitySchedule g) { gravity_ = std::move(g); }
  /// Sets when wall `index` exists (the gate is removed when the tilt is complete); the lists are
  /// rebuilt at the next step.
  void set_wall_lifetime(std::size_t index, Real add_time, Real remove_time) {
    walls_.at(index).set_lifetime(add_time, remove_time);
    rebuild_requested_ = true;
  }
  /// Advances one time step. Throws InstabilityError (step, particle id, state) on NaN/runaway.
  void step();
  /// Advances `steps` time steps: the same trajectory as calling step() that often, faster
  /// (state in between is not observable, so half-kicks of neighbouring steps share a pass).
  void advance(std::int64_t steps);

  Energy kinetic_energy() const;
  /// Number of closed contacts at the last force evaluation (over every process: collective, as
  /// kinetic_energy, wall_force and n_particles are).
  std::size_t pair_contacts() const;
  std::size_t wall_contacts() const;
  /// Owned particles over every process.
  std::size_t n_particles() const;
  /// Where a rank's time inside MPI went, s: the step's collective decision (the kick's flags,
  /// Comm::combine), the ghost update, the force records (settle_records); the rest of
  /// CommTraffic::mpi_s is builds, balance checks and the outputs' gathers. Each is mostly
  /// waiting for the slowest rank to reach that point of the step.
  struct MpiWaits {
    double flags_s = 0, ghosts_s = 0, records_s = 0;
  };
  /// Each rank's owned particles and traffic so far, in rank order (collective; one entry on one
  /// process).
  struct RankTraffic {
    std::uint64_t owned = 0;
    CommTraffic traffic;
    std::array<Real, 2> slab{};  // its subdomain along x now, m (Comm::subdomain)
    MpiWaits waits;
  };
  std::vector<RankTraffic> traffic_by_rank() const;
  Comm& comm() { return *comm_; }
  const Comm& comm() const { return *comm_; }
  std::size_t n_builds() const { return n_builds_; }
  /// Over MPI ranks: the busiest rank's work over the mean at the last balance check (1 before
  /// the first and on one process), how often the cuts moved, and this rank's slab along x.
  Real load_imbalance() const { return imbalance_; }
  std::size_t rebalances() const { return rebalances_; }
  /// How many of those moved the particles between two builds (System::move_cuts_now).
  std::size_t rebalances_between_builds() const { return moves_between_builds_; }
  /// The bound on how far any particle has moved since the last build that the pair loop's skip
  /// of open pairs uses (PairList::recheck), m.
  Real pair_travel() const { return travel_; }
  /// The rounding margins of the travel bound and the skin test, fixed at the last build.
  const TravelMargins& margins() const { return margins_; }
  /// Force taken by each wall at the last evaluation, N: minus the sum of its contacts' forces on
  /// the particles, in entry order (summed when asked for, not every step: it is a serial pass
  /// over entries that the threads wrote).
  std::vector<Vec3> wall_force() const;

  /// This process's particles (owned, then ghosts).
  ParticleStore& particles() { return ps_; }
  const ParticleStore& particles() const { return ps_; }
  /// Every process's owned particles, for the files and the measurements: on one process its
  /// store itself; over MPI ranks, gathered to rank 0 in increasing id, valid until the next call,
  /// and empty on the other ranks, which write nothing (io::writes_files). Rank 0 measures and
  /// sends the others what they decide by (FlumeRun::sample), so that no rank holds a copy of
  /// every particle. Collective.
  const ParticleStore& writer_particles() const;
  /// This process's owned particles, packed (ParticleStore::pack): a share of a state to keep on
  /// each rank (RunLoop's last good one), for writer_particles(packed) to gather when it is
  /// written.
  std::vector<std::byte> pack_owned() const;
  /// The same into `out` (its bytes replaced; its memory reused, so no second copy is made).
  void pack_owned(std::vector<std::byte>& out) const;
  /// The particles that every process packed (pack_owned; `mine` this one's), on rank 0 in
  /// increasing id; empty on the other ranks. Collective.
  ParticleStore writer_particles(const std::vector<std::byte>& mine) const;
  const Box& box() const { return box_; }
  const std::vector<Wall>& walls() const { return walls_; }
  const ContactTable& contacts() const { return table_; }
  const GravitySchedule& gravity() const { return gravity_; }
  const SystemSettings& settings() const { return settings_; }
  const PairList& pair_list() const { return pairs_; }
  const WallContactList& wall_contact_list() const { return wall_list_; }
  Real time() const { return time_; }
  std::int64_t step_count() const { return step_; }
  Real dt() const { return settings_.dt; }
  Timers& timers() { return timers_; }
  const Timers& timers() const { return timers_; }

  /// Particles removed at open boundaries so far, and their mass (kg).
  std::size_t removed_count() const { return removed_count_; }
  Real removed_mass() const { return removed_mass_; }
  /// Restores clock and counters (checkpoints; tests).
  void set_clock(Real time, std::int64_t step) {
    time_ = time;
    step_ = step;
  }
  void set_removed(std::size_t count, Real mass) {
    removed_count_ = count;
    removed_mass_ = mass;
  }
  /// Forces a neighbour rebuild before the next force evaluation.
  void request_rebuild() { rebuild_requested_ = true; }
  /// Largest particle radius, m (sets the cell size and ghost cutoff).
  Real max_radius() const;

 private:
  void choose_models();
  /// resume's first section: the clock, counters, gravity and wall lifetimes; returns whether
  /// the state was saved with a rebuild pending.
  bool read_clock(BinaryReader& r);
  /// advance() itself (which times it, for the load balance).
  void advance_steps(std::int64_t steps);
  /// Moves the cuts between the ranks' slabs by the work each measured since the last check
  /// (Comm::balance); the particles move at the exchange that follows. Returns whether the cuts
  /// moved.
  bool balance();
  /// The narrowest a rank's slab may be: two cutoffs (MpiComm::build_ghosts), with a margin for
  /// the rounding of the cuts.
  Real min_slab_width() const { return 2 * cutoff_ * (1 + 1e-9); }
  /// neighbor.sort_every must be 1 on more than one rank (ConfigError otherwise).
  void check_sort_every() const;
  /// Saves the histories (or takes those a resumed state left, resumed_histories_) and builds.
  void rebuild();
  /// Whether a balance check over ranks is due (neighbor.balance_every steps since the last).
  bool balance_due() const;
  /// Each particle's position, by id (increasing).
  struct PositionsById {
    std::vector<ParticleId> id;
    std::vector<Vec3> x;
  };
  struct Histories;
  /// The last build again with the cuts as they are now: ps_.x holds the build's positions (in
  /// the build's memory order where it did not sort); the histories `saved` go back by id, then
  /// every particle to its position in `now`, which holds each one this rank then owns.
  void repeat_last_build(Histories& saved, const PositionsById& now);
  /// After balance moved the cuts between two builds: the particles go to their new ranks now,
  /// by the last build repeated (repeat_last_build), not at the next build, which in a bed at
  /// rest may be many thousand steps away.
  void move_cuts_now();
  /// The build itself: exchange, cell sort (when `sort`), ghosts, pair and wall lists (the walls
  /// active at `time`) with `pairs` and `walls` put back, the travel margins.
  void build_lists(SavedHistories& pairs, std::vector<SavedWallContact>& walls, bool sort, Real time);
  /// The thread shares of the step's loops, by the work of each particle and the speed of each
  /// thread (after each rebuild; engine/load_balance.hpp).
  void update_split();
  void init_forces(const Vec3& g);
  /// First half-kick and drift; with finish_previous, the previous step's second half-kick too.
  /// Returns whether a particle moved more than half the skin since the last build.
  bool first_half(bool finish_previous);
  void second_half();
  void compute_forces();
  // The per-share pieces of the step, run by the thread that owns the share [begin, end)
  // (thread t of a team of nt): by first_half and compute_forces, one parallel pass each, or by
  // run_fused, which keeps one team over many steps.
  struct ShareCounts {
    std::size_t pairs = 0, walls = 0;
  };
  /// first_half's work on one share, with the refresh of its owners' local images, towards step
  /// `next_step` (its gravity).
  KickFlags kick_share(bool finish_previous, std::int64_t next_step, std::size_t begin, std::size_t end);
  /// compute_forces' first pass on share t at the given travel bound (wall_seconds: thread 0 adds
  /// its wall time).
  ShareCounts force_share_i(int t, Real travel, double& wall_seconds);
  /// compute_forces' second pass on one share.
  void force_share_j(int t, int nt);
  struct FusedResult {
    std::int64_t steps = 0;  // steps completed
    bool half = false;       // and one more whose first half is done, which needs a rebuild
    bool moved = false;      // (that step's skin test)
    bool bad = false;        // the last first half found an unstable particle
  };
  /// Up to max_steps steps in one parallel region, two barriers a step, until a step needs a
  /// rebuild (the caller finishes that one) or the steps run out. Needs local images.
  FusedResult run_fused(std::int64_t max_steps, bool finish_previous);
  struct FusedRun;
  /// Thread t's steps of run_fused, and what the team's results make of the System afterwards.
  void fused_thread(FusedRun& run, int t);
  void finish_fused(const FusedRun& run);
  /// The travel bound (engine/travel_bound.hpp) after a drift with the velocities of `k`, with
  /// pairs [offset[begin], offset[end]) checked again and the travel restarted once it is so long
  /// that its sum would round.
  Real advance_travel(Real travel, const KickFlags& k, std::size_t begin, std::size_t end);
  /// The rounding margins of the travel bound, from the extent of the particles at a build (or
  /// as a checkpoint saved them), and the travel restarted.
  void set_travel_margins(const TravelMargins& m);
  /// The owned particles' positions now as the last build's (x_built_, and x_at_build_ for the
  /// skin test).
  void keep_build_positions();

  /// After an exchange that moved particles between processes: the contact histories of those
  /// that left go with them, and those of the ones that came are added to `pairs` and `walls`.
  void move_histories(const ExchangeResult& ex, SavedHistories& pairs, std::vector<SavedWallContact>& walls);
  /// The j-side terms that the pair loop deferred (distributed Comm): to their owners, added in
  /// the order of the rows they came from.
  void settle_records();
  /// The first `count` terms of records_ added to their particles, each particle's in key order.
  void add_records(std::size_t count);

  [[noreturn]] void report_instability() const;
  bool walls_changed(Real t_old, Real t_new) const;

  ParticleStore ps_;
  Box box_;
  ContactTable table_;
  std::vector<Wall> walls_;
  GravitySchedule gravity_;
  SystemSettings settings_;
  std::unique_ptr<Comm> comm_;
  NormalKind pp_normal_ = NormalKind::hooke, pw_normal_ = NormalKind::hooke;
  RollingKind pp_rolling_ = RollingKind::none, pw_rolling_ = RollingKind::none;

  CellGrid grid_;
  PairList pairs_;
  WallContactList wall_list_;
  LineArray<Vec3f> x_at_build_;  // positions at the last build (KickArrays::x0)
  // The same, exact, and the step of that build: a checkpoint's resume builds the lists again
  // from them (system_state.cpp).
  std::vector<Vec3> x_built_;
  std::int64_t build_step_ = 0;
  bool build_sorted_ = false;  // the last build put the particles in cell order
  // Histories of a resumed state whose next step rebuilds (particles added or walls changed
  // since its last build): that rebuild puts them back instead of saving the (empty) lists'.
  struct Histories {
    SavedHistories pairs;
    std::vector<SavedWallContact> walls;
  };
  std::optional<Histories> resumed_histories_;
  // The rounding margins of the last build (from its positions' extent): a resume makes them
  // again from the build's positions, since the ones of a resumed run's positions could move a
  // rebuild by a step.
  TravelMargins margins_;
  // Bound on the distance any particle has moved since the last build relative to the centre of
  // each step's velocity box, m: the sum over steps of the box's half-diagonal times dt, each term
  // rounded up to whole kTravelQuantum so that the sum is exact (PairList::recheck).
  Real travel_ = 0;
  Real cutoff_ = 0;
  Real time_ = 0;
  std::int64_t step_ = 0;
  std::size_t n_builds_ = 0;
  std::size_t pair_contacts_ = 0, wall_contacts_count_ = 0;
  std::size_t removed_count_ = 0;
  Real removed_mass_ = 0;
  bool rebuild_requested_ = true;
  // The load balance over ranks: the step of the last check, the compute and MPI seconds then,
  // the imbalance it found and the moves of the cuts so far.
  std::int64_t balance_step_ = 0;
  double balance_compute_s_ = 0, balance_mpi_s_ = 0;
  double advance_s_ = 0, advance_mpi_s_ = 0;  // in advance() so far, and inside MPI there
  Real imbalance_ = 1;
  std::size_t rebalances_ = 0, moves_between_builds_ = 0;
  MpiWaits waits_;
  // Distributed only: each owned particle's place in the order of all (cell of the last sort,
  // then id), and which particles' j-side terms are deferred to settle_records (ghosts, and the
  // owned particles that have ghosts).
  std::vector<std::uint64_t> order_key_;
  std::vector<std::uint8_t> deferred_;
  // A deferred j-side term of an owned particle, by its slot among those that receive any
  // (record_slot_, made at each build; kNoSlot for the others), and settle_records' buffers,
  // kept so that a step allocates nothing.
  struct RecordTerm {
    std::uint32_t k;    // the particle's slot here; on the way, its entry in the receiver's sent_to
    std::uint64_t key;  // its row's place in the order of all (order_key_)
    Vec3 force, torque;
  };
  static constexpr std::uint32_t kNoSlot = 0xffffffffu;
  std::vector<std::uint32_t> record_slot_, record_owner_;
  std::vector<RecordTerm> records_, grouped_records_;   // (only grow: their sizes are no counts)
  std::array<std::vector<RecordTerm>, 2> records_out_;  // to each neighbour
  std::vector<std::uint32_t> record_start_;
  mutable ParticleStore gathered_;  // writer_particles over ranks (rank 0's)
  Split split_;
  ThreadBalance balance_;
  Timers timers_;
};

}  // namespace talus
