#pragma once
// Strict, typed reading of JSON objects for presets: every key is type-checked and
// range-checked, unknown keys are rejected, and every error names the full key path,
// the offending value and the rule it breaks.
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace sfs {

/// A closed/open interval rule for numbers, printed in error messages.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  [[nodiscard]] bool contains(double v) const;
  [[nodiscard]] std::string describe() const;

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range closed(double a, double b) { return {a, b, false, false}; }
  static Range half_open(double a, double b) { return {a, b, false, true}; }
  static Range open(double a, double b) { return {a, b, true, true}; }
  static Range at_least(double a) { return {a, std::numeric_limits<double>::infinity(), false, false}; }
};

/// Reads one JSON object; remembers which keys were read so finish() can reject the rest.
class StrictReader {
public:
  StrictReader(const nlohmann::json& object, std::string path);

  double number(std::string_view key, double fallback, Range rule = Range::any());
  std::int64_t integer(std::string_view key, std::int64_t fallback, Range rule = Range::any());
  /// A non-empty array of numbers, each checked against rule.
  std::vector<double> number_list(std::string_view key, std::vector<double> fallback,
                                  Range rule = Range::any());
  /// An array of strings (possibly empty).
  std::vector<std::string> string_list(std::string_view key, std::vector<std::string> fallback);
  bool boolean(std::string_view key, bool fallback);
  std::string string(std::string_view key, std::string fallback);
  std::string choice(std::string_view key, std::string fallback,
                     std::initializer_list<std::string_view> allowed);
  /// A sub-object; a missing key reads as an empty object (all defaults).
  StrictReader object(std::string_view key);
  [[nodiscard]] bool has(std::string_view key) const;
  /// Throws ConfigError naming every key that was present but never read.
  void finish() const;

  [[nodiscard]] std::string key_path(std::string_view key) const;

private:
  const nlohmann::json* find(std::string_view key);
  [[noreturn]] void fail(std::string_view key, const nlohmann::json& value,
                         const std::string& rule) const;

  const nlohmann::json& object_;
  std::string path_;
  std::set<std::string, std::less<>> read_;
};

/// A number as preset messages print it (up to `digits` significant digits, no padding):
/// prose::format_setting (core/prose_numbers.hpp), under the name the preset rules use.
[[nodiscard]] std::string format_number(double v, int digits = 12);

/// The message format shared by every preset rule, so they all read the same:
///   preset key 'a.b': value 3 breaks rule: must be > 5
[[nodiscard]] std::string config_message(std::string_view key_path, std::string_view value,
                                         std::string_view rule);

}  // namespace sfs
