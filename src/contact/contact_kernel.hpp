#pragma once
/// The contact law for one contact at a time (the wall loop, the contact-time estimates), and the
/// persistent state of a contact. The law itself is written once, over a lane type, in
/// contact/contact_kernel-inl.hpp; this header puts its one-lane form in namespace talus.
#include <cmath>
#include <type_traits>

#include "contact/contact_params.hpp"
#include "core/scalar_lanes.hpp"
#include "core/vec3.hpp"

namespace talus {

/// Persistent state of one contact (zero when the contact is open).
struct ContactState {
  Vec3 shear;    // accumulated tangential displacement, m
  Vec3 rolling;  // EPSD rolling spring torque, N m
  bool active() const { return !(shear == Vec3{}) || !(rolling == Vec3{}); }
};

#include "contact/contact_kernel-inl.hpp"

using ContactInput = BasicContactInput<ScalarLanes>;
using ContactOutput = BasicContactOutput<ScalarLanes>;

/// contact_kernel for one contact whose parameters are a pair's ContactParams and whose state is
/// a ContactState (the wall contacts keep theirs so).
template <class Normal, class Rolling>
TALUS_INLINE ContactOutput contact_kernel(const ContactParams& p, const ContactInput& c, Real dt,
                                          ContactState& s) {
  return contact_kernel<Normal, Rolling, ScalarLanes>(Normal::of(p), p.tangential, Rolling::of(p), c, dt,
                                                      s.shear, s.rolling);
}
static_assert(sizeof(ContactState) / sizeof(Real) >= HistoryLayout<HookeNormal, EpsdRolling>::kSize,
              "a ContactState holds the longest history");

/// Reals of per-contact history the chosen law keeps (HistoryLayout::kSize): the slot each pair
/// of the pair list holds.
inline std::size_t contact_history_size(NormalKind normal, RollingKind rolling) {
  return dispatch_contact_model(normal, rolling,
                                []<class N, class R>() { return HistoryLayout<N, R>::kSize; });
}

}  // namespace talus
