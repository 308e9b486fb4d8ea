// Built only with TALUS_MPI (CMakeLists.txt).
#include "domain/comm_mpi.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

#include <fmt/format.h>

#include "core/error.hpp"
#include "domain/cuts.hpp"

namespace talus {

namespace {

// A message to the neighbour above is tagged up, to the one below down: with two ranks on a
// periodic axis both neighbours are the same rank, and with one its own, and the tags tell the
// two directions apart (MpiComm::swap).
constexpr int kTagUp = 1, kTagDown = 0;

void check_count(std::size_t bytes) {
  if (bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw Error(fmt::format("an MPI message of {} bytes (expected under 2 GiB: more ranks)", bytes));
}

// Adds the time since `start` to `seconds` when it goes out of scope (MpiComm::traffic).
struct MpiClock {
  double& seconds;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  ~MpiClock() { seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); }
};

}  // namespace

MpiComm::MpiComm(MPI_Comm comm, const Box& box) : comm_(comm), box_(box) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  const bool wrap = box.periodic[0];
  if (rank_ > 0 || wrap) nbr_[0] = (rank_ + size_ - 1) % size_;
  if (rank_ + 1 < size_ || wrap) nbr_[1] = (rank_ + 1) % size_;
  for (int r = 1; r < size_; ++r)
    cuts_.push_back(box.lo.x + box.length(0) * static_cast<Real>(r) / static_cast<Real>(size_));
}

Real MpiComm::cut(int r) const {
  if (r <= 0) return -std::numeric_limits<Real>::infinity();
  if (r >= size_) return std::numeric_limits<Real>::infinity();
  return cuts_[static_cast<std::size_t>(r - 1)];
}

void MpiComm::set_cuts(std::vector<Real> inner) {
  if (inner.size() != cuts_.size() || !std::is_sorted(inner.begin(), inner.end()))
    throw Error(fmt::format("{} cuts for {} ranks, or not increasing", inner.size(), size_));
  cuts_moved_ = cuts_moved_ || inner != cuts_;
  cuts_ = std::move(inner);
}

int MpiComm::slab_of(Real x) const {
  return static_cast<int>(std::upper_bound(cuts_.begin(), cuts_.end(), x) - cuts_.begin());
}

ExchangeResult MpiComm::exchange(ParticleStore& ps, const Box& box) {
  ExchangeResult res;
  std::vector<std::uint8_t> remove = wrap_into_box(ps, box);
  // The removed mass in id order over every rank (before the first call every rank holds the
  // same particles, and counts them once, alone).
  IdRows gone;
  for (std::size_t i = 0; i < ps.n_owned(); ++i)
    if (remove[i]) gone.add(ps.id[i], {ps.mass[i]});
  if (!scattered_)
    sort_by_id(gone);
  else if (any(gone.size() > 0))
    gather_by_id(gone);
  res.removed = gone.size();
  for (std::size_t k = 0; k < gone.size(); ++k) res.removed_mass += gone.row(k)[0];

  // Between builds a particle moves under half the skin: to a neighbour's slab at most. After
  // the cuts moved, it may belong to any rank: every rank is a route then.
  by_rank_ = cuts_moved_;
  cuts_moved_ = false;
  std::vector<std::vector<std::byte>> out(by_rank_ ? static_cast<std::size_t>(size_) : 2);
  res.departed.resize(out.size());
  for (std::size_t i = 0; i < ps.n_owned(); ++i) {
    if (remove[i]) continue;
    const int r = slab_of(ps.x[i].x);
    if (r == rank_) continue;
    remove[i] = 1;
    if (!scattered_) continue;  // another rank keeps its own copy
    const int s = by_rank_ ? r : r == nbr_[0] ? 0 : r == nbr_[1] ? 1 : -1;
    if (s < 0)
      throw Error(fmt::format(
          "particle id {} at x = {} m moved from the subdomain of rank {} past its neighbour's, to rank {}'s "
          "(a particle moves under half the skin between builds: its state is not sound)",
          ps.id[i].value, ps.x[i].x, rank_, r));
    ps.pack(i, out[static_cast<std::size_t>(s)]);
    res.departed[static_cast<std::size_t>(s)].push_back(ps.id[i]);
  }
  ps.remove_owned(remove);
  if (scattered_) {
    const std::size_t size = ParticleStore::packed_size();
    for (const auto& bytes : route(out))
      for (std::size_t b = 0; b + size <= bytes.size(); b += size) ps.unpack(bytes.data() + b, false);
  }
  scattered_ = true;
  return res;
}

