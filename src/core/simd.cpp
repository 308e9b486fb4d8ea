#include "core/simd.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <hwy/highway.h>
#include <hwy/targets.h>

#include <cstdint>

#include "core/error.hpp"

namespace talus::simd {

namespace {

std::string name_of(std::int64_t target) {
  switch (target) {
#if HWY_ARCH_X86
    case HWY_AVX3:
      return "avx512";
    case HWY_AVX3_DL:
      return "avx512dl";  // compiled only by TALUS_NATIVE builds
    case HWY_AVX2:
      return "avx2";
#endif
#if HWY_ARCH_ARM
    case HWY_NEON:
      return "neon";
#endif
    case HWY_EMU128:
    case HWY_SCALAR:
      return "scalar";
    default:
      return fmt::format("{}", hwy::TargetName(target));
  }
}

/// Each target of `targets`, best (lowest bit) first.
std::vector<std::int64_t> each(std::int64_t targets) {
  std::vector<std::int64_t> out;
  for (; targets != 0; targets &= targets - 1) out.push_back(targets & -targets);
  return out;
}

std::vector<std::string> names(std::int64_t targets) {
  std::vector<std::string> out;
  for (std::int64_t t : each(targets)) out.push_back(name_of(t));
  return out;
}

}  // namespace

std::string active() {
  const std::int64_t usable = hwy::SupportedTargets() & HWY_TARGETS;
  return name_of(usable & -usable);
}

std::vector<std::string> available() { return names(hwy::SupportedTargets() & HWY_TARGETS); }
std::vector<std::string> compiled() { return names(HWY_TARGETS); }

void use(const std::string& name) {
  if (name == "best") {
    hwy::DisableTargets(0);
  } else {
    hwy::DisableTargets(0);
    std::int64_t chosen = 0;
    for (std::int64_t t : each(hwy::SupportedTargets() & HWY_TARGETS))
      if (name_of(t) == name) chosen = t;
    if (chosen == 0)
      throw ConfigError(fmt::format("--simd = '{}' (expected best or a target this CPU runs: {})", name,
                                    fmt::join(available(), ", ")));
    hwy::DisableTargets(chosen - 1);  // every better target: the dispatch takes the best left
  }
  hwy::GetChosenTarget().Update(hwy::SupportedTargets());
}

}  // namespace talus::simd
