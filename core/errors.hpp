#pragma once
// The error kinds the command line maps to exit codes (README, "Exit codes"):
//   ConfigError        -> 2  (bad preset, bad override, bad usage)
//   RuntimeError       -> 1  (a stage failed while running: I/O, physics abort)
//   NotImplementedError-> 1  (a stage that a later issue fills in)
#include <stdexcept>
#include <string>

namespace sfs {

/// A preset, override or argument is invalid. The message names the key path,
/// the offending value and the rule it breaks.
class ConfigError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// A stage failed while running (unreadable file, physics abort, ...).
class RuntimeError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// A stage exists in the command line but is not built yet. Never pretend.
class NotImplementedError : public std::runtime_error {
public:
  explicit NotImplementedError(const std::string& what)
      : std::runtime_error(what + ": not implemented yet") {}
};

}  // namespace sfs
