#include "io/contact_description.hpp"

#include <fmt/format.h>

namespace talus {

MaterialDescription describe_material(const config::Material& m) {
  return {m.name, m.youngs_modulus, m.poisson_ratio};
}

ContactDescription describe_contact(const config::ContactPair& c) {
  ContactDescription d;
  d.material_a = c.material_a;
  d.material_b = c.material_b;
  d.label = fmt::format("[contact.{}-{}]", c.material_a, c.material_b);
  d.normal = c.normal == config::NormalModel::hooke ? NormalLaw::hooke : NormalLaw::hertz;
  d.normal_stiffness = c.normal_stiffness;
  d.tangential_stiffness = c.tangential_stiffness;
  d.restitution = c.restitution;
  d.friction = c.friction;
  d.tangential_damping = c.tangential_damping;
  d.tensile_damping = c.tensile_damping;
  d.rotate_history = c.tangential_frame == config::TangentialFrame::rotate;
  using config::RollingModel;
  d.rolling = c.rolling == RollingModel::cdt ? RollingKind::cdt
              : c.rolling == RollingModel::epsd || c.rolling == RollingModel::epsd_projected
                  ? RollingKind::epsd
                  : RollingKind::none;
  d.rolling_projected = c.rolling == RollingModel::epsd_projected;
  d.rolling_friction = c.rolling_friction;
  d.rolling_damping = c.rolling_damping;
  d.rolling_lever_factor = c.rolling_lever == config::RollingLever::particle_radius ? 2.0 : 1.0;
  return d;
}

ContactTable make_contact_table(const std::vector<config::Material>& materials,
                                const std::vector<config::ContactPair>& contacts,
                                Real characteristic_velocity) {
  std::vector<MaterialDescription> m;
  m.reserve(materials.size());
  for (const auto& x : materials) m.push_back(describe_material(x));
  std::vector<ContactDescription> c;
  c.reserve(contacts.size());
  for (const auto& x : contacts) c.push_back(describe_contact(x));
  return ContactTable(m, c, characteristic_velocity);
}

}  // namespace talus
