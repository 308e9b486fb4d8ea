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
// (VALIDATION.md 2, LIGGGHTS conventions).
struct Moduli {
  Real y_eff;
  Real g_eff;
};

Moduli effective_moduli(const config::Material& a, const config::Material& b, const std::string& where) {
  for (const auto* m : {&a, &b}) {
    if (!m->youngs_modulus || !m->poisson_ratio)
      throw ConfigError(fmt::format(
          "{} needs youngs_modulus and poisson_ratio on material '{}' (the law derives its "
          "stiffness from them), or give normal_stiffness",
          where, m->name));
  }
  const Real ya = *a.youngs_modulus, na = *a.poisson_ratio;
  const Real yb = *b.youngs_modulus, nb = *b.poisson_ratio;
  const Real y = 1.0 / ((1 - na * na) / ya + (1 - nb * nb) / yb);
  const Real g = 1.0 / (2 * (2 - na) * (1 + na) / ya + 2 * (2 - nb) * (1 + nb) / yb);
  return {y, g};
}

}  // namespace

ContactTable::ContactTable(const std::vector<config::Material>& materials,
                           const std::vector<config::ContactPair>& contacts, Real char_velocity)
    : n_(materials.size()), table_(n_ * n_), defined_(n_ * n_, 0) {
  for (const auto& m : materials) names_.push_back(m.name);
  for (const auto& c : contacts) {
    const MaterialIndex a = index_of(c.material_a), b = index_of(c.material_b);
    const std::string where = fmt::format("[contact.{}-{}]", c.material_a, c.material_b);
    ContactParams p;
    p.tensile = c.tensile_damping;
    p.mu = c.friction;
    p.rotate_history = c.tangential_frame == config::TangentialFrame::rotate;
    p.mu_r = c.rolling_friction;
    p.eta_r = c.rolling_damping;
    p.rolling = c.rolling == config::RollingModel::cdt    ? RollingKind::cdt
                : c.rolling == config::RollingModel::epsd ? RollingKind::epsd
                                                          : RollingKind::none;
    p.lever_factor = c.rolling_lever == config::RollingLever::particle_radius ? 2.0 : 1.0;
    if (c.normal == config::NormalModel::hooke) {
      const Real two_zeta = 2 * damping_ratio_from_restitution(c.restitution);
      p.damp_n = two_zeta;
      p.damp_t = c.tangential_damping ? two_zeta : 0;
      if (c.normal_stiffness) {
        p.normal = NormalKind::hooke;
        p.kn = *c.normal_stiffness;
        p.kt = c.tangential_stiffness.value_or(p.kn);
        // gamma_t = gamma_n (LIGGGHTS): the dashpot scales with sqrt(m* k_n), not with k_t.
      } else {
        const Moduli mod = effective_moduli(materials[a], materials[b], where);
        p.normal = NormalKind::hooke_moduli;
        p.youngs_eff = mod.y_eff;
        p.char_velocity = char_velocity;
        p.kt_ratio = 1.0;
        if (c.tangential_stiffness)
          throw ConfigError(fmt::format(
              "{} tangential_stiffness = {} cannot be combined with a Hooke stiffness derived from "
              "moduli (expected: give normal_stiffness too, or omit tangential_stiffness)",
              where, *c.tangential_stiffness));
      }
    } else {
      const Real two_beta = 2 * std::sqrt(5.0 / 6.0) * (-hertz_beta_from_restitution(c.restitution));
      p.normal = NormalKind::hertz;
      p.damp_n = two_beta;
      p.damp_t = c.tangential_damping ? two_beta : 0;
      if (c.normal_stiffness) {
        // hertz/stiffness: k_n = k_spec sqrt(R* delta), i.e. K = k_spec and Y* = 3/4 k_spec, so
        // S_n = 2 Y* sqrt(R* delta) = 3/2 k_spec sqrt(R* delta) gives the exact restitution.
        p.kn = *c.normal_stiffness;
        p.sn_coef = 1.5 * p.kn;
        p.kt = c.tangential_stiffness.value_or(p.kn);
      } else {
        const Moduli mod = effective_moduli(materials[a], materials[b], where);
        p.kn = 4.0 / 3.0 * mod.y_eff;
        p.sn_coef = 2.0 * mod.y_eff;
        p.kt = c.tangential_stiffness.value_or(8.0 * mod.g_eff);
      }
    }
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

ContactEstimate estimate_normal_impact(const ContactParams& p, Real rstar, Real mstar, Real v) {
  // State: overlap d and its rate u = -v_n; force from the chosen normal law.
  auto accel = [&](Real d, Real u) -> Real {
    if (d <= 0) return 0;
    NormalResult<ScalarLanes> r{};
    switch (p.normal) {
      case NormalKind::hertz: r = HertzNormal::eval<ScalarLanes>(p, d, -u, rstar, mstar); break;
      case NormalKind::hooke_moduli: r = HookeModuliNormal::eval<ScalarLanes>(p, d, -u, rstar, mstar); break;
      default: r = HookeNormal::eval<ScalarLanes>(p, d, -u, rstar, mstar); break;
    }
    return -r.fn / mstar;
  };
  // Step from the elastic time scale: linear 1/omega0, Hertz delta0/v.
  Real scale;
  if (p.normal == NormalKind::hertz) {
    scale = std::pow(mstar * v * v / (p.kn * std::sqrt(rstar)), 0.4) / v;
  } else {
    const Real kn =
        p.normal == NormalKind::hooke ? p.kn : HookeModuliNormal::stiffness(p, rstar, mstar);
    scale = std::sqrt(mstar / kn);
  }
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
