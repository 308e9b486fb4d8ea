#pragma once
/// Basic scalar and identifier types shared by every layer.
#include <compare>
#include <cstdint>
#include <functional>

namespace talus {

/// Floating-point type of every physical quantity (SI units throughout).
using Real = double;

/// Stable identity of a particle. Ids identify; indices into ParticleStore locate and are valid
/// only until the next reorder (cell sort, removal, ghost rebuild).
struct ParticleId {
  std::uint32_t value = 0;
  constexpr auto operator<=>(const ParticleId&) const = default;
};

/// Index of a material in the material table.
using MaterialIndex = std::uint16_t;

}  // namespace talus

template <>
struct std::hash<talus::ParticleId> {
  std::size_t operator()(talus::ParticleId id) const noexcept { return id.value; }
};