std::vector<std::vector<std::byte>> MpiComm::route(const std::vector<std::vector<std::byte>>& to) {
  if (!by_rank_) {
    if (to.size() != 2) throw Error(fmt::format("a route over {} neighbours (expected 2)", to.size()));
    const NeighbourBytes in = swap({to[0], to[1]});
    return {in[0], in[1]};
  }
  const MpiClock clock{traffic_.mpi_s};
  ++traffic_.collectives;
  if (to.size() != static_cast<std::size_t>(size_))
    throw Error(fmt::format("a route over {} ranks (expected {})", to.size(), size_));
  std::vector<int> send_counts(to.size()), send_displs(to.size()), recv_counts(to.size()),
      recv_displs(to.size());
  std::vector<std::byte> send;
  for (std::size_t r = 0; r < to.size(); ++r) {
    send_displs[r] = static_cast<int>(send.size());
    send_counts[r] = static_cast<int>(to[r].size());
    send.insert(send.end(), to[r].begin(), to[r].end());
  }
  check_count(send.size());
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, comm_);
  std::size_t total = 0;
  for (std::size_t r = 0; r < to.size(); ++r) {
    recv_displs[r] = static_cast<int>(total);
    total += static_cast<std::size_t>(recv_counts[r]);
  }
  check_count(total);
  std::vector<std::byte> recv(total);
  MPI_Alltoallv(send.data(), send_counts.data(), send_displs.data(), MPI_BYTE, recv.data(),
                recv_counts.data(), recv_displs.data(), MPI_BYTE, comm_);
  std::vector<std::vector<std::byte>> in(to.size());
  for (std::size_t r = 0; r < to.size(); ++r)
    in[r].assign(recv.begin() + recv_displs[r], recv.begin() + recv_displs[r] + recv_counts[r]);
  return in;
}

Real MpiComm::balance(std::span<const Vec3> owned, std::span<const std::uint32_t> weight, double work_s,
                      Real min_width, Real threshold) {
  // The work along x: this rank's time, shared among its particles by their weights, binned;
  // summed on rank 0, which alone places the cuts (a sum reduced to every rank may differ in its
  // last bit between ranks, and the cuts must not).
  const MpiClock clock{traffic_.mpi_s};
  ++traffic_.collectives;
  const WorkBins bins = WorkBins::over(box_.lo.x, box_.length(0), min_width, size_);
  std::vector<double> hist(bins.count, 0.0);
  add_work(hist, bins, owned, weight, work_s);
  std::vector<double> works(static_cast<std::size_t>(size_));
  MPI_Gather(&work_s, 1, MPI_DOUBLE, works.data(), 1, MPI_DOUBLE, 0, comm_);
  std::vector<double> sum(bins.count, 0.0);
  MPI_Reduce(hist.data(), sum.data(), static_cast<int>(bins.count), MPI_DOUBLE, MPI_SUM, 0, comm_);
  // [imbalance, cuts...]
  std::vector<double> decision(static_cast<std::size_t>(size_), 0.0);
  if (rank_ == 0) {
    const double total = std::accumulate(works.begin(), works.end(), 0.0);
    const double busiest = *std::max_element(works.begin(), works.end());
    decision[0] = total > 0 ? busiest * size_ / total : 1.0;
    const std::vector<Real> cuts =
        decision[0] > threshold ? equal_work_cuts(sum, bins, size_, min_width) : cuts_;
    std::copy(cuts.begin(), cuts.end(), decision.begin() + 1);
  }
  MPI_Bcast(decision.data(), size_, MPI_DOUBLE, 0, comm_);
  set_cuts(std::vector<Real>(decision.begin() + 1, decision.end()));
  return decision[0];
}

void MpiComm::start_cuts(std::span<const Vec3> x, Real min_width) {
  if (scattered_ || x.empty()) return;
  const WorkBins bins = WorkBins::over(box_.lo.x, box_.length(0), min_width, size_);
  std::vector<double> hist(bins.count, 0.0);
  add_work(hist, bins, x, {}, static_cast<double>(x.size()));  // a unit of work a particle
  set_cuts(equal_work_cuts(hist, bins, size_, min_width));
}

