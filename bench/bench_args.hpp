#pragma once
// What the bench programs share of their command lines and clocks.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <string>
#include <vector>

namespace sfs::bench {

/// Seconds since t0 on the steady clock.
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The median of a few figures (0 for none).
inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// A positive integer (at most 10^6) from the command line, or exit 2 naming the program,
/// the argument and the text.
inline int positive_argument(const char* program, const std::string& what, const std::string& text) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 1 || v > 1000000) {
    std::fprintf(stderr, "%s: %s must be a positive integer, not '%s'\n", program, what.c_str(), text.c_str());
    std::exit(2);
  }
  return static_cast<int>(v);
}

}  // namespace sfs::bench
