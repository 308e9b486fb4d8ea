#pragma once
/// One lane: the arithmetic of the lane-generic loops (the contact law, the pair loop) on plain
/// Reals. Those loops are written once over a lane type L (this one, or core/simd-inl.hpp's
/// VecLanes for a vector of the CPU's width) and say each branch of the physics as a select of
/// the value that branch computes; here a select is a plain ?: and `any` is the condition itself,
/// so the one-lane instantiation keeps its branches. Every operation is the IEEE one of the same
/// operands in the same order in either lane type, so a pair gives the same bits in any lane of
/// any width (tests/contact/test_pair_lanes.cpp, tests/physics/test_simd_targets.cpp).
#include <cmath>
#include <cstdint>

#include "core/vec3.hpp"

/// Forced inlining for the small functions of the lane-generic loops: with a vector of pairs'
/// worth of live values the compiler's budget would otherwise leave the law's parts as calls.
#define TALUS_INLINE inline __attribute__((always_inline))

namespace talus {

struct ScalarLanes {
  using T = Real;
  using M = bool;
  using V3 = Vec3;
  static constexpr std::size_t kLanes = 1;

  static T splat(Real c) { return c; }
  static T sqrt(T a) { return std::sqrt(a); }
  static T abs(T a) { return std::abs(a); }
  static T neg(T a) { return -a; }
  static M lt(T a, T b) { return a < b; }
  static M gt(T a, T b) { return a > b; }
  static M le(T a, T b) { return a <= b; }
  static M both(M a, M b) { return a && b; }
  static M but_not(M a, M b) { return a && !b; }
  static bool any(M m) { return m; }
  static T select(M m, T yes, T no) { return m ? yes : no; }
  static V3 select(M m, const V3& yes, const V3& no) { return m ? yes : no; }
  /// std::max(a, 0): a < 0 ? 0 : a.
  static T max0(T a) { return a < 0 ? T(0) : a; }
};

}  // namespace talus
