#pragma once
/// Which SIMD target the vector loops run on. Each vector loop (the half-kick pass, the due-pair
/// scan and the contact law of the pair loop, the candidate runs of the list build) is written
/// once over Google Highway and compiled for every target in this binary; at run time the widest
/// one the CPU has is chosen. Every target gives the same bits (core/simd-inl.hpp), so choosing
/// one changes the speed only.
///
/// Targets by name: "avx512" (x86 AVX-512 F/VL/DQ/BW: Highway's AVX3), "avx2" (x86 AVX2 with FMA),
/// "neon" (ARMv8 Advanced SIMD), "scalar" (one lane, any CPU); and, only in builds tuned for
/// the build machine (TALUS_NATIVE), "avx512dl" (AVX-512 with VNNI, VBMI2: Highway's AVX3_DL). SVE is not
/// compiled: a contact's vectors are held in structs, which SVE's sizeless vectors cannot be; NEON serves ARM
/// instead.
#include <string>
#include <vector>

namespace talus::simd {

/// The target the vector loops run on now (the one a dispatch picks).
std::string active();
/// The targets compiled into this binary that this CPU runs, best first ("scalar" last).
std::vector<std::string> available();
/// The targets compiled into this binary, best first.
std::vector<std::string> compiled();
/// Runs the vector loops on `name` from now on: one of available(), or "best" for the widest.
/// Throws ConfigError naming the allowed targets otherwise. Call it before the loops run (it is
/// not synchronised with them).
void use(const std::string& name);

}  // namespace talus::simd
