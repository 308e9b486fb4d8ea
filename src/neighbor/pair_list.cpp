#include "neighbor/pair_list.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif
#include "core/parallel.hpp"

namespace talus {

namespace {

// The candidates q in [q0, q1) of a run of cells that are partners of particle i: a higher id
// (each pair once) and centres closer than r_i + skin + r_k (reach_i + reach[q]). Their numbers
// (sorted[q]) go to out, in q order; returns how many. out has room for q1 - q0 + 8 more.
// The distance is fma(dz, dz, fma(dy, dy, dx dx)) in both versions, so they list the same pairs.
std::size_t partners_in_run(const Real* __restrict px, const Real* __restrict py, const Real* __restrict pz,
                            const Real* __restrict reach, const std::uint32_t* __restrict id,
                            const std::uint32_t* __restrict sorted, std::size_t q0, std::size_t q1,
                            const Vec3& xi, Real reach_i, std::uint32_t idi, std::uint32_t* __restrict out) {
  std::size_t found = 0;
#if defined(__AVX512F__) && defined(__AVX512VL__)
  // Eight at a time, the last eight masked: no branch on a candidate (which half of them pass
  // the id test is a coin toss for the predictor).
  const __m512d x = _mm512_set1_pd(xi.x), y = _mm512_set1_pd(xi.y), z = _mm512_set1_pd(xi.z);
  const __m512d ri = _mm512_set1_pd(reach_i);
  const __m256i idv = _mm256_set1_epi32(static_cast<int>(idi));
  for (std::size_t q = q0; q < q1; q += 8) {
    const __mmask8 in = q1 - q >= 8 ? __mmask8(0xff) : static_cast<__mmask8>((1u << (q1 - q)) - 1);
    const __m512d dx = _mm512_sub_pd(_mm512_maskz_loadu_pd(in, px + q), x);
    const __m512d dy = _mm512_sub_pd(_mm512_maskz_loadu_pd(in, py + q), y);
    const __m512d dz = _mm512_sub_pd(_mm512_maskz_loadu_pd(in, pz + q), z);
    const __m512d d2 = _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
    const __m512d r = _mm512_add_pd(ri, _mm512_maskz_loadu_pd(in, reach + q));
    const __mmask8 higher = _mm256_mask_cmp_epu32_mask(in, idv, _mm256_maskz_loadu_epi32(in, id + q), _MM_CMPINT_LT);
    const __mmask8 m = _mm512_mask_cmp_pd_mask(higher, d2, _mm512_mul_pd(r, r), _CMP_LT_OQ);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + found),
                        _mm256_maskz_compress_epi32(m, _mm256_maskz_loadu_epi32(in, sorted + q)));
    found += static_cast<std::size_t>(__builtin_popcount(m));
  }
#else
  for (std::size_t q = q0; q < q1; ++q) {
    const Real dx = px[q] - xi.x, dy = py[q] - xi.y, dz = pz[q] - xi.z;
    const Real d2 = std::fma(dz, dz, std::fma(dy, dy, dx * dx));
    const Real r = reach_i + reach[q];
    out[found] = sorted[q];
    found += (idi < id[q]) & (d2 < r * r);
  }
#endif
  return found;
}

}  // namespace