void MpiComm::build_ghosts(ParticleStore& ps, const Box& box, Real cutoff) {
  ps.clear_ghosts();
  const Real len = box.length(0);
  if (size_ > 1 && len / size_ < 2 * cutoff)
    throw ConfigError(fmt::format(
        "[domain] {} ranks cut the {} m along x into slabs of {} m (expected >= 2 * (2 * largest radius + "
        "skin) = {} m each: at most {} ranks)",
        size_, len, len / size_, 2 * cutoff, std::max(1, static_cast<int>(std::floor(len / (2 * cutoff))))));
  for (int r = 0; r < size_; ++r) {
    const Real from = r == 0 ? box.lo.x : cut(r), to = r == size_ - 1 ? box.hi.x : cut(r + 1);
    if (to - from < 2 * cutoff * (1 - 1e-12))
      throw Error(fmt::format("rank {}'s slab [{}, {}) m is narrower than 2 cutoffs ({} m)", r, from, to,
                              2 * cutoff));
  }
  const std::size_t n = ps.n_owned();
  // Along x, to each neighbour: the particles within a cutoff of the cut between the two slabs,
  // or, across the box's periodic faces, those whose image lies within a cutoff of the box (the
  // images one process makes, SerialComm::build_ghosts, made on the rank beside them).
  NeighbourBytes out;
  std::array<std::vector<Vec3>, 2> shifts;
  const Real lo = cut(rank_), hi = cut(rank_ + 1);
  for (int s = 0; s < 2; ++s) {
    sent_[s].clear();
    if (nbr_[s] == MPI_PROC_NULL) continue;
    const bool across = s == 0 ? rank_ == 0 : rank_ == size_ - 1;  // the periodic face
    const Real shift = s == 0 ? len : -len;
    for (std::size_t i = 0; i < n; ++i) {
      const Real xa = ps.x[i].x;
      bool send;
      if (across) {
        const Real image = xa + shift;
        send = image >= box.lo.x - cutoff && image <= box.hi.x + cutoff;
      } else {
        send = s == 0 ? xa < lo + cutoff : xa >= hi - cutoff;
      }
      if (!send) continue;
      sent_[s].push_back(static_cast<std::uint32_t>(i));
      ps.pack(i, out[s]);
      shifts[s].push_back(across ? Vec3{shift, 0, 0} : Vec3{});
      put_bytes(out[s], shifts[s].back());
    }
  }
  const NeighbourBytes in = swap(out);
  shift_.clear();
  origins_.clear();
  const std::size_t size = ParticleStore::packed_size() + sizeof(Vec3);
  for (int s = 0; s < 2; ++s) {
    received_begin_[s] = ps.n_ghost();
    const auto& bytes = in[static_cast<std::size_t>(s)];
    std::uint32_t entry = 0;
    for (std::size_t b = 0; b + size <= bytes.size(); b += size, ++entry) {
      ps.unpack(bytes.data() + b, true);
      const std::byte* p = bytes.data() + b + ParticleStore::packed_size();
      const Vec3 shift = take_bytes<Vec3>(p);
      ps.x.back() += shift;
      ps.ghost_owner.back() = static_cast<std::uint32_t>(ps.size() - 1);  // itself (fold_images)
      shift_.push_back(shift);
      origins_.push_back({s, entry});
    }
    received_count_[s] = ps.n_ghost() - received_begin_[s];
  }
  add_images(ps, box, cutoff);
  // (a term on a local image goes to its source in the pair loop: only the particles sent to a
  // neighbour receive records)
  exported_.assign(n, 0);
  for (const auto& list : sent_)
    for (const std::uint32_t i : list) exported_[i] = 1;
}

