#include "scenario/insertion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/sphere.hpp"
#include "io/particle_csv.hpp"

namespace talus {

namespace {

/// Hashed cells of edge 2 r_max for overlap tests during insertion.
class OverlapGrid {
 public:
  explicit OverlapGrid(Real cell) : inv_(1.0 / cell) {}
  void add(const Vec3& x, Real r, std::uint32_t id = 0) {
    pts_.push_back({x, r, id});
    cells_[key(x)].push_back(pts_.size() - 1);
  }
  /// Whether (x, r) overlaps any sphere added (stops at the first: the random fill's hot test).
  bool overlaps(const Vec3& x, Real r) const {
    return visit_overlaps(x, r, [](const P&, Real) { return true; });
  }

  struct P {
    Vec3 x;
    Real r;
    std::uint32_t id;
  };
  struct Overlap {
    const P* with = nullptr;  // none when (x, r) overlaps nothing
    Real depth = 0;           // r + r_with - distance (m)
  };
  /// The sphere added that (x, r) overlaps the most, and by how much.
  Overlap deepest_overlap(const Vec3& x, Real r) const {
    Overlap deepest;
    visit_overlaps(x, r, [&](const P& p, Real depth) {
      if (!deepest.with || depth > deepest.depth) deepest = {&p, depth};
      return false;
    });
    return deepest;
  }

 private:
  /// Calls stop(sphere, depth) for each sphere added that (x, r) overlaps until it returns true;
  /// whether one did.
  template <class Stop>
  bool visit_overlaps(const Vec3& x, Real r, Stop&& stop) const {
    const auto c = coords(x);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          auto it = cells_.find(pack(c[0] + dx, c[1] + dy, c[2] + dz));
          if (it == cells_.end()) continue;
          for (const std::size_t k : it->second) {
            const Real s = r + pts_[k].r;
            const Real d2 = norm2(pts_[k].x - x);
            if (d2 < s * s && stop(pts_[k], s - std::sqrt(d2))) return true;
          }
        }
    return false;
  }
  std::array<std::int64_t, 3> coords(const Vec3& x) const {
    return {static_cast<std::int64_t>(std::floor(x.x * inv_)),
            static_cast<std::int64_t>(std::floor(x.y * inv_)),
            static_cast<std::int64_t>(std::floor(x.z * inv_))};
  }
  static std::int64_t pack(std::int64_t a, std::int64_t b, std::int64_t c) {
    return (a & 0x1FFFFF) | ((b & 0x1FFFFF) << 21) | ((c & 0x1FFFFF) << 42);
  }
  std::int64_t key(const Vec3& x) const {
    const auto c = coords(x);
    return pack(c[0], c[1], c[2]);
  }
  Real inv_;
  std::vector<P> pts_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
};

bool clear_of_walls(const Vec3& x, Real r, const std::vector<Wall>& walls) {
  for (const Wall& w : walls)
    if (w.active_at(0) && w.distance(x) < r) return false;
  return true;
}

std::uint32_t next_id(const std::vector<ParticleInit>& existing) {
  std::uint32_t m = 0;
  for (const auto& p : existing) m = std::max(m, p.id.value);
  return existing.empty() ? 1 : m + 1;
}

}  // namespace

namespace {

/// What every particle of one [[insert]] shares, and where the error messages point.
struct InsertSource {
  const config::Insert& ins;
  MaterialIndex material;
  Real density;
  std::string where;  // "[insert.NAME]"

  ParticleInit make(ParticleId id, const Vec3& x, Real r, const Vec3& v, const Vec3& w) const {
    ParticleInit p;
    p.id = id;
    p.position = x;
    p.velocity = v;
    p.angular_velocity = w;
    p.radius = r;
    p.density = density;
    p.material = material;
    p.fixed = ins.fixed;
    return p;
  }
};

/// The radii of a random or lattice insert, and the grid of the particles placed so far.
struct Placement {
  Real rmin, rmax, mean_vol, volume;
  Vec3 ext;
  Rng rng;
  OverlapGrid grid;
  std::uint32_t id;

