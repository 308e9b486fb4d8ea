#include "contact/contact_table.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "contact/contact_kernel.hpp"
#include "core/error.hpp"

namespace talus {

Real damping_ratio_from_restitution(Real e) {
  if (e >= 1.0) return 0.0;
  const Real le = std::log(e);
  return -le / std::sqrt(std::numbers::pi * std::numbers::pi + le * le);
}

Real hertz_beta_from_restitution(Real e) {
  if (e >= 1.0) return 0.0;
  const Real le = std::log(e);
  return le / std::sqrt(le * le + std::numbers::pi * std::numbers::pi);
}

namespace {

// 1/Y* = (1-nu1^2)/Y1 + (1-nu2^2)/Y2 ; 1/G* = 2(2-nu1)(1+nu1)/Y1 + 2(2-nu2)(1+nu2)/Y2
// (LIGGGHTS 3.8 gran_model_hertz; docs/physics.md "Effective properties").
struct Moduli {
  Real y_eff;
  Real g_eff;
};

Moduli effective_moduli(const MaterialDescription& a, const MaterialDescription& b,
                        const std::string& where) {
  for (const auto* m : {&a, &b}) {
    if (!m->youngs_modulus || !m->poisson_ratio)
      throw ConfigError(
          fmt::format("{} needs youngs_modulus and poisson_ratio on material '{}' (the law derives its "
                      "stiffness from them), or give normal_stiffness",
                      where, m->name));
  }
  const Real ya = *a.youngs_modulus, na = *a.poisson_ratio;
  const Real yb = *b.youngs_modulus, nb = *b.poisson_ratio;
  const Real y = 1.0 / ((1 - na * na) / ya + (1 - nb * nb) / yb);
  const Real g = 1.0 / (2 * (2 - na) * (1 + na) / ya + 2 * (2 - nb) * (1 + nb) / yb);
  return {y, g};
}

// Hooke with k_n given, or from the moduli at the characteristic velocity. gamma_t = gamma_n
// (LIGGGHTS): the tangential dashpot scales with sqrt(m* k_n), not with k_t.
void set_hooke(const ContactDescription& c, const MaterialDescription& ma, const MaterialDescription& mb,
               Real char_velocity, ContactParams& p) {
  const Real two_zeta = 2 * damping_ratio_from_restitution(c.restitution);
  const Real damp_t = c.tangential_damping ? two_zeta : 0;
  if (c.normal_stiffness) {
    p.normal = NormalKind::hooke;
    const Real k_n = *c.normal_stiffness;
    p.hooke = {k_n, c.tangential_stiffness.value_or(k_n), two_zeta, damp_t, c.tensile_damping};
    return;
  }
  const Moduli mod = effective_moduli(ma, mb, c.label);
  if (c.tangential_stiffness)
    throw ConfigError(
        fmt::format("{} tangential_stiffness = {} cannot be combined with a Hooke stiffness derived from "
                    "moduli (expected: give normal_stiffness too, or omit tangential_stiffness)",
                    c.label, *c.tangential_stiffness));
  p.normal = NormalKind::hooke_moduli;
  p.hooke_moduli = {mod.y_eff, char_velocity, 1.0, two_zeta, damp_t, c.tensile_damping};
}

// Hertz from the moduli (K = 4/3 Y*, S_n = 2 Y* sqrt(R* delta), k_t = 8 G* sqrt(R* delta)), or
// from a stiffness: k_n = k_spec sqrt(R* delta), i.e. K = k_spec and Y* = 3/4 k_spec, so
// S_n = 2 Y* sqrt(R* delta) = 3/2 k_spec sqrt(R* delta) gives the exact restitution.
void set_hertz(const ContactDescription& c, const MaterialDescription& ma, const MaterialDescription& mb,
               ContactParams& p) {
  const Real two_beta = 2 * std::sqrt(5.0 / 6.0) * (-hertz_beta_from_restitution(c.restitution));
  p.normal = NormalKind::hertz;
  HertzParams& h = p.hertz;
  h.damp_n = two_beta;
  h.damp_t = c.tangential_damping ? two_beta : 0;
  h.tensile = c.tensile_damping;
  if (c.normal_stiffness) {
    h.K = *c.normal_stiffness;
    h.sn_coef = 1.5 * h.K;
    h.kt_coef = c.tangential_stiffness.value_or(h.K);
  } else {
    const Moduli mod = effective_moduli(ma, mb, c.label);
    h.K = 4.0 / 3.0 * mod.y_eff;
    h.sn_coef = 2.0 * mod.y_eff;
    h.kt_coef = c.tangential_stiffness.value_or(8.0 * mod.g_eff);
  }
}

void set_rolling(const ContactDescription& c, ContactParams& p) {
  p.rolling = c.rolling;
  if (c.rolling == RollingKind::cdt) p.cdt = {c.rolling_friction, c.rolling_lever_factor};
  if (c.rolling == RollingKind::epsd)
    p.epsd = {c.rolling_friction, c.rolling_damping, c.rolling_lever_factor, c.rolling_projected ? 1.0 : 0.0};
}

}  // namespace

ContactTable::ContactTable(const std::vector<MaterialDescription>& materials,
                           const std::vector<ContactDescription>& contacts, Real char_velocity)
    : n_(materials.size()), table_(n_ * n_), defined_(n_ * n_, 0) {
  for (const auto& m : materials) names_.push_back(m.name);
  for (const auto& c : contacts) {
    const MaterialIndex a = index_of(c.material_a), b = index_of(c.material_b);
    ContactParams p;
    p.tangential = {c.friction, c.rotate_history};
    set_rolling(c, p);
    if (c.normal == NormalLaw::hooke)
      set_hooke(c, materials[a], materials[b], char_velocity, p);
    else
      set_hertz(c, materials[a], materials[b], p);
    table_[a * n_ + b] = p;
    table_[b * n_ + a] = p;
    defined_[a * n_ + b] = defined_[b * n_ + a] = 1;
  }
}

MaterialIndex ContactTable::index_of(const std::string& name) const {
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (names_[i] == name) return static_cast<MaterialIndex>(i);
  throw ConfigError(fmt::format("unknown material '{}'", name));
}

namespace {

// The normal force of law p at overlap d and approach speed u (> 0 closing).
Real normal_force(const ContactParams& p, Real d, Real u, Real rstar, Real mstar) {
  switch (p.normal) {
    case NormalKind::hertz:
      return HertzNormal::eval<ScalarLanes>(p.hertz, d, -u, rstar, mstar).fn;
    case NormalKind::hooke_moduli:
      return HookeModuliNormal::eval<ScalarLanes>(p.hooke_moduli, d, -u, rstar, mstar).fn;
    default:
      return HookeNormal::eval<ScalarLanes>(p.hooke, d, -u, rstar, mstar).fn;
  }
}

// The elastic time scale of law p at approach speed v: linear 1/omega0, Hertz delta0/v.
Real impact_time_scale(const ContactParams& p, Real rstar, Real mstar, Real v) {
  if (p.normal == NormalKind::hertz) return std::pow(mstar * v * v / (p.hertz.K * std::sqrt(rstar)), 0.4) / v;
  const Real kn = p.normal == NormalKind::hooke ? p.hooke.k_n
                                                : HookeModuliNormal::stiffness(p.hooke_moduli, rstar, mstar);
  return std::sqrt(mstar / kn);
}

}  // namespace

ContactEstimate estimate_normal_impact(const ContactParams& p, Real rstar, Real mstar, Real v) {
  // State: overlap d and its rate u = -v_n; force from the chosen normal law.
  auto accel = [&](Real d, Real u) -> Real {
    if (d <= 0) return 0;
    return -normal_force(p, d, u, rstar, mstar) / mstar;
  };
  const Real scale = impact_time_scale(p, rstar, mstar, v);
  const Real h = scale * 1e-4;
  Real d = 0, u = v, t = 0, dmax = 0;
  for (int it = 0; it < 10'000'000; ++it) {
    const Real k1d = u, k1u = accel(d, u);
    const Real k2d = u + 0.5 * h * k1u, k2u = accel(d + 0.5 * h * k1d, u + 0.5 * h * k1u);
    const Real k3d = u + 0.5 * h * k2u, k3u = accel(d + 0.5 * h * k2d, u + 0.5 * h * k2u);
    const Real k4d = u + h * k3u, k4u = accel(d + h * k3d, u + h * k3u);
    const Real dn = d + h / 6 * (k1d + 2 * k2d + 2 * k3d + k4d);
    const Real un = u + h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
    if (dn <= 0 && it > 0) {
      const Real frac = d / (d - dn);  // linear interpolation of the exit time
      return {t + frac * h, dmax, -(u + frac * (un - u)) / v};
    }
    d = dn;
    u = un;
    t += h;
    dmax = std::max(dmax, d);
  }
  throw Error("contact-time estimate did not converge (the contact never opened)");
}

}  // namespace talus
