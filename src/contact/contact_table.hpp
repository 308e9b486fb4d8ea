#pragma once
/// The contact law of every material pair: a dense, symmetric table of ContactParams built from
/// plain descriptions of the materials and of each pair's law (the io layer fills them from the
/// configuration: io/contact_description.hpp), and the analytic contact-time estimates the
/// time-step choice relies on.
#include <optional>
#include <string>
#include <vector>

#include "contact/contact_params.hpp"

namespace talus {

/// A material as the contact laws see it: its name and, where known, its elastic moduli.
struct MaterialDescription {
  std::string name;
  std::optional<Real> youngs_modulus;  // Pa
  std::optional<Real> poisson_ratio;
};

enum class NormalLaw : std::uint8_t { hooke, hertz };

/// The law of one unordered pair of materials, as chosen (the table derives the coefficients).
struct ContactDescription {
  std::string material_a, material_b;
  std::string label;  // names the pair in error messages
  NormalLaw normal = NormalLaw::hooke;
  // Hooke: k_n in N/m, or, when absent, the Hertz-equivalent stiffness at the characteristic
  // velocity from the moduli. Hertz: from the moduli, or k_n = normal_stiffness sqrt(R* delta).
  std::optional<Real> normal_stiffness;
  std::optional<Real> tangential_stiffness;  // N/m (Hooke), Pa (Hertz); default: see contact_table.cpp
  Real restitution = 0.5;
  Real friction = 0.5;
  bool tangential_damping = true;
  bool tensile_damping = true;
  bool rotate_history = false;
  RollingKind rolling = RollingKind::none;
  Real rolling_friction = 0;
  Real rolling_damping = 0;
  Real rolling_lever_factor = 1;   // rolling lever = factor R* (1: R*, 2: R for equal spheres)
  bool rolling_projected = false;  // EPSD: spring kept in the tangent plane, capped by the elastic force
};

class ContactTable {
 public:
  ContactTable() = default;
  /// Builds from the materials and the pairs' laws. Throws ConfigError for an unknown material
  /// or a missing elastic modulus the chosen law needs.
  ContactTable(const std::vector<MaterialDescription>& materials,
               const std::vector<ContactDescription>& contacts, Real characteristic_velocity);

  std::size_t n_materials() const { return n_; }
  bool has(MaterialIndex a, MaterialIndex b) const { return defined_[a * n_ + b] != 0; }
  const ContactParams& operator()(MaterialIndex a, MaterialIndex b) const { return table_[a * n_ + b]; }
  const ContactParams* data() const { return table_.data(); }
  MaterialIndex index_of(const std::string& name) const;  // throws ConfigError if unknown
  const std::string& name_of(MaterialIndex m) const { return names_[m]; }

 private:
  std::size_t n_ = 0;
  std::vector<ContactParams> table_;
  std::vector<std::uint8_t> defined_;
  std::vector<std::string> names_;
};

/// zeta = -ln e / sqrt(pi^2 + ln^2 e): damping ratio that gives restitution e for a linear
/// spring-dashpot, e = exp(-zeta pi / sqrt(1 - zeta^2)) (LIGGGHTS 3.8 gran_model_hooke;
/// docs/physics.md "Hooke").
Real damping_ratio_from_restitution(Real e);
/// beta = ln e / sqrt(ln^2 e + pi^2) (<= 0), LIGGGHTS' Hertz damping parameter (LIGGGHTS 3.8
/// gran_model_hertz; docs/physics.md "Hertz").
Real hertz_beta_from_restitution(Real e);

struct ContactEstimate {
  Real duration;     // s, from first touch until the contact opens
  Real max_overlap;  // m
  Real restitution;  // rebound / approach normal speed
};
/// Integrates one head-on collision at approach speed v (frictionless, no rotation) with RK4 at
/// a tiny step: the contact time and overlap for `talus check` and the time-step choice, valid for
/// every normal law without a closed form.
ContactEstimate estimate_normal_impact(const ContactParams& p, Real rstar, Real mstar, Real v);

}  // namespace talus
