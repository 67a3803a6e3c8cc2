#pragma once
// The error kinds the command line maps to exit codes (README, "Exit codes"):
//   ConfigError        -> 2  (bad preset, bad override, bad usage)
//   RuntimeError       -> 1  (a stage failed while running: I/O, physics abort)
//   NotImplementedError-> 1  (a stage that a later issue fills in)
#include <stdexcept>
#include <string>
#include <string_view>

namespace sfs {

/// m with every control character but a tab, and every byte that is not part of valid UTF-8,
/// written as \xHH. A message quotes input (a key, a value, a file's name): a NUL there would
/// end it at what(), an escape sequence would steer the user's terminal, a newline would start
/// a line of its own that reads as another message ("error: ..."; no message of the tool's
/// spans lines), and a stray byte (nlohmann's "last read" of a preset) is no text at all.
inline std::string message_text(std::string_view m) {
  static constexpr char hex[] = "0123456789abcdef";
  const auto escaped = [](std::string& out, unsigned char u) {
    out += "\\x";
    out += hex[u >> 4];
    out += hex[u & 15];
  };
  // The length of the valid UTF-8 sequence at m[i] (0: none): a byte of no such sequence (a
  // folder's name, a quoted file's bytes) is written as \xHH too, so that every message is
  // text a terminal and a JSON log take as it is.
  const auto sequence = [&](std::size_t i) -> std::size_t {
    const auto u = static_cast<unsigned char>(m[i]);
    const std::size_t n = u < 0x80 ? 1 : (u >> 5) == 0x6 ? 2 : (u >> 4) == 0xe ? 3 : (u >> 3) == 0x1e ? 4 : 0;
    if (n == 0 || i + n > m.size()) return 0;
    for (std::size_t k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(m[i + k]) >> 6) != 0x2) return 0;
    if (n == 2 && u < 0xc2) return 0;  // overlong
    return n;
  };
  std::string out;
  out.reserve(m.size());
  for (std::size_t i = 0; i < m.size();) {
    const auto u = static_cast<unsigned char>(m[i]);
    if ((u < 0x20 && m[i] != '\t') || u == 0x7f) {
      escaped(out, u), ++i;
    } else if (const std::size_t n = sequence(i); n == 0) {
      escaped(out, u), ++i;
    } else {
      out.append(m.substr(i, n)), i += n;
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
