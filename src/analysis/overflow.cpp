#include "analysis/overflow.hpp"

namespace talus::analysis {

MassLedger::MassLedger(const ParticleStore& ps, Real x_foot, Real crest_x, Real crest_z)
    : x_foot_(x_foot), crest_x_(crest_x), crest_z_(crest_z) {
  for (const std::uint32_t i : ps.by_id()) {
    const std::uint32_t id = ps.id[i].value;
    if (id >= tracks_.size()) tracks_.resize(id + 1);
    tracks_[id] = {ps.mass[i], ps.x[i].x, ps.x[i].z, 1};
    total_.in += ps.mass[i];
  }
}

void MassLedger::save(BinaryWriter& w) const {
  w.vector(tracks_);
  w.vector(seen_);
  w.value(total_);
  w.value(static_cast<std::uint64_t>(unaccounted_));
}

void MassLedger::restore(BinaryReader& r) {
  r.vector(tracks_);
  r.vector(seen_);
  total_ = r.value<MassBalance>();
  unaccounted_ = r.value<std::uint64_t>();
  if (seen_.size() != tracks_.size()) r.fail("the ledger's tracks and flags differ in length");
  for (const Track& t : tracks_)
    if (t.state > 2 || !std::isfinite(t.mass)) r.fail("a ledger track with a state or mass out of range");
}

Real MassLedger::crossing(Real mass, Real xa, Real za, Real xb, Real zb) const {
  const bool down = xa < crest_x_ && xb >= crest_x_;
  const bool up = xa >= crest_x_ && xb < crest_x_;
  if (!down && !up) return 0;
  const Real f = (crest_x_ - xa) / (xb - xa);
  const Real z = za + f * (zb - za);  // height where the path meets the plane
  if (z <= crest_z_) return 0;
  return down ? mass : -mass;
}

MassBalance MassLedger::update(const ParticleStore& ps) {
  MassBalance b = total_;
  b.present = b.retained = b.downstream = b.crossed = 0;
  b.present_count = 0;
  seen_.assign(tracks_.size(), 0);
  for (const std::uint32_t i : ps.by_id()) {
    const std::uint32_t id = ps.id[i].value;
    if (id >= tracks_.size() || tracks_[id].state == 0) {
      ++unaccounted_;  // a particle that was never counted in
      continue;
    }
    Track& t = tracks_[id];
    seen_[id] = 1;
    const Vec3& x = ps.x[i];
    b.crossed += crossing(t.mass, t.x, t.z, x.x, x.z);
    t.x = x.x;
    t.z = x.z;
    b.present += t.mass;
    ++b.present_count;
    (x.x > x_foot_ ? b.downstream : b.retained) += t.mass;
  }
  for (std::size_t id = 0; id < tracks_.size(); ++id) {
    Track& t = tracks_[id];
    if (t.state != 1 || seen_[id]) continue;
    t.state = 2;  // removed since the last sample: classified where it was last seen
    ++b.removed_count;
    if (t.x > x_foot_) {
      // Seen downstream of the foot, so already past the crest plane (the crest is never
      // downstream of the foot): its crossing was counted then.
      b.removed_downstream += t.mass;
    } else {
      b.removed_elsewhere += t.mass;
    }
  }
  b.crossed_total += b.crossed;
  b.overflow = b.downstream + b.removed_downstream;
  total_ = b;
  return b;
}

}  // namespace talus::analysis
