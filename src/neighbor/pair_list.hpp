#pragma once
/// Half neighbour list with a slot of contact history beside each entry: a fixed number of Reals
/// a pair, as many as the contact law declares (contact_history_size), opaque here. A pair
/// (i, j) appears once, with i owned and id_i < id_j (j owned or a ghost), so the order of a pair
/// never depends on indices that a re-sort changes. Force accumulation is deterministic: i's side
/// is summed in its row order; j's side is recorded, for closed pairs only, in per-thread buffers
/// that together hold the closed pairs in increasing pair order, and every particle adds its
/// j-side terms in that order (the pair-force loop of the contact layer).
#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/binary_io.hpp"
#include "core/particle_store.hpp"
#include "neighbor/cell_grid.hpp"

namespace talus {

/// A closed contact whose history was saved, keyed by the ids of its particles (id_a < id_b);
/// `pair` is its entry in the list it was saved from.
struct SavedContact {
  ParticleId a, b;
  std::uint32_t pair;
};

/// The histories of a list, row by row, each row's ordered by id_b, with an index by id_a: the
/// contacts of particle a are contacts[start[a] .. start[a] + count[a]) (ids at or above
/// start.size() have none); contact q's history is history[q * history_size ...] (history_size
/// Reals).
struct SavedHistories {
  std::vector<SavedContact> contacts;
  std::vector<Real> history;
  std::size_t history_size = 0;
  std::vector<std::uint32_t> start, count;
  bool empty() const { return contacts.empty(); }
};

class PairList {
 public:
  /// A list whose pairs each keep `history_size` Reals of contact history (zero after a build).
  explicit PairList(std::size_t history_size = 0) : history_size_(history_size) {}
  std::size_t history_size() const { return history_size_; }

  /// Rebuilds from a grid over all particles (owned and ghosts) with cell edge >= 2 r_max + skin.
  /// Throws Error where the list would hold more than kMaxPairs (check_size).
  void build(const ParticleStore& ps, const CellGrid& grid, Real skin);
  /// The most pairs one list holds: pair numbers are 32-bit, and the contact law's lanes gather
  /// with signed 32-bit indices.
  static constexpr std::size_t kMaxPairs = 0x7fffffff;
  /// Throws Error naming the count and the limit where `pairs` > kMaxPairs.
  static void check_size(std::size_t pairs);
  /// The active histories, keyed by particle ids (before particles move between indices).
  SavedHistories save_history(const ParticleStore& ps) const;
  /// Puts saved histories back onto the matching pairs of the new list.
  void restore_history(const ParticleStore& ps, const SavedHistories& saved);

  std::size_t n_pairs() const { return j.size(); }
  std::size_t n_rows() const { return offset.empty() ? 0 : offset.size() - 1; }

  std::vector<std::uint32_t> offset;  // row i: pairs [offset[i], offset[i+1])
  std::vector<std::uint32_t> j;       // partner index of each pair
  std::vector<std::uint32_t> row;     // and its row (the owned particle i)
  // Pair p's history: history_size() Reals from history[p * history_size()] (all zero while the
  // pair is open). One array, the slots side by side: the force loop streams only what its law
  // keeps (three Reals a pair without a rolling spring).
  std::vector<Real> history;
  Real* slot(std::size_t p) { return history.data() + p * history_size_; }
  const Real* slot(std::size_t p) const { return history.data() + p * history_size_; }
  /// Whether pair p's slot holds anything but zeros.
  bool has_history(std::size_t p) const {
    const Real* h = slot(p);
    for (std::size_t r = 0; r < history_size_; ++r)
      if (h[r] != 0) return true;
    return false;
  }
  std::vector<std::uint8_t> touching;  // closed at the last force evaluation
  /// Open pairs that cannot have closed are skipped by the force loop without reading their
  /// particles. The caller keeps a travel T, a bound on how far any particle can have moved since
  /// the build (System: the sum over steps of max |v| dt, with rounding margins). A pair found
  /// open with gap g = |x_i - x_j| - (r_i + r_j) at travel T_c cannot touch while
  /// 2 (T - T_c) < g, since each sphere has moved at most T - T_c: recheck[p] = T_c + g/2, less a
  /// margin for the rounding of g (recheck_margin). Zero after a build (T starts at zero): every
  /// pair is checked at the first evaluation. Skipping only pairs that are provably apart changes
  /// no result, to the bit. Single precision, rounded down (and T rounded up where it is
  /// compared), so a pair is only ever checked early, by at most an ulp (1.2e-7 m below T = 1 m,
  /// against gaps of 1e-4 m): half the bytes the scan streams per entry.
  std::vector<float> recheck;
  Real recheck_margin = 0;  // m, set by the owner of the positions (System: from the box size)
  /// Checks every pair at the next evaluation (for callers that move particles without a travel).
  void recheck_all() { std::fill(recheck.begin(), recheck.end(), 0.0f); }

