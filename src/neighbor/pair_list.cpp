// The neighbour list. Its candidate scan is compiled once per SIMD target (Google Highway,
// core/simd-inl.hpp) and runs on the best one the CPU has.
#include "neighbor/pair_list.hpp"

#include <omp.h>

#include <algorithm>

#include <fmt/format.h>
#include <cmath>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/simd.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "neighbor/pair_list.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>

#include "core/simd-inl.hpp"

HWY_BEFORE_NAMESPACE();
namespace talus {
namespace HWY_NAMESPACE {
namespace {

// The candidates q in [q0, q1) of a run of cells that are partners of particle i: a higher id
// (each pair once) and centres closer than r_i + skin + r_k (reach_i + reach[q]). Their numbers
// (sorted[q]) go to out, in q order; returns how many. out has room for q1 - q0 + kMaxRealLanes
// more. The distance is fma(dz, dz, fma(dy, dy, dx dx)) in every lane and in the one-lane loop,
// so every target lists the same pairs.
HWY_INLINE std::size_t partners_in_run(const PairList::CellOrder& c, std::size_t q0, std::size_t q1,
                                       const Vec3& xi, Real reach_i, std::uint32_t idi,
                                       std::uint32_t* __restrict out) {
  const Real* __restrict const px = c.x;
  const Real* __restrict const py = c.y;
  const Real* __restrict const pz = c.z;
  const Real* __restrict const reach = c.reach;
  const std::uint32_t* __restrict const id = c.id;
  const std::uint32_t* __restrict const sorted = c.sorted;
  std::size_t found = 0;
  const DReal d;
  const std::size_t lanes = hn::Lanes(d);
  if (lanes == 1) {
    for (std::size_t q = q0; q < q1; ++q) {
      const Real dx = px[q] - xi.x, dy = py[q] - xi.y, dz = pz[q] - xi.z;
      const Real d2 = std::fma(dz, dz, std::fma(dy, dy, dx * dx));
      const Real r = reach_i + reach[q];
      out[found] = sorted[q];
      found += (idi < id[q]) & (d2 < r * r);
    }
    return found;
  }
  // A vector at a time, the last one masked: no branch on a candidate (which half of them pass
  // the id test is a coin toss for the predictor).
  const hn::RebindToUnsigned<DReal> du;        // a 64-bit mask's lanes as integers
  const hn::Rebind<std::uint32_t, DReal> d32;  // the ids and numbers, one a double's lane
  const hn::RebindToSigned<DReal> di;
  const auto x = hn::Set(d, xi.x), y = hn::Set(d, xi.y), z = hn::Set(d, xi.z), ri = hn::Set(d, reach_i);
  const auto idv = hn::Set(d32, idi);
  const auto lane = hn::Iota(di, 0);  // once: Iota is a store and a reload, slow inside the loop
  for (std::size_t q = q0; q < q1; q += lanes) {
    const auto in = hn::RebindMask(d, lane < hn::Set(di, static_cast<std::int64_t>(q1 - q)));
    const auto dx = hn::MaskedLoad(in, d, px + q) - x;
    const auto dy = hn::MaskedLoad(in, d, py + q) - y;
    const auto dz = hn::MaskedLoad(in, d, pz + q) - z;
    const auto d2 = fma(d, dz, dz, fma(d, dy, dy, dx * dx));
    const auto r = ri + hn::MaskedLoad(in, d, reach + q);
    // the distance test's mask, moved to the 32-bit lanes (all ones or zero, narrowed)
    const auto near =
        hn::MaskFromVec(hn::TruncateTo(d32, hn::BitCast(du, hn::VecFromMask(d, hn::And(in, d2 < r * r)))));
    const auto in32 = hn::MaskFromVec(hn::TruncateTo(d32, hn::BitCast(du, hn::VecFromMask(d, in))));
    const auto m = hn::And(near, idv < hn::MaskedLoad(in32, d32, id + q));
    found += compress_store(hn::MaskedLoad(in32, d32, sorted + q), m, d32, out + found);
  }
  return found;
}

}  // namespace

// Rows [begin, end) listed into out from its start: each row's partners, in increasing id.
// Cells are numbered z fastest (CellGrid::linear), so the three cells (cx, cy, cz-1..cz+1) are one
// contiguous run of the sorted particles: nine runs cover the 27 neighbouring cells. Returns the
// count; offset[i + 1] is the count up to row i.
std::size_t ListRows(const PairList::CellOrder& c, const CellGrid& grid, const ParticleStore& ps, Real skin,
                     std::size_t begin, std::size_t end, std::vector<std::uint32_t>& out,
                     std::uint32_t* offset) {
  const auto dims = grid.dims();
  const std::span<const std::uint32_t> sorted = grid.order();
  std::size_t used = 0;
  const ParticleId* __restrict const id = ps.id.data();
  for (std::size_t i = begin; i < end; ++i) {
    const std::size_t row_start = used;
    const Vec3 xi = ps.x[i];
    const Real reach_i = ps.radius[i] + skin;
    const std::uint32_t idi = ps.id[i].value;
    const auto cell = grid.coords_of(xi);
    const int z0 = std::max(cell[2] - 1, 0), z1 = std::min(cell[2] + 1, dims[2] - 1);
    for (int dx = -1; dx <= 1; ++dx) {
      const int cx = cell[0] + dx;
      if (cx < 0 || cx >= dims[0]) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int cy = cell[1] + dy;
        if (cy < 0 || cy >= dims[1]) continue;
        const auto first = grid.cell(grid.linear(cx, cy, z0));
        const auto last = grid.cell(grid.linear(cx, cy, z1));
        const auto q0 = static_cast<std::size_t>(first.data() - sorted.data());
        const auto q1 = static_cast<std::size_t>(last.data() + last.size() - sorted.data());
        if (out.size() < used + (q1 - q0) + kMaxRealLanes) out.resize(2 * (used + (q1 - q0) + kMaxRealLanes));
        used += partners_in_run(c, q0, q1, xi, reach_i, idi, out.data() + used);
      }
    }
    // The row in increasing partner id (by insertion: a row holds a dozen partners or so). Its
    // i-side sum then follows the ids alone, not the cells the candidates were binned in: a rank's
    // grid covers its own subdomain and ghosts, whose cells need not line up with another rank
    // count's, and the same pair must add up the same way on any of them.
    std::uint32_t* __restrict const row = out.data() + row_start;
    const std::size_t len = used - row_start;
    for (std::size_t a = 1; a < len; ++a) {
      const std::uint32_t k = row[a];
      std::size_t b = a;
      for (; b > 0 && id[k] < id[row[b - 1]]; --b) row[b] = row[b - 1];
      row[b] = k;
    }
    offset[i + 1] = static_cast<std::uint32_t>(used);  // within the share, for now
  }
  return used;
}

}  // namespace HWY_NAMESPACE
}  // namespace talus
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace talus {

HWY_EXPORT(ListRows);

void PairList::JSide::grow(std::size_t need, bool rows) {
  const std::size_t size = std::max(need, 2 * k.size());  // doubling: appends stay amortised O(1)
  k.resize(size);
  force.resize(size);
  torque.resize(size);
  if (rows) row.resize(std::max(size, row.size()));
}

void PairList::check_size(std::size_t pairs) {
  if (pairs > kMaxPairs)
    throw Error(
        fmt::format("neighbour list: {} pairs in one process (at most {}: pair numbers are 32-bit); "
                    "run the case over more MPI ranks",
                    pairs, kMaxPairs));
}

void PairList::build(const ParticleStore& ps, const CellGrid& grid, Real skin) {
  particles_alike = ps.alike();
  const std::size_t n = ps.n_owned();
  const Vec3* __restrict const x = ps.x.data();
  const Real* __restrict const radius = ps.radius.data();
  const ParticleId* __restrict const id = ps.id.data();
  const std::span<const std::uint32_t> sorted = grid.order();
  // The candidates' positions, radii and ids copied into cell order: the scan of a cell run then
  // reads one contiguous stretch instead of jumping through the particle arrays (ghosts, which
  // follow the owned particles unsorted, most of all).
  const std::size_t m = sorted.size();
  for (auto* a : {&cell_px_, &cell_py_, &cell_pz_, &cell_reach_}) a->resize(m);
  cell_id_.resize(m);
  Real* __restrict const gx = cell_px_.data();
  Real* __restrict const gy = cell_py_.data();
  Real* __restrict const gz = cell_pz_.data();
  Real* __restrict const gr = cell_reach_.data();
  std::uint32_t* __restrict const gid = cell_id_.data();
  const CellOrder cells{gx, gy, gz, gr, gid, sorted.data()};
  parallel_for(m, [&](std::size_t q) {
    const std::uint32_t k = sorted[q];
    gx[q] = x[k].x;
    gy[q] = x[k].y;
    gz[q] = x[k].z;
    gr[q] = radius[k];
    gid[q] = id[k].value;
  });
  // One pass: each thread lists its contiguous share of rows into its own buffer, in row order;
  // the buffers are then copied one after the other, so the list is the same for any thread count.
  offset.assign(n + 1, 0);
  const int nt = threaded(n) ? omp_get_max_threads() : 1;
  if (scratch_.size() < static_cast<std::size_t>(nt)) scratch_.resize(nt);
  std::vector<std::size_t> used(static_cast<std::size_t>(nt),
                                0);  // a thread the team may not start lists none
  parallel_ranges(n, [&](std::size_t begin, std::size_t end) {
    const int t = threaded(n) ? omp_get_thread_num() : 0;
    const std::size_t count =
        HWY_DYNAMIC_DISPATCH(ListRows)(cells, grid, ps, skin, begin, end, scratch_[t], offset.data());
    used[static_cast<std::size_t>(t)] = count;
  });
  std::size_t base = 0;
  std::vector<std::size_t> start(nt, 0);
  for (int t = 0; t < nt; ++t) {
    start[t] = base;
    base += used[static_cast<std::size_t>(t)];
  }
  check_size(base);
  // Sized first (a list of the same length or shorter than the last one is not touched), then
  // each thread copies its rows' partners and clears their entries.
  j.resize(base);
  history.resize(base * history_size_);
  touching.resize(base);
  recheck.resize(base);
  row.resize(base);
  parallel_ranges(n, [&](std::size_t begin, std::size_t end) {
    const int t = threaded(n) ? omp_get_thread_num() : 0;
    const std::size_t p0 = start[t], p1 = p0 + used[static_cast<std::size_t>(t)];
    std::copy_n(scratch_[t].begin(), p1 - p0, j.begin() + static_cast<std::ptrdiff_t>(p0));
    std::fill(history.begin() + static_cast<std::ptrdiff_t>(p0 * history_size_),
              history.begin() + static_cast<std::ptrdiff_t>(p1 * history_size_), Real{0});
    std::fill(touching.begin() + p0, touching.begin() + p1, 0);
    std::fill(recheck.begin() + p0, recheck.begin() + p1, 0);
    std::uint32_t lo = static_cast<std::uint32_t>(p0);  // offset[begin], which the thread before sets
    for (std::size_t i = begin; i < end; ++i) {
      offset[i + 1] += static_cast<std::uint32_t>(p0);
      std::fill(row.begin() + lo, row.begin() + offset[i + 1], static_cast<std::uint32_t>(i));
      lo = offset[i + 1];
    }
  });
}

SavedHistories PairList::save_history(const ParticleStore& ps) const {
  // Each row's contacts are one particle's (id_a): counted per row, placed row after row, sorted
  // by id_b within the row, all threaded; the index by id is one write per row. A pair that is
  // not touching has no history (the force loop clears it as the pair opens), so the one-byte
  // flags are read first.
  SavedHistories saved;
  saved.history_size = history_size_;
  const std::size_t n = n_rows();
  std::uint32_t max_id = 0;
  for (std::size_t i = 0; i < n; ++i) max_id = std::max(max_id, ps.id[i].value);
  std::vector<std::uint32_t> begin(n + 1, 0);
  parallel_for(n, [&](std::size_t i) {
    std::uint32_t c = 0;
    for (std::uint32_t p = offset[i]; p < offset[i + 1]; ++p) c += touching[p] && has_history(p);
    begin[i + 1] = c;
  });
  for (std::size_t i = 0; i < n; ++i) begin[i + 1] += begin[i];
  saved.contacts.resize(begin[n]);
  saved.history.resize(begin[n] * history_size_);
  saved.start.assign(static_cast<std::size_t>(max_id) + 1, 0);
  saved.count.assign(static_cast<std::size_t>(max_id) + 1, 0);
  parallel_for(n, [&](std::size_t i) { save_row(ps, i, begin[i], saved); });
  return saved;
}

// Row i's contacts with history, from saved.contacts[q] on: listed, sorted by id_b, their slots
// copied in that order, and the row indexed by its id.
void PairList::save_row(const ParticleStore& ps, std::size_t i, std::uint32_t q,
                        SavedHistories& saved) const {
  const std::uint32_t q0 = q;
  for (std::uint32_t p = offset[i]; p < offset[i + 1]; ++p)
    if (touching[p] && has_history(p)) saved.contacts[q++] = {ps.id[i], ps.id[j[p]], p};
  std::sort(saved.contacts.begin() + q0, saved.contacts.begin() + q,
            [](const SavedContact& x, const SavedContact& y) { return x.b < y.b; });
  for (std::uint32_t c = q0; c < q; ++c)
    std::copy_n(slot(saved.contacts[c].pair), history_size_, saved.history.data() + c * history_size_);
  saved.start[ps.id[i].value] = q0;
  saved.count[ps.id[i].value] = q - q0;
}

void PairList::restore_history(const ParticleStore& ps, const SavedHistories& saved) {
  if (saved.empty()) return;
  if (saved.history_size != history_size_)
    throw Error("PairList::restore_history: histories of another size");
  const std::size_t n = n_rows();
  parallel_for(n, [&](std::size_t i) {
    const std::size_t a = ps.id[i].value;
    if (a >= saved.start.size() || saved.count[a] == 0) return;
    const auto first = saved.contacts.begin() + saved.start[a];
    const auto last = first + saved.count[a];
    for (std::uint32_t p = offset[i]; p < offset[i + 1]; ++p) {
      const ParticleId b = ps.id[j[p]];
      auto it = std::lower_bound(first, last, b, [](const SavedContact& s, ParticleId v) { return s.b < v; });
      if (it != last && it->b == b) {
        const auto c = static_cast<std::size_t>(it - saved.contacts.begin());
        std::copy_n(saved.history.data() + c * history_size_, history_size_, slot(p));
        touching[p] = 1;  // so that the force loop clears it if the pair has opened
      }
    }
  });
}

}  // namespace talus
#endif