void MpiComm::add_images(ParticleStore& ps, const Box& box, Real cutoff) {
  // Along y and z, periodic images here, of the owned particles and the ghosts so far, axis by
  // axis (edge and corner images too), by SerialComm's rule.
  const std::size_t n = ps.n_owned();
  image_source_.clear();
  for (int a = 1; a < 3; ++a) {
    if (!box.periodic[a]) continue;
    const Real la = box.length(a);
    const std::size_t upto = ps.size();
    for (std::size_t k = 0; k < upto; ++k) {
      for (const Real s : {la, -la}) {
        const Real image = ps.x[k][a] + s;
        if (!(image >= box.lo[a] - cutoff && image <= box.hi[a] + cutoff)) continue;
        Vec3 shift{};
        shift[a] = s;
        // its owner entry: its source's particle (owned, or a neighbour's ghost; fold_images)
        const std::uint32_t fold = k < n ? static_cast<std::uint32_t>(k) : ps.ghost_owner[k - n];
        ps.add_ghost(static_cast<std::uint32_t>(k), shift);
        ps.ghost_owner.back() = fold;
        shift_.push_back(shift);
        image_source_.push_back(static_cast<std::uint32_t>(k));
        origins_.push_back(k < n ? GhostOrigin{-1, static_cast<std::uint32_t>(k)} : origins_[k - n]);
      }
    }
  }
  // The index by source (a counting sort of the owned particles' images, in the order made).
  const std::size_t first_image = ps.n_ghost() - image_source_.size();
  own_image_offset_.assign(n + 1, 0);
  ghost_images_.clear();
  for (std::size_t k = 0; k < image_source_.size(); ++k) {
    if (image_source_[k] < n)
      ++own_image_offset_[image_source_[k] + 1];
    else
      ghost_images_.push_back(static_cast<std::uint32_t>(first_image + k));
  }
  for (std::size_t i = 0; i < n; ++i) own_image_offset_[i + 1] += own_image_offset_[i];
  own_images_.resize(own_image_offset_[n]);
  own_image_source_.resize(own_image_offset_[n]);
  std::vector<std::uint32_t> next(own_image_offset_.begin(), own_image_offset_.end() - 1);
  for (std::size_t k = 0; k < image_source_.size(); ++k)
    if (image_source_[k] < n) {
      const std::uint32_t e = next[image_source_[k]]++;
      own_images_[e] = static_cast<std::uint32_t>(first_image + k);
      own_image_source_[e] = image_source_[k];
    }
}

void MpiComm::move_images(ParticleStore& ps, std::size_t begin, std::size_t end) {
  const std::size_t n = ps.n_owned();
  // No ghosts of this Comm's last build_ghosts (a state loaded since, whose next step builds
  // anew): nothing to move.
  if (ps.n_ghost() != shift_.size() || own_image_offset_.size() != n + 1) return;
  Vec3* __restrict const x = ps.x.data();
  const std::uint32_t* __restrict const images = own_images_.data();
  const Vec3* __restrict const shift = shift_.data();
  const std::uint32_t* __restrict const source = own_image_source_.data();
  for (std::size_t e = own_image_offset_[begin], last = own_image_offset_[end]; e < last; ++e)
    x[n + images[e]] = x[source[e]] + shift[images[e]];
}

void MpiComm::update_ghosts(ParticleStore& ps) {
  const std::size_t each = 3 * sizeof(Vec3);
  NeighbourBytes out;
  for (int s = 0; s < 2; ++s) {
    out[s].reserve(sent_[s].size() * each);
    for (const std::uint32_t i : sent_[s]) {
      put_bytes(out[s], ps.x[i]);
      put_bytes(out[s], ps.v[i]);
      put_bytes(out[s], ps.omega[i]);
    }
  }
  // (each side knows what the other sends: one message a neighbour, without its size)
  const NeighbourBytes in =
      swap(out, std::array<std::size_t, 2>{received_count_[0] * each, received_count_[1] * each});
  const std::size_t n = ps.n_owned();
  for (int s = 0; s < 2; ++s) {
    const std::byte* p = in[static_cast<std::size_t>(s)].data();
    for (std::size_t e = 0; e < received_count_[s]; ++e) {
      const std::size_t g = received_begin_[s] + e;
      ps.x[n + g] = take_bytes<Vec3>(p) + shift_[g];
      ps.v[n + g] = take_bytes<Vec3>(p);
      ps.omega[n + g] = take_bytes<Vec3>(p);
    }
  }
  // The images of ghosts, after their sources (those of owned particles moved with them in the
  // kick, move_images): positions only, as there.
  const std::size_t first_image = received_count_[0] + received_count_[1];
  for (const std::uint32_t g : ghost_images_) ps.x[n + g] = ps.x[image_source_[g - first_image]] + shift_[g];
}

void MpiComm::combine(KickFlags& k) {
  const MpiClock clock{traffic_.mpi_s};
  ++traffic_.collectives;
  double v[8] = {static_cast<double>(k.moved),
                 static_cast<double>(k.bad),
                 -k.vlo.x,
                 -k.vlo.y,
                 -k.vlo.z,
                 k.vhi.x,
                 k.vhi.y,
                 k.vhi.z};
  MPI_Allreduce(MPI_IN_PLACE, v, 8, MPI_DOUBLE, MPI_MAX, comm_);
  k.moved = v[0] != 0;
  k.bad = v[1] != 0;
  k.vlo = {-v[2], -v[3], -v[4]};
  k.vhi = {v[5], v[6], v[7]};
}

