#pragma once
/// Exceptions thrown by set-up code. Only apps/talus/main.cpp turns them into exit codes.
#include <stdexcept>
#include <string>

namespace talus {

/// A run-time failure that is not the user's input (I/O, numerical blow-up, internal state).
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Bad input: the message names the key, the value and what is allowed.
struct ConfigError : Error {
  explicit ConfigError(const std::string& what) : Error("config error: " + what) {}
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
