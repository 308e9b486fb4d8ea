#pragma once
/// Pre-computed coefficients of the contact law for one pair of materials. Built once from the
/// configuration (contact/contact_table.cpp); read-only in the force loops.
#include "core/types.hpp"

namespace talus {

enum class NormalKind : std::uint8_t {
  hooke,         // k_n given (LIGGGHTS hooke/stiffness)
  hooke_moduli,  // k_n from Y*, R*, m* at the characteristic velocity (LIGGGHTS hooke)
  hertz          // k_n = K sqrt(R* delta) (LIGGGHTS hertz, hertz/stiffness)
};
enum class RollingKind : std::uint8_t { none, cdt, epsd };

struct ContactParams {
  NormalKind normal = NormalKind::hooke;
  RollingKind rolling = RollingKind::none;
  // Normal law.
  Real kn = 0;        // hooke: N/m. hertz: K with F = K sqrt(R*) delta^{3/2} (K = 4/3 Y*, or k_spec)
  Real sn_coef = 0;   // hertz: S_n = sn_coef * sqrt(R* delta)  (2 Y*, or 3/2 k_spec)
  Real youngs_eff = 0;       // Y*, Pa (hooke_moduli)
  Real char_velocity = 1.0;  // m/s (hooke_moduli)
  Real damp_n = 0;    // hooke: 2 zeta, gamma_n = damp_n sqrt(m* k_n); hertz: 2 sqrt(5/6) (-beta)
  bool tensile = true;  // allow the damping to pull at the end of a contact
  // Tangential law.
  Real kt = 0;        // hooke: N/m. hertz: k_t = kt * sqrt(R* delta) (8 G*, or kt_spec)
  Real kt_ratio = 1;  // hooke_moduli: k_t = kt_ratio * k_n
  Real damp_t = 0;    // like damp_n for the tangential dashpot; 0 when tangential damping is off
  Real mu = 0;        // Coulomb friction coefficient
  bool rotate_history = false;  // keep |shear| when projecting onto the new tangent plane
  // Rolling resistance.
  Real mu_r = 0;          // rolling friction coefficient
  Real eta_r = 0;         // EPSD viscous damping ratio
  Real lever_factor = 1;  // rolling lever = lever_factor * R* (1: LIGGGHTS R*; 2: R for equal spheres)
};

}  // namespace talus