Real MpiComm::max_all(Real v) {
  const MpiClock clock{traffic_.mpi_s};
  ++traffic_.collectives;
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_MAX, comm_);
  return v;
}

bool MpiComm::any(bool b) {
  const MpiClock clock{traffic_.mpi_s};
  ++traffic_.collectives;
  int v = b ? 1 : 0;
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT, MPI_MAX, comm_);
  return v != 0;
}

std::uint64_t MpiComm::sum_all(std::uint64_t v) {
  const MpiClock clock{traffic_.mpi_s};
  ++traffic_.collectives;
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_UINT64_T, MPI_SUM, comm_);
  return v;
}

void MpiComm::bounds(Vec3& lo, Vec3& hi) {
  const MpiClock clock{traffic_.mpi_s};
  ++traffic_.collectives;
  double l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
  MPI_Allreduce(MPI_IN_PLACE, l, 3, MPI_DOUBLE, MPI_MIN, comm_);
  MPI_Allreduce(MPI_IN_PLACE, h, 3, MPI_DOUBLE, MPI_MAX, comm_);
  lo = {l[0], l[1], l[2]};
  hi = {h[0], h[1], h[2]};
}

std::size_t MpiComm::gather_counts(int mine, std::vector<int>& counts, std::vector<int>& displs) {
  counts.assign(static_cast<std::size_t>(size_), 0);
  displs.assign(static_cast<std::size_t>(size_), 0);
  MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_);
  std::size_t total = 0;
  for (int r = 0; r < size_; ++r) {
    displs[static_cast<std::size_t>(r)] = static_cast<int>(total);
    total += static_cast<std::size_t>(counts[static_cast<std::size_t>(r)]);
  }
  return total;
}

void MpiComm::gather_by_id(IdRows& rows) { gather_rows(rows, true); }
void MpiComm::collect_by_id(IdRows& rows) { gather_rows(rows, false); }

void MpiComm::gather_rows(IdRows& rows, bool everyone) {
  const MpiClock clock{traffic_.mpi_s};
  ++traffic_.collectives;
  const int mine = static_cast<int>(rows.size());
  std::vector<int> counts, displs;
  const bool here = everyone || rank_ == 0;  // (the counts are on every rank: one Allgather)
  const std::size_t total = gather_counts(mine, counts, displs);
  check_count(total * rows.width * sizeof(Real));
  IdRows all;
  all.width = rows.width;
  if (here) {
    all.id.resize(total);
    all.values.resize(total * rows.width);
  }
  static_assert(sizeof(ParticleId) == sizeof(std::uint32_t));
  gatherv(rows.id.data(), mine, MPI_UINT32_T, all.id.data(), counts, displs, everyone);
  const int w = static_cast<int>(rows.width);
  for (int r = 0; r < size_; ++r) {
    counts[static_cast<std::size_t>(r)] *= w;
    displs[static_cast<std::size_t>(r)] *= w;
  }
  gatherv(rows.values.data(), mine * w, MPI_DOUBLE, all.values.data(), counts, displs, everyone);
  sort_by_id(all);
  rows = std::move(all);
}

void MpiComm::share_first(std::span<Real> values) {
  const MpiClock clock{traffic_.mpi_s};
  ++traffic_.collectives;
  check_count(values.size() * sizeof(Real));
  MPI_Bcast(values.data(), static_cast<int>(values.size()), MPI_DOUBLE, 0, comm_);
}

std::vector<std::byte> MpiComm::gather_bytes(const std::vector<std::byte>& mine) {
  return bytes_to(mine, true);
}
std::vector<std::byte> MpiComm::collect_bytes(const std::vector<std::byte>& mine) {
  return bytes_to(mine, false);
}

std::vector<std::byte> MpiComm::bytes_to(const std::vector<std::byte>& mine, bool everyone) {
  const MpiClock clock{traffic_.mpi_s};
  ++traffic_.collectives;
  check_count(mine.size());
  const int n = static_cast<int>(mine.size());
  std::vector<int> counts, displs;
  const std::size_t total = gather_counts(n, counts, displs);
  check_count(total);
  std::vector<std::byte> all(everyone || rank_ == 0 ? total : 0);
  gatherv(mine.data(), n, MPI_BYTE, all.data(), counts, displs, everyone);
  return all;
}

