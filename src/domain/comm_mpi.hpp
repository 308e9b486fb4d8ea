#pragma once
/// Communication over MPI ranks (built with TALUS_MPI): the box cut into slabs along x, one a
/// rank. Each rank owns the particles whose centres lie in its slab; particles that cross a cut
/// move to the neighbour at the next build, with their contact histories (System::rebuild);
/// ghosts are the neighbours' particles within a cutoff of the slab (periodic images across the
/// box's x faces among them) and this rank's own periodic images along y and z. A pair is
/// computed once, on the rank that owns its lower-id particle; a term on a local image goes to
/// its source, as on one process; the j-side terms that land on a neighbour's ghost travel back
/// to its owner as records with the key of the row they came from, and every owner adds the
/// terms of its boundary particles in that key's order: the order one process adds them in
/// (System::settle_records). So every force, and every sum, has the same bits on
/// any number of ranks.
#include <mpi.h>

#include <array>
#include <optional>
#include <span>
#include <vector>

#include "domain/comm.hpp"

namespace talus {

class MpiComm final : public Comm {
 public:
  /// Slabs of equal width along x of `box`, one a rank of `comm` (used, not owned: the caller
  /// initialises and finalises MPI), until balance moves the cuts.
  MpiComm(MPI_Comm comm, const Box& box);

  /// The first call keeps, of the particles every rank built alike, those of this rank's slab;
  /// later ones send the particles that left the slab to the neighbour whose slab they are in.
  ExchangeResult exchange(ParticleStore& ps, const Box& box) override;
  void build_ghosts(ParticleStore& ps, const Box& box, Real cutoff) override;
  void update_ghosts(ParticleStore& ps) override;
  /// Nothing: ghosts take no force (their terms travel as records, System::settle_records).
  void reverse_forces(ParticleStore&) override {}
  bool local_images() const override { return false; }
  /// The images along y and z take their source's terms in the pair loop, as one process's do:
  /// only the neighbours' ghosts, and the particles they copy, settle their terms as records.
  bool fold_images() const override { return true; }
  /// The images of owned particles (update_ghosts moves those of the neighbours' ghosts).
  void move_images(ParticleStore& ps, std::size_t begin, std::size_t end) override;

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  bool distributed() const override { return true; }
  void combine(KickFlags& k) override;
  Real max_all(Real v) override;
  bool any(bool b) override;
  std::uint64_t sum_all(std::uint64_t v) override;
  void bounds(Vec3& lo, Vec3& hi) override;
  void gather_by_id(IdRows& rows) override;
  void collect_by_id(IdRows& rows) override;
  void share_first(std::span<Real> values) override;
  std::vector<std::byte> gather_bytes(const std::vector<std::byte>& mine) override;
  std::vector<std::byte> collect_bytes(const std::vector<std::byte>& mine) override;
  NeighbourBytes swap(const NeighbourBytes& to) override;
  std::vector<std::vector<std::byte>> route(const std::vector<std::vector<std::byte>>& to) override;
  /// From the measured work of every rank, binned along x (a histogram reduced to rank 0), rank
  /// 0 places the cuts at equal shares of the total, each slab at least `min_width` wide
  /// (domain/cuts.hpp), and sends them to all.
  Real balance(std::span<const Vec3> owned, std::span<const std::uint32_t> weight, double work_s,
               Real min_width, Real threshold) override;
  void start_cuts(std::span<const Vec3> x, Real min_width) override;
  std::array<Real, 2> subdomain() const override {
    return {rank_ == 0 ? box_.lo.x : cut(rank_), rank_ == size_ - 1 ? box_.hi.x : cut(rank_ + 1)};
  }
  const std::vector<GhostOrigin>& ghost_origins() const override { return origins_; }
  const std::vector<std::uint8_t>& exported() const override { return exported_; }
  const std::vector<std::uint32_t>& sent_to(int slot) const override { return sent_[slot]; }
  std::string first_message(const std::string& text) override;
  CommTraffic traffic() const override { return traffic_; }

  /// The slab of rank r along x: [cut(r), cut(r + 1)), the first open below, the last above.
  Real cut(int r) const;
  /// Sets the cuts between the slabs (size() - 1 of them, increasing; tests): the particles move
  /// at the next exchange.
  void set_cuts(std::vector<Real> inner);

 private:
  int slab_of(Real x) const;
  /// swap with the sizes to receive known to both sides (`expect`: from each neighbour): the
  /// receives are posted before the sends (a message of another size is an error).
  NeighbourBytes swap(const NeighbourBytes& to, std::optional<std::array<std::size_t, 2>> expect);
  /// Every rank's count of `mine` (Allgather), their offsets one after the other, and the total.
  std::size_t gather_counts(int mine, std::vector<int>& counts, std::vector<int>& displs);
  /// gather_by_id (`everyone`) or collect_by_id; gather_bytes or collect_bytes.
  void gather_rows(IdRows& rows, bool everyone);
  std::vector<std::byte> bytes_to(const std::vector<std::byte>& mine, bool everyone);
  /// MPI_Allgatherv (`everyone`) or MPI_Gatherv to rank 0 of `n` elements of `type` a rank.
  void gatherv(const void* send, int n, MPI_Datatype type, void* recv, const std::vector<int>& counts,
               const std::vector<int>& displs, bool everyone);
  /// The periodic images along y and z that build_ghosts makes here.
  void add_images(ParticleStore& ps, const Box& box, Real cutoff);
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  std::array<int, 2> nbr_{MPI_PROC_NULL, MPI_PROC_NULL};
  Box box_;
  bool scattered_ = false;
  // The cuts between the slabs (cuts_[r - 1] below rank r), whether they moved since the last
  // exchange (which then sends each particle to its rank, wherever it is: by_rank_), and whether
  // the last exchange's routes are ranks rather than the two neighbours.
  std::vector<Real> cuts_;
  bool cuts_moved_ = false, by_rank_ = false;
  // Ghost bookkeeping of the last build_ghosts: the owned particles sent to each neighbour (in
  // the order the neighbour appended them), the ghost numbers received from each, each ghost's
  // shift from the position its source has, and the source of each local image.
  std::array<std::vector<std::uint32_t>, 2> sent_;
  std::array<std::size_t, 2> received_begin_{0, 0}, received_count_{0, 0};
  std::vector<Vec3> shift_;
  std::vector<std::uint32_t> image_source_;  // ghost numbers from received_count_ on
  // The images by source: owned i's are ghost numbers own_images_[own_image_offset_[i] ..
  // own_image_offset_[i + 1]) (move_images; own_image_source_ holds i beside each, so that the
  // images of a range of owners are one loop); those of ghosts, in the order they were made
  // (update_ghosts, after their sources).
  std::vector<std::uint32_t> own_image_offset_, own_images_, own_image_source_, ghost_images_;
  std::vector<GhostOrigin> origins_;
  std::vector<std::uint8_t> exported_;
  CommTraffic traffic_;
};

}  // namespace talus