  Placement(const config::Insert& ins, const std::vector<ParticleInit>& existing, std::uint64_t default_seed)
      : rmin(ins.radius_min.value_or(ins.radius)),
        rmax(ins.radius_max.value_or(ins.radius)),
        mean_vol(rmin == rmax
                     ? sphere_volume(rmin)
                     : std::numbers::pi / 3.0 * (std::pow(rmax, 4) - std::pow(rmin, 4)) / (rmax - rmin)),
        volume((ins.hi - ins.lo).x * (ins.hi - ins.lo).y * (ins.hi - ins.lo).z),
        ext(ins.hi - ins.lo),
        rng(ins.seed.value_or(default_seed) ^ 0x7A15ull),
        grid(2 * largest_radius(rmax, existing)),
        id(next_id(existing)) {
    for (const auto& p : existing) grid.add(p.position, p.radius);
  }
  Real draw_radius() { return rmin == rmax ? rmin : rng.uniform(rmin, rmax); }
  static Real largest_radius(Real r, const std::vector<ParticleInit>& existing) {
    for (const auto& p : existing) r = std::max(r, p.radius);
    return r;
  }
};

std::vector<ParticleInit> insert_from_file(const InsertSource& src, const std::vector<ParticleInit>& existing,
                                           const std::vector<Wall>& walls) {
  const config::Insert& ins = src.ins;
  const std::string& where = src.where;
  std::vector<ParticleInit> out;
  // A particle read from a file may rest on a wall or a neighbour (a settled bed overlaps them
  // by the static deflection, a small fraction of a radius); one that overlaps a wall by more
  // than a tenth of its radius went through it. Two particles deeper in each other than a tenth
  // are named in a warning (the contact law will throw them apart); a centre inside the other
  // sphere (two particles at one place, the usual slip of a hand-made file) is refused: no
  // contact direction is defined at zero distance, so such a pair would not even interact.
  constexpr Real kMaxOverlap = 0.1;  // of the (smaller) radius
  const auto particles = io::read_particles_csv(ins.path);
  Real largest = 0;
  for (const auto& c : particles) largest = std::max(largest, c.radius);
  for (const auto& p : existing) largest = std::max(largest, p.radius);
  OverlapGrid grid(2 * std::max(largest, Real(1e-12)));
  for (const auto& p : existing) grid.add(p.position, p.radius, p.id.value);
  std::size_t deep = 0;
  std::string deep_ids;
  for (const auto& c : particles) {
    if (const auto [o, depth] = grid.deepest_overlap(c.position, c.radius); o) {
      const Real smaller = std::min(c.radius, o->r);
      if (depth > smaller)
        throw ConfigError(fmt::format(
            "{} particle id {} at ({}, {}, {}) m overlaps particle id {} by {:.4g} m, {:.3g} of the smaller "
            "radius: one centre is inside the other sphere (two particles at one place?; expected an overlap "
            "below the smaller radius, and below {} of it for a bed at rest)",
            where, c.id.value, c.position.x, c.position.y, c.position.z, o->id, depth, depth / smaller,
            kMaxOverlap));
      if (depth > kMaxOverlap * smaller && deep++ < 5)
        deep_ids += fmt::format("{}{} and {} ({:.2g})", deep_ids.empty() ? "" : ", ", c.id.value, o->id,
                                depth / smaller);
    }
    grid.add(c.position, c.radius, c.id.value);
    for (const Wall& w : walls)
      if (w.active_at(0) && w.distance(c.position) < (1 - kMaxOverlap) * c.radius)
        throw ConfigError(fmt::format(
            "{} particle id {} at ({}, {}, {}) m with radius {} m overlaps wall '{}' (distance {} m): "
            "particles may not be inserted through a wall (expected distance >= 0.9 radius)",
            where, c.id.value, c.position.x, c.position.y, c.position.z, c.radius, w.name(),
            w.distance(c.position)));
    out.push_back(src.make(c.id, c.position, c.radius, c.velocity, c.angular_velocity));
  }
  if (deep)
    log::warn(
        "{} {} pairs of particles overlap by more than {} of the smaller radius (ids and overlap/radius: "
        "{}{}): the contact law will push them apart at the start",
        where, deep, kMaxOverlap, deep_ids, deep > 5 ? ", ..." : "");
  return out;
}

std::vector<ParticleInit> insert_random(const InsertSource& src, Placement& pl,
                                        const std::vector<Wall>& walls) {
  const config::Insert& ins = src.ins;
  const std::string& where = src.where;
  const Real rmin = pl.rmin, mean_vol = pl.mean_vol, volume = pl.volume;
  const Vec3 ext = pl.ext;
  std::vector<ParticleInit> out;
  const std::int64_t target =
      ins.count ? *ins.count
                : static_cast<std::int64_t>(std::llround(*ins.solid_fraction * volume / mean_vol));
  // Random insertion cannot fill beyond config::kRandomFillMax (random sequential addition
  // jams): a count beyond that can never be placed, so it is refused before trying.
  constexpr Real kJamming = config::kRandomFillMax;
  if (2 * rmin > ext.x || 2 * rmin > ext.y || 2 * rmin > ext.z)
    throw ConfigError(
        fmt::format("{} cannot place a particle of radius {} m in a region of {} x {} x {} m (its "
                    "diameter is larger than a side)",
                    where, rmin, ext.x, ext.y, ext.z));
  // An upper bound: the walls of the region lower the jamming fraction further, and the rest of
  // what cannot be placed is found by the run of rejections below.
  const Real reachable = kJamming * volume / mean_vol;
  if (static_cast<Real>(target) > reachable)
    throw ConfigError(fmt::format(
        "{} asks for {} particles (mean volume {:.4g} m^3) in a region of {:.4g} x {:.4g} x {:.4g} m: random "
        "insertion jams below a solid fraction of {}, at most about {:.0f} particles there; enlarge the "
        "region, lower "
        "the count or use kind = \"lattice\"",
        where, target, mean_vol, ext.x, ext.y, ext.z, kJamming, std::floor(reachable)));
  // Near jamming almost every try is rejected: a long run of rejections ends the fill at once
  // instead of spending the whole budget (2000 tries a particle) on a region that is full.
  const std::int64_t max_attempts = std::max<std::int64_t>(1000, 2000 * target);
  const std::int64_t max_rejections_in_a_row = std::max<std::int64_t>(100'000, 20 * target);
  std::int64_t attempts = 0, rejected_in_a_row = 0;
  // A drawn radius is kept until it is placed: drawing a new one after each rejection would
  // favour small radii (they fit more often), skewing the size distribution and leaving the
  // solid fraction short of the target by more the wider the spread of radii.
  Real r = pl.draw_radius();
  while (static_cast<std::int64_t>(out.size()) < target && attempts < max_attempts &&
         rejected_in_a_row < max_rejections_in_a_row) {
    ++attempts;
    if (2 * r > ext.x || 2 * r > ext.y || 2 * r > ext.z) break;
    const Vec3 x{pl.rng.uniform(ins.lo.x + r, ins.hi.x - r), pl.rng.uniform(ins.lo.y + r, ins.hi.y - r),
                 pl.rng.uniform(ins.lo.z + r, ins.hi.z - r)};
    if (pl.grid.overlaps(x, r) || !clear_of_walls(x, r, walls)) {
      ++rejected_in_a_row;
      continue;
    }
    rejected_in_a_row = 0;
    pl.grid.add(x, r);
    out.push_back(src.make(ParticleId{pl.id++}, x, r, ins.velocity, {}));
    r = pl.draw_radius();
  }
  if (static_cast<std::int64_t>(out.size()) < target) {
    if (2 * r > ext.x || 2 * r > ext.y || 2 * r > ext.z)
      throw ConfigError(fmt::format(
          "{} cannot place a particle of radius {} m in a region of {} x {} x {} m (its diameter is larger "
          "than a side)",
          where, r, ext.x, ext.y, ext.z));
    throw ConfigError(fmt::format(
        "{} placed only {} of {} particles in {} attempts, the last {} all rejected (region too small or "
        "too full: random insertion reaches a solid fraction near 0.3; use kind = \"lattice\" for denser "
        "fills)",
        where, out.size(), target, attempts, rejected_in_a_row));
  }
  return out;
}

std::vector<ParticleInit> insert_lattice(const InsertSource& src, Placement& pl,
                                         const std::vector<Wall>& walls) {
  const config::Insert& ins = src.ins;
  const std::string& where = src.where;
  const Real rmax = pl.rmax, mean_vol = pl.mean_vol;
  const Vec3 ext = pl.ext;
  std::vector<ParticleInit> out;
  Real a;
  if (ins.solid_fraction) {
    // phi = 4 V_mean / a^3
    a = std::cbrt(4.0 * mean_vol / *ins.solid_fraction);
  } else {
    a = 2.0 * std::numbers::sqrt2 * rmax * 1.02;
  }
  const Real gap = a / std::numbers::sqrt2 - 2 * rmax;  // clearance between touching neighbours
  const Vec3 lo = ins.lo + Vec3{rmax, rmax, rmax};
  const Vec3 hi = ins.hi - Vec3{rmax, rmax, rmax};
  const std::array<Vec3, 4> basis{Vec3{0, 0, 0}, Vec3{0.5, 0.5, 0}, Vec3{0.5, 0, 0.5}, Vec3{0, 0.5, 0.5}};
  std::vector<Vec3> sites;
  const auto nx = static_cast<std::int64_t>(std::floor((hi.x - lo.x) / a)) + 1;
  const auto ny = static_cast<std::int64_t>(std::floor((hi.y - lo.y) / a)) + 1;
  const auto nz = static_cast<std::int64_t>(std::floor((hi.z - lo.z) / a)) + 1;
  if (nx * ny * nz > config::kMaxParticles)
    throw ConfigError(fmt::format("{} lattice would have {} cells (expected at most {})", where, nx * ny * nz,
                                  config::kMaxParticles));
  // Bottom layer first, so a count fills the region from its floor.
  for (std::int64_t k = 0; k < 2 * nz; ++k)
    for (std::int64_t jj = 0; jj < ny; ++jj)
      for (std::int64_t ii = 0; ii < nx; ++ii)
        for (const Vec3& b : basis) {
          if (std::llround(2 * b.z) != k % 2) continue;
          const Vec3 x = lo + Vec3{(static_cast<Real>(ii) + b.x) * a, (static_cast<Real>(jj) + b.y) * a,
                                   (static_cast<Real>(k / 2) + b.z) * a};
          if (x.x <= hi.x + 1e-12 && x.y <= hi.y + 1e-12 && x.z <= hi.z + 1e-12) sites.push_back(x);
        }
  const std::int64_t target = ins.count ? *ins.count : static_cast<std::int64_t>(sites.size());
  for (const Vec3& s : sites) {
    if (static_cast<std::int64_t>(out.size()) >= target) break;
    const Real r = pl.draw_radius();
    // jitter within the clearance breaks the lattice's symmetry without creating overlaps
    const Real j = 0.45 * std::max(gap, Real(0)) / std::sqrt(3.0);
    Vec3 x = s + Vec3{pl.rng.uniform(-j, j), pl.rng.uniform(-j, j), pl.rng.uniform(-j, j)};
    for (int ax = 0; ax < 3; ++ax) x[ax] = std::clamp(x[ax], ins.lo[ax] + r, ins.hi[ax] - r);
    if (pl.grid.overlaps(x, r) || !clear_of_walls(x, r, walls)) continue;
    pl.grid.add(x, r);
    out.push_back(src.make(ParticleId{pl.id++}, x, r, ins.velocity, {}));
  }
  if (static_cast<std::int64_t>(out.size()) < target)
    throw ConfigError(
        fmt::format("{} lattice holds only {} of the {} particles requested (region {} x {} x {} m, lattice "
                    "spacing {} m; enlarge the region or lower count / solid_fraction)",
                    where, out.size(), target, ext.x, ext.y, ext.z, a));
  return out;
}

}  // namespace

std::vector<ParticleInit> insert_particles(const config::Insert& ins, MaterialIndex material, Real density,
                                           const std::vector<ParticleInit>& existing,
                                           const std::vector<Wall>& walls, std::uint64_t default_seed) {
  const InsertSource src{ins, material, density, fmt::format("[insert.{}]", ins.name)};
  if (ins.kind == config::InsertKind::file) return insert_from_file(src, existing, walls);
  Placement pl(ins, existing, default_seed);
  if (ins.kind == config::InsertKind::random) return insert_random(src, pl, walls);
  return insert_lattice(src, pl, walls);
}

}  // namespace talus
