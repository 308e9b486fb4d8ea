#pragma once
/// Exceptions thrown by set-up code. Only apps/talus/main.cpp turns them into exit codes.
#include <stdexcept>
#include <string>

namespace talus {

/// A run-time failure that is not the user's input (I/O, numerical blow-up, internal state).
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Bad input (exit code 2): a damaged checkpoint, a malformed particle or STL file, a misused
/// command. The message names the file or option, what is wrong and what was expected.
struct InputError : Error {
  using Error::Error;
};

/// A bad configuration (exit code 2): the message names the key, the value and what is allowed.
struct ConfigError : InputError {
  explicit ConfigError(const std::string& what) : InputError("config error: " + what) {}
};

/// The simulation became unphysical (NaN, runaway velocity); the message holds the step,
/// the particle id and its state.
struct InstabilityError : Error {
  using Error::Error;
};

/// The run was asked to stop (SIGINT, SIGTERM) and has written a checkpoint to resume from.
struct StoppedError : Error {
  using Error::Error;
};

}  // namespace talus
