#pragma once
/// The configuration's materials and [[contact]] entries translated into the contact layer's plain
/// descriptions (contact/contact_table.hpp): physics never reads config:: types.
#include <vector>

#include "contact/contact_table.hpp"
#include "io/config.hpp"

namespace talus {

MaterialDescription describe_material(const config::Material& m);
ContactDescription describe_contact(const config::ContactPair& c);
/// The table of every material pair's law, from the configuration's materials and contacts.
ContactTable make_contact_table(const std::vector<config::Material>& materials,
                                const std::vector<config::ContactPair>& contacts,
                                Real characteristic_velocity);

}  // namespace talus
