#pragma once
/// The contact law of every material pair: a dense, symmetric table of ContactParams built from
/// the configuration, and the analytic contact-time estimates the time-step choice relies on.
#include <string>
#include <vector>

#include "contact/contact_params.hpp"
#include "io/config.hpp"

namespace talus {

class ContactTable {
 public:
  ContactTable() = default;
  /// Builds from the configuration's materials and [[contact]] entries. Throws ConfigError for a
  /// missing elastic modulus the chosen law needs.
  ContactTable(const std::vector<config::Material>& materials,
               const std::vector<config::ContactPair>& contacts, Real characteristic_velocity);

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
/// spring-dashpot, e = exp(-zeta pi / sqrt(1 - zeta^2)) (VALIDATION.md 2.1).
Real damping_ratio_from_restitution(Real e);
/// beta = ln e / sqrt(ln^2 e + pi^2) (<= 0), LIGGGHTS' Hertz damping parameter (VALIDATION.md 2.2).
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