void PairList::build(const ParticleStore& ps, const CellGrid& grid, Real skin) {
  const std::size_t n = ps.n_owned();
  const auto dims = grid.dims();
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
  parallel_for(m, [&](std::size_t q) {
    const std::uint32_t k = sorted[q];
    gx[q] = x[k].x;
    gy[q] = x[k].y;
    gz[q] = x[k].z;
    gr[q] = radius[k];
    gid[q] = id[k].value;
  });
  // Cells are numbered z fastest (CellGrid::linear), so the three cells (cx, cy, cz-1..cz+1) are
  // one contiguous run of the sorted particles: nine runs cover the 27 neighbouring cells.
  auto candidates = [&](std::size_t i, std::vector<std::uint32_t>& out, std::size_t used) {
    const Vec3 xi = x[i];
    const Real reach_i = radius[i] + skin;
    const std::uint32_t idi = id[i].value;
    const auto c = grid.coords_of(xi);
    const int z0 = std::max(c[2] - 1, 0), z1 = std::min(c[2] + 1, dims[2] - 1);
    for (int dx = -1; dx <= 1; ++dx) {
      const int cx = c[0] + dx;
      if (cx < 0 || cx >= dims[0]) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int cy = c[1] + dy;
        if (cy < 0 || cy >= dims[1]) continue;
        const auto first = grid.cell(grid.linear(cx, cy, z0));
        const auto last = grid.cell(grid.linear(cx, cy, z1));
        const auto q0 = static_cast<std::size_t>(first.data() - sorted.data());
        const auto q1 = static_cast<std::size_t>(last.data() + last.size() - sorted.data());
        if (out.size() < used + (q1 - q0) + 8) out.resize(2 * (used + (q1 - q0) + 8));
        used += partners_in_run(gx, gy, gz, gr, gid, sorted.data(), q0, q1, xi, reach_i, idi, out.data() + used);
      }
    }
    return used;
  };
  // One pass: each thread lists its contiguous share of rows into its own buffer, in row order;
  // the buffers are then copied one after the other, so the list is the same for any thread count.
  offset.assign(n + 1, 0);
  const int nt = threaded(n) ? omp_get_max_threads() : 1;
  if (scratch_.size() < static_cast<std::size_t>(nt)) scratch_.resize(nt);
  std::vector<std::size_t> used(static_cast<std::size_t>(nt), 0);  // a thread the team may not start lists none
  parallel_ranges(n, [&](std::size_t begin, std::size_t end) {
    const int t = threaded(n) ? omp_get_thread_num() : 0;
    std::size_t count = 0;
    for (std::size_t i = begin; i < end; ++i) {
      count = candidates(i, scratch_[t], count);
      offset[i + 1] = static_cast<std::uint32_t>(count);  // within the thread, for now
    }
    used[static_cast<std::size_t>(t)] = count;
  });
  std::size_t base = 0;
  std::vector<std::size_t> start(nt, 0);
  for (int t = 0; t < nt; ++t) {
    start[t] = base;
    base += used[static_cast<std::size_t>(t)];
  }
  // Sized first (a list of the same length or shorter than the last one is not touched), then
  // each thread copies its rows' partners and clears their entries.
  j.resize(base);
  shear.resize(base);
  rolling.resize(base);
  touching.resize(base);
  recheck.resize(base);
  row.resize(base);
  parallel_ranges(n, [&](std::size_t begin, std::size_t end) {
    const int t = threaded(n) ? omp_get_thread_num() : 0;
    const std::size_t p0 = start[t], p1 = p0 + used[static_cast<std::size_t>(t)];
    std::copy_n(scratch_[t].begin(), p1 - p0, j.begin() + static_cast<std::ptrdiff_t>(p0));
    std::fill(shear.begin() + p0, shear.begin() + p1, Vec3{});
    std::fill(rolling.begin() + p0, rolling.begin() + p1, Vec3{});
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

void PairList::save(BinaryWriter& w) const {
  w.vector(offset);
  w.vector(j);
  w.vector(shear);
  w.vector(rolling);
  w.vector(touching);
}

void PairList::load(BinaryReader& r) {
  r.vector(offset);
  r.vector(j);
  r.vector(shear);
  r.vector(rolling);
  r.vector(touching);
  if (shear.size() != j.size() || rolling.size() != j.size() || touching.size() != j.size() || (!offset.empty() && offset.back() != j.size()))
    r.fail("neighbour list arrays of different lengths");
  recheck.assign(j.size(), 0);  // not stored: the first evaluation checks every pair again
  set_rows();
}

void PairList::set_rows() {
  row.resize(j.size());
  parallel_for(n_rows(), [&](std::size_t i) {
    std::fill(row.begin() + offset[i], row.begin() + offset[i + 1], static_cast<std::uint32_t>(i));
  });
}

SavedHistories PairList::save_history(const ParticleStore& ps) const {
  // Each row's contacts are one particle's (id_a): counted per row, placed row after row, sorted
  // by id_b within the row, all threaded; the index by id is one write per row. A pair that is
  // not touching has no history (the force loop clears it as the pair opens), so the one-byte
  // flags are read first.
  SavedHistories saved;
  const std::size_t n = n_rows();
  std::uint32_t max_id = 0;
  for (std::size_t i = 0; i < n; ++i) max_id = std::max(max_id, ps.id[i].value);
  auto has_history = [&](std::uint32_t p) { return touching[p] && state(p).active(); };
  std::vector<std::uint32_t> begin(n + 1, 0);
  parallel_for(n, [&](std::size_t i) {
    std::uint32_t c = 0;
    for (std::uint32_t p = offset[i]; p < offset[i + 1]; ++p) c += has_history(p);
    begin[i + 1] = c;
  });
  for (std::size_t i = 0; i < n; ++i) begin[i + 1] += begin[i];
  saved.contacts.resize(begin[n]);
  saved.start.assign(static_cast<std::size_t>(max_id) + 1, 0);
  saved.count.assign(static_cast<std::size_t>(max_id) + 1, 0);
  parallel_for(n, [&](std::size_t i) {
    std::uint32_t q = begin[i];
    for (std::uint32_t p = offset[i]; p < offset[i + 1]; ++p)
      if (has_history(p)) saved.contacts[q++] = {ps.id[i], ps.id[j[p]], state(p)};
    std::sort(saved.contacts.begin() + begin[i], saved.contacts.begin() + q,
              [](const SavedContact& x, const SavedContact& y) { return x.b < y.b; });
    saved.start[ps.id[i].value] = begin[i];
    saved.count[ps.id[i].value] = q - begin[i];
  });
  return saved;
}

void PairList::restore_history(const ParticleStore& ps, const SavedHistories& saved) {
  if (saved.empty()) return;
  const std::size_t n = n_rows();
  parallel_for(n, [&](std::size_t i) {
    const std::size_t a = ps.id[i].value;
    if (a >= saved.start.size() || saved.count[a] == 0) return;
    const auto first = saved.contacts.begin() + saved.start[a];
    const auto last = first + saved.count[a];
    for (std::uint32_t p = offset[i]; p < offset[i + 1]; ++p) {
      const ParticleId b = ps.id[j[p]];
      auto it = std::lower_bound(first, last, b,
                                 [](const SavedContact& s, ParticleId v) { return s.b < v; });
      if (it != last && it->b == b) {
        set_state(p, it->state);
        touching[p] = 1;  // so that the force loop clears it if the pair has opened
      }
    }
  });
}

}  // namespace talus
