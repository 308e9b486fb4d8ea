#pragma once
/// The coefficients of the contact law for one pair of materials, one struct per sub-model, each
/// field with one meaning and one unit whatever the law (contact/contact_table.cpp derives them;
/// the force loops only read them). Each sub-model's struct also declares how many Reals of
/// per-contact history the sub-model keeps (kHistory): the pair list holds that many per pair.
///
/// The structs are templates over the field type T and the flag type M so that the vector loops
/// can hold the same fields one pair a lane (contact/pair_forces.cpp); the table stores the
/// Real/bool instantiations (HookeParams, ...). No default member initialisers in the templates
/// (a vector type's default construction must stay inside its target's code): value-initialise.
#include <cstddef>

#include "core/types.hpp"

namespace talus {

enum class NormalKind : std::uint8_t {
  hooke,         // k_n given (LIGGGHTS hooke/stiffness)
  hooke_moduli,  // k_n from Y*, R*, m* at the characteristic velocity (LIGGGHTS hooke)
  hertz          // k_n = K sqrt(R* delta) (LIGGGHTS hertz, hertz/stiffness)
};
enum class RollingKind : std::uint8_t { none, cdt, epsd };

/// Linear spring-dashpot with given stiffnesses (docs/physics.md, "Hooke").
template <class T, class M>
struct BasicHookeParams {
  static constexpr std::size_t kHistory = 0;
  T k_n;      // normal stiffness, N/m
  T k_t;      // tangential stiffness, N/m
  T damp_n;   // 2 zeta: gamma_n = damp_n sqrt(m* k_n)
  T damp_t;   // gamma_t = damp_t sqrt(m* k_n) (2 zeta, or 0 without tangential damping)
  M tensile;  // the damping may pull at the end of a contact (else F_n >= 0)
};

/// Linear spring-dashpot whose stiffness is the Hertz-equivalent one at a characteristic
/// velocity, from the effective Young's modulus (docs/physics.md, "Hooke from moduli").
template <class T, class M>
struct BasicHookeModuliParams {
  static constexpr std::size_t kHistory = 0;
  T youngs_eff;     // Y*, Pa
  T char_velocity;  // V, m/s
  T kt_ratio;       // k_t = kt_ratio k_n
  T damp_n;         // 2 zeta: gamma_n = damp_n sqrt(m* k_n)
  T damp_t;         // gamma_t = damp_t sqrt(m* k_n)
  M tensile;
};

/// Hertz with Tsuji-type damping (docs/physics.md, "Hertz").
template <class T, class M>
struct BasicHertzParams {
  static constexpr std::size_t kHistory = 0;
  T K;        // Pa: F_n = K sqrt(R*) delta^{3/2}, k_n = K sqrt(R* delta) (K = 4/3 Y*, or k_spec)
  T sn_coef;  // Pa: S_n = sn_coef sqrt(R* delta) (2 Y*, or 3/2 k_spec)
  T kt_coef;  // Pa: k_t = kt_coef sqrt(R* delta) (8 G*, or kt_spec)
  T damp_n;   // 2 sqrt(5/6) (-beta): gamma_n = damp_n sqrt(S_n m*)
  T damp_t;   // gamma_t = damp_t sqrt(k_t m*) (0 without tangential damping)
  M tensile;
};

/// Tangential spring with history and a Coulomb limit (docs/physics.md, "Tangential history").
/// Its history is the spring's displacement, a vector.
template <class T, class M>
struct BasicTangentialParams {
  static constexpr std::size_t kHistory = 3;
  T mu;              // Coulomb friction coefficient
  M rotate_history;  // keep |shear| when turning it onto the new tangent plane
};

/// No rolling resistance.
struct NoRollingParams {
  static constexpr std::size_t kHistory = 0;
};

/// Constant directional torque (docs/physics.md, "Rolling resistance").
template <class T>
struct BasicCdtParams {
  static constexpr std::size_t kHistory = 0;
  T mu_r;          // rolling friction coefficient
  T lever_factor;  // rolling lever = lever_factor R* (1: LIGGGHTS R*; 2: R for equal spheres)
};

/// Elastic-plastic spring-dashpot (docs/physics.md, "Rolling resistance"). Its history is the
/// rolling spring's torque, a vector.
template <class T>
struct BasicEpsdParams {
  static constexpr std::size_t kHistory = 3;
  T mu_r;          // rolling friction coefficient
  T eta_r;         // viscous damping ratio
  T lever_factor;  // as BasicCdtParams::lever_factor
  T projected;     // 1: the spring kept in the tangent plane, capped with the elastic force; 0: LIGGGHTS
};

using HookeParams = BasicHookeParams<Real, bool>;
using HookeModuliParams = BasicHookeModuliParams<Real, bool>;
using HertzParams = BasicHertzParams<Real, bool>;
using TangentialParams = BasicTangentialParams<Real, bool>;
using CdtParams = BasicCdtParams<Real>;
using EpsdParams = BasicEpsdParams<Real>;

/// One material pair's law: which normal and rolling sub-models, and the parameters of each
/// (only the chosen ones' are set; the others stay zero).
struct ContactParams {
  NormalKind normal = NormalKind::hooke;
  RollingKind rolling = RollingKind::none;
  HookeParams hooke{};
  HookeModuliParams hooke_moduli{};
  HertzParams hertz{};
  TangentialParams tangential{};
  CdtParams cdt{};
  EpsdParams epsd{};
};

}  // namespace talus
