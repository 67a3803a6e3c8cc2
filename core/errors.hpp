#pragma once
// The error kinds the command line maps to exit codes (README, "Exit codes"):
//   ConfigError        -> 2  (bad preset, bad override, bad usage)
//   RuntimeError       -> 1  (a stage failed while running: I/O, physics abort)
//   NotImplementedError-> 1  (a stage that a later issue fills in)
#include <stdexcept>
#include <string>
#include <string_view>

namespace sfs {

/// m with every control character but a newline or a tab written as \xHH. A message quotes
/// input (a key, a value, a file's name): a NUL there would end it at what(), and an escape
/// sequence would steer the user's terminal.
inline std::string message_text(std::string_view m) {
  static constexpr char hex[] = "0123456789abcdef";
  std::string out;
  out.reserve(m.size());
  for (const char c : m) {
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\n' && c != '\t') || u == 0x7f) {
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 15];
    } else {
      out += c;
    }
  }
  return out;
}

/// A preset, override or argument is invalid. The message names the key path,
/// the offending value and the rule it breaks.
class ConfigError : public std::runtime_error {
public:
  explicit ConfigError(std::string_view m) : std::runtime_error(message_text(m)) {}
};

/// A stage failed while running (unreadable file, physics abort, ...).
class RuntimeError : public std::runtime_error {
public:
  explicit RuntimeError(std::string_view m) : std::runtime_error(message_text(m)) {}
};

/// A stage exists in the command line but is not built yet. Never pretend.
class NotImplementedError : public std::runtime_error {
public:
  explicit NotImplementedError(const std::string& what)
      : std::runtime_error(what + ": not implemented yet") {}
};

}  // namespace sfs