  /// The j sides of the closed pairs of one thread's rows, in pair order, queued by the share of
  /// the particle that takes them (scratch of the force loop, kept to reuse its memory). Open
  /// pairs cost nothing here: most list entries are apart. One cache line or more per queue:
  /// each thread appends only to its own, and neighbouring vector headers written by two cores
  /// would pass a line back and forth on every append.
  struct alignas(64) JSide {
    // the first `count` entries (the arrays only grow, so that a pass does not clear what it then
    // overwrites, and whole vectors of terms are stored at once)
    std::vector<std::uint32_t> k;    // the partner index
    std::vector<Vec3> force;         // on k, N
    std::vector<Vec3> torque;        // on k, N m
    std::vector<std::uint32_t> row;  // the row's particle (kept only with keep_rows)
    std::size_t count = 0;
    void clear() { count = 0; }
    /// Room for `more` entries past count (their rows too, with `rows`).
    void make_room(std::size_t more, bool rows) {
      const std::size_t need = count + more;
      if (k.size() < need || (rows && row.size() < need)) grow(need, rows);
    }
    void grow(std::size_t need, bool rows);  // (out of line: make_room's rare branch)
    void push(std::uint32_t to, const Vec3& f, const Vec3& t, std::uint32_t from, bool rows) {
      make_room(1, rows);
      k[count] = to;
      force[count] = f;
      torque[count] = t;
      if (rows) row[count] = from;
      ++count;
    }
  };
  /// jside[t][d]: from the rows of thread t's share to the particles of share d.
  std::vector<std::vector<JSide>> jside;
  /// deferred[d]: the j-side terms that share d's pass set aside rather than add (those of the
  /// particles flagged to pair_j_sides), in the order it read them.
  using Deferred = JSide;
  std::vector<Deferred> deferred;
  /// Whether the j-side queues keep each term's row (for deferred terms: a distributed Comm).
  bool keep_rows = false;
  /// ParticleStore::alike() of the particles the list was built over (a particle's material,
  /// radius, mass and fixed flag never change in place: only a rebuild changes the particles).
  bool particles_alike = false;
  /// The closed pairs of thread t's rows, found by the scan of the force loop, as (row, pair) in
  /// pair order (scratch, kept to reuse its memory; a cache line or more each, as JSide).
  struct alignas(64) ClosedPairs {
    // the first `count` entries: the closed pairs (the vectors only grow, so that a step does not
    // clear what the next one overwrites)
    std::vector<std::uint32_t> row, pair;
    std::size_t count = 0;
    std::vector<std::uint32_t> due;  // the pairs to check this time
    // the due pairs found open, their squared distances and radius sums: their rechecks are
    // computed a vector at a time after the scan
    std::vector<std::uint32_t> open;
    std::vector<Real> open_d2, open_rsum;
  };
  std::vector<ClosedPairs> closed;
  /// Queues for a team of `threads`; each thread empties its own at the start of its i-side pass
  /// (pair_i_sides).
  void prepare_j_sides(int threads) {
    const auto nt = static_cast<std::size_t>(threads);
    if (jside.size() < nt) jside.resize(nt);
    if (closed.size() < nt) closed.resize(nt);
    for (auto& from : jside)
      if (from.size() < nt) from.resize(nt);
    if (deferred.size() != nt) deferred.resize(nt);
  }

  /// A build's candidates in cell order, one array per coordinate (so that a vector of them loads
  /// as one): positions and radii, with their
  /// ids and their particle numbers (CellGrid::order).
  struct CellOrder {
    const Real* x;
    const Real* y;
    const Real* z;
    const Real* reach;  // radius, m (the build adds each row's own radius and the skin)
    const std::uint32_t* id;
    const std::uint32_t* sorted;
  };

 private:
  void save_row(const ParticleStore& ps, std::size_t i, std::uint32_t q, SavedHistories& saved) const;
  std::size_t history_size_ = 0;
  std::vector<std::vector<std::uint32_t>> scratch_;  // per-thread partner lists of a build
  // the arrays of CellOrder
  std::vector<Real> cell_px_, cell_py_, cell_pz_;
  std::vector<Real> cell_reach_;
  std::vector<std::uint32_t> cell_id_;
};

}  // namespace talus
