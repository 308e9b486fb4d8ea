#include "core/simd.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cstdint>

#include "core/error.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "core/simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>
#include <hwy/targets.h>

HWY_BEFORE_NAMESPACE();
namespace talus::simd {
namespace HWY_NAMESPACE {
// The target this copy is compiled for: what a dispatch to it runs on.
std::int64_t DispatchedTarget() { return HWY_TARGET; }
}  // namespace HWY_NAMESPACE
}  // namespace talus::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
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

/// hwy::SupportedTargets(): the targets this CPU runs, less those use() disabled. Highway 1.0's
/// SupportedTargets also sets the dispatch back to every target the CPU has (it re-detects them
/// and updates the chosen target before it applies the disabled ones), which would undo use()
/// at the next call of active() or available(); the choice is put back at once.
std::int64_t supported() {
  const std::int64_t targets = hwy::SupportedTargets();
  hwy::GetChosenTarget().Update(targets);
  return targets;
}

/// Every target this CPU runs, whatever use() chose: found at the first call, which is before
/// use() disables any (use() makes it).
std::int64_t cpu_targets() {
  static const std::int64_t all = supported();
  return all;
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

HWY_EXPORT(DispatchedTarget);

std::string active() { return name_of(HWY_DYNAMIC_DISPATCH(DispatchedTarget)()); }

std::vector<std::string> available() { return names(cpu_targets() & HWY_TARGETS); }
std::vector<std::string> compiled() { return names(HWY_TARGETS); }

void use(const std::string& name) {
  hwy::DisableTargets(0);
  if (name != "best") {
    std::int64_t chosen = 0;
    for (std::int64_t t : each(cpu_targets() & HWY_TARGETS))
      if (name_of(t) == name) chosen = t;
    if (chosen == 0)
      throw ConfigError(fmt::format("--simd = '{}' (expected best or a target this CPU runs: {})", name,
                                    fmt::join(available(), ", ")));
    hwy::DisableTargets(chosen - 1);  // every better target: the dispatch takes the best left
  }
  supported();  // (which updates the dispatch to the targets left)
}

}  // namespace talus::simd
#endif
