// The key that decides which cases of a study share a settled hopper: for_each_flume_field lists
// every field of config::Flume once (the build counts them), and fill_signature changes with a
// field exactly when the list says that field decides the hopper.
#include <gtest/gtest.h>

#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "io/builtin_configs.hpp"
#include "io/config.hpp"
#include "study/sweep.hpp"

namespace talus::study {
namespace {

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};

// A different value of the same type.
template <class T>
void change(T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    v = !v;
  } else if constexpr (std::is_same_v<T, config::BarrierOrientation>) {
    v = v == config::BarrierOrientation::vertical ? config::BarrierOrientation::bed_normal
                                                  : config::BarrierOrientation::vertical;
  } else if constexpr (std::is_arithmetic_v<T>) {
    v = v + 1;
  } else if constexpr (std::is_same_v<T, std::string>) {
    v += "_changed";
  } else if constexpr (IsOptional<T>::value) {
    v = v.value_or(0.5) + 0.25;
  } else if constexpr (IsVector<T>::value) {
    v.push_back(0.125);
  } else {
    static_assert(!sizeof(T), "a config::Flume field of a new type: say here how to change it");
  }
}

config::RunConfig quick_look() {
  return config::load_config_string(config::builtin_quick_look_config(), "<built-in>");
}

TEST(FillSignature, ListsEveryFlumeFieldOnce) {
  const config::Flume f{};
  std::set<const void*> seen;
  std::size_t listed = 0;
  for_each_flume_field([&](auto field, FillRole) {
    ++listed;
    EXPECT_TRUE(seen.insert(&(f.*field)).second) << "field number " << listed << " is listed twice";
  });
  EXPECT_EQ(seen.size(), listed);
}

TEST(FillSignature, ChangesExactlyWithTheFieldsThatDecideTheHopper) {
  const config::RunConfig base = quick_look();
  ASSERT_TRUE(base.flume);
  const std::string signature = fill_signature(base);
  std::size_t n = 0;
  for_each_flume_field([&](auto field, FillRole role) {
    ++n;
    config::RunConfig c = base;
    change((*c.flume).*field);
    if (role == FillRole::decides)
      EXPECT_NE(fill_signature(c), signature) << "field number " << n << " decides, yet is not in the key";
    else
      EXPECT_EQ(fill_signature(c), signature) << "field number " << n << " is ignored, yet changes the key";
  });
}

TEST(FillSignature, OutputsDoNotCountAndPlainRunsHaveNone) {
  const config::RunConfig base = quick_look();
  config::RunConfig c = base;
  c.output.interval *= 2;
  EXPECT_EQ(fill_signature(c), fill_signature(base));
  c = base;
  c.simulation.seed += 1;  // the fill's random positions
  EXPECT_NE(fill_signature(c), fill_signature(base));
  c.flume.reset();
  EXPECT_EQ(fill_signature(c), "");
}

}  // namespace
}  // namespace talus::study
