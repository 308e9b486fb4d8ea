#pragma once
/// The tests' check that bad input is refused with a message that names what it must (the key,
/// the value, the file, what is allowed): one helper instead of a try, a FAIL and a catch in
/// every test that does it.
#include <gtest/gtest.h>

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

namespace talus::test_support {

/// Expects `message` to hold each of `parts`; a failure names the part and shows the message.
inline void expect_names(const std::string& message, std::initializer_list<std::string_view> parts) {
  for (const std::string_view part : parts)
    EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
}

/// The message of the E that `call` throws, or none where it returns (another exception goes on
/// to the test, which then fails).
template <class E, class Call>
std::optional<std::string> message_thrown(Call&& call) {
  try {
    call();
  } catch (const E& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

/// Runs `call`, which must throw an E, and returns its message; where it returns, a failure that
/// says `accepted`, and "".
template <class E, class Call>
std::string refusal_of(Call&& call, std::string_view accepted) {
  const std::optional<std::string> message = message_thrown<E>(call);
  if (!message) ADD_FAILURE() << accepted;
  return message.value_or("");
}

/// refusal_of, and its message holds each of `parts` (an empty one fails them, as any other).
template <class E, class Call>
void expect_refused(Call&& call, std::initializer_list<std::string_view> parts, std::string_view accepted) {
  const std::optional<std::string> message = message_thrown<E>(call);
  if (!message)
    ADD_FAILURE() << accepted;
  else
    expect_names(*message, parts);
}

}  // namespace talus::test_support
