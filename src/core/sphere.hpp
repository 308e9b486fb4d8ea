#pragma once
/// Volume and mass of a solid sphere: one expression, so every layer computes the same bits.
#include <numbers>

#include "core/types.hpp"

namespace talus {

/// m^3
inline Real sphere_volume(Real r) { return (4.0 / 3.0) * std::numbers::pi * r * r * r; }
/// kg, for density in kg/m^3 (the order of the products is the particle store's)
inline Real sphere_mass(Real r, Real density) { return density * (4.0 / 3.0) * std::numbers::pi * r * r * r; }

}  // namespace talus
