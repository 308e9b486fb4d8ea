#pragma once
/// The number of members of an aggregate, counted at compile time: the most initialisers that
/// `T{...}` accepts from a value that converts to anything. A state struct whose members are
/// written in one list (a checkpoint's visitor, a signature) checks that list against this count,
/// so that a member added to the struct and not to the list fails a test instead of being lost.
#include <cstddef>

namespace talus {

namespace detail {
struct AnyMember {
  template <class T>
  operator T() const;  // declared only: used in unevaluated initialisation checks
};
}  // namespace detail

template <class T, class... Members>
consteval std::size_t aggregate_member_count() {
  if constexpr (requires { T{Members{}..., detail::AnyMember{}}; })
    return aggregate_member_count<T, Members..., detail::AnyMember>();
  else
    return sizeof...(Members);
}

}  // namespace talus
