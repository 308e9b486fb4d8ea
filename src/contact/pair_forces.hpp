#pragma once
/// The particle-particle force loop over the half neighbour list.
#include <cstddef>

#include "contact/contact_table.hpp"
#include "core/particle_store.hpp"
#include "neighbor/pair_list.hpp"

namespace talus {

/// Adds pair forces and torques to ps.f / ps.torque of owned particles and ghosts (call
/// Comm::reverse_forces afterwards). The sub-models are the same for every particle material pair
/// (checked at set-up): `model` names them. Returns the number of closed contacts.
std::size_t compute_pair_forces(ParticleStore& ps, PairList& pairs, const ContactTable& table,
                                NormalKind normal, RollingKind rolling, Real dt);

}  // namespace talus