void MpiComm::gatherv(const void* send, int n, MPI_Datatype type, void* recv, const std::vector<int>& counts,
                      const std::vector<int>& displs, bool everyone) {
  if (everyone)
    MPI_Allgatherv(send, n, type, recv, counts.data(), displs.data(), type, comm_);
  else
    MPI_Gatherv(send, n, type, recv, counts.data(), displs.data(), type, 0, comm_);
}

NeighbourBytes MpiComm::swap(const NeighbourBytes& to) { return swap(to, std::nullopt); }

NeighbourBytes MpiComm::swap(const NeighbourBytes& to, std::optional<std::array<std::size_t, 2>> expect) {
  const MpiClock clock{traffic_.mpi_s};
  // Both ways at once, one message each: in[s] is what neighbour s sent this way (from below,
  // what it sent up). A receiver that knows the size posts its receive first; one that does not
  // takes the size from the message itself (MPI_Mprobe), so no message of sizes goes before.
  NeighbourBytes in;
  std::array<MPI_Request, 4> req{MPI_REQUEST_NULL, MPI_REQUEST_NULL, MPI_REQUEST_NULL, MPI_REQUEST_NULL};
  const auto tag_from = [](int s) { return s == 0 ? kTagUp : kTagDown; };  // neighbour s sends this way
  if (expect)
    for (const int s : {0, 1}) {
      if (nbr_[static_cast<std::size_t>(s)] == MPI_PROC_NULL) continue;
      auto& recv = in[static_cast<std::size_t>(s)];
      recv.resize((*expect)[static_cast<std::size_t>(s)]);
      check_count(recv.size());
      MPI_Irecv(recv.data(), static_cast<int>(recv.size()), MPI_BYTE, nbr_[static_cast<std::size_t>(s)],
                tag_from(s), comm_, &req[static_cast<std::size_t>(2 + s)]);
    }
  for (const int s : {0, 1}) {
    const int dest = nbr_[static_cast<std::size_t>(s)];
    if (dest == MPI_PROC_NULL) continue;
    const auto& send = to[static_cast<std::size_t>(s)];
    check_count(send.size());
    MPI_Isend(send.data(), static_cast<int>(send.size()), MPI_BYTE, dest, s == 1 ? kTagUp : kTagDown, comm_,
              &req[static_cast<std::size_t>(s)]);
    ++traffic_.messages;
    traffic_.bytes += send.size();
  }
  std::array<MPI_Status, 4> status;
  if (expect) {
    MPI_Waitall(4, req.data(), status.data());
    for (const int s : {0, 1}) {
      if (nbr_[static_cast<std::size_t>(s)] == MPI_PROC_NULL) continue;
      int got = 0;
      MPI_Get_count(&status[static_cast<std::size_t>(2 + s)], MPI_BYTE, &got);
      if (static_cast<std::size_t>(got) != in[static_cast<std::size_t>(s)].size())
        throw Error(fmt::format("rank {}: {} bytes from rank {} where {} were expected", rank_, got,
                                nbr_[static_cast<std::size_t>(s)], in[static_cast<std::size_t>(s)].size()));
    }
    return in;
  }
  for (const int s : {0, 1}) {
    const int src = nbr_[static_cast<std::size_t>(s)];
    if (src == MPI_PROC_NULL) continue;
    MPI_Message message;
    MPI_Mprobe(src, tag_from(s), comm_, &message, &status[0]);
    int count = 0;
    MPI_Get_count(&status[0], MPI_BYTE, &count);
    auto& recv = in[static_cast<std::size_t>(s)];
    recv.resize(static_cast<std::size_t>(count));
    MPI_Mrecv(recv.data(), count, MPI_BYTE, &message, MPI_STATUS_IGNORE);
  }
  MPI_Waitall(2, req.data(), MPI_STATUSES_IGNORE);
  return in;
}

std::string MpiComm::first_message(const std::string& text) {
  const MpiClock clock{traffic_.mpi_s};
  ++traffic_.collectives;
  int from = text.empty() ? size_ : rank_;
  MPI_Allreduce(MPI_IN_PLACE, &from, 1, MPI_INT, MPI_MIN, comm_);
  if (from == size_) return {};
  std::uint64_t len = text.size();
  MPI_Bcast(&len, 1, MPI_UINT64_T, from, comm_);
  std::string out = rank_ == from ? text : std::string(len, '\0');
  MPI_Bcast(out.data(), static_cast<int>(len), MPI_CHAR, from, comm_);
  return out;
}

}  // namespace talus
