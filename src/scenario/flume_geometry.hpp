#pragma once
/// The barrier and deflector of the flume in bed coordinates (x along the channel base,
/// downstream; z normal to the base; y across, periodic), derived from the [flume] keys with the
/// convention that reproduces Ng et al. (2017) Tables 1 and 3 (Table 3 is tests/data/ng2017_table3.csv):
///   vertical barrier (parallel to gravity on the tilted channel), B measured along it,
///   L = l sin(alpha),  R_c = B + l cos(alpha) - L tan(theta)
/// where alpha is the deflector angle from the barrier and R_c the vertical distance from the
/// deflector tip down to the channel base. A `bed_normal` barrier stands normal to the base; then
/// B, R_c are measured along the bed normal and L along the base (tan(theta) drops out).
#include <string>

#include "core/types.hpp"
#include "core/vec3.hpp"
#include "io/config.hpp"

namespace talus {

/// A point of the side view: bed coordinates x (along the base) and z (normal to it), m.
struct SidePoint {
  Real x = 0, z = 0;
};

struct FlumeGeometry {
  Real slope = 0;  // theta, rad
  bool has_deflector = false;
  Real alpha_deg = 0;        // deflector angle from the barrier, degrees (0 without deflector)
  Real B = 0;                // barrier height, m
  Real l = 0;                // deflector plate length, m
  Real L = 0;                // deflector horizontal length l sin(alpha), m
  Real Rc = 0;               // effective height (tip to base), m; B without deflector
  Real highest = 0;          // the structure's highest point above the barrier foot, along the
                             // barrier: B + l cos(alpha) (alpha <= 90 deg: the tip), m
  SidePoint foot, top, tip;  // tip == top without deflector
  Vec3 up;                   // unit vector along the barrier, from foot to top (bed coordinates)
  Vec3 upstream;             // unit vector across the barrier pointing upstream, in the x-z plane
  Vec3 normal;               // unit normal of the barrier plane pointing downstream (= -upstream)
};

/// Derives B, l, L, R_c and the structure's points; the barrier foot is at x = gate_to_barrier.
/// Throws ConfigError naming the keys when the deflector keys do not give a deflector (R_c out of
/// reach at this angle, a tip below the base).
FlumeGeometry derive_flume_geometry(const config::Flume& f);

/// The deflector size key as given ("deflector_length = 0.07"), for messages.
std::string deflector_keys(const config::Flume& f);

/// Vertical distance (along the barrier direction) from a side point down to the base, m.
Real height_above_base(const FlumeGeometry& g, const SidePoint& p);

}  // namespace talus
