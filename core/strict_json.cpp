#include "core/strict_json.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "core/errors.hpp"
#include "core/prose_numbers.hpp"

namespace sfs {

namespace {
std::string type_name(const nlohmann::json& v) { return v.type_name(); }
std::string number_text(double v) { return format_number(v); }
}  // namespace

std::string format_number(double v, int digits) { return prose::format_setting(v, digits); }

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Range::describe() const {
  const bool has_lo = std::isfinite(lo);
  const bool has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return std::string("must be in ") + (lo_open ? "(" : "[") + number_text(lo) + ", " +
           number_text(hi) + (hi_open ? ")" : "]");
  if (has_lo) return std::string("must be ") + (lo_open ? "> " : ">= ") + number_text(lo);
  if (has_hi) return std::string("must be ") + (hi_open ? "< " : "<= ") + number_text(hi);
  return "must be a finite number";
}

std::string config_message(std::string_view key_path, std::string_view value,
                           std::string_view rule) {
  std::string m = "preset key '";
  m += key_path;
  m += "': value ";
  m += value;
  m += " is invalid: ";
  m += rule;
  return m;
}

StrictReader::StrictReader(const nlohmann::json& object, std::string path)
    : object_(object), path_(std::move(path)) {
  if (!object_.is_object()) {
    throw ConfigError(config_message(path_.empty() ? "(top level)" : path_, object_.dump(),
                                     "must be a JSON object, got " + type_name(object_)));
  }
}

std::string StrictReader::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

bool StrictReader::has(std::string_view key) const { return object_.contains(std::string(key)); }

const nlohmann::json* StrictReader::find(std::string_view key) {
  read_.emplace(key);
  auto it = object_.find(std::string(key));
  return it == object_.end() ? nullptr : &*it;
}

void StrictReader::fail(std::string_view key, const nlohmann::json& value,
                        const std::string& rule) const {
  throw ConfigError(config_message(key_path(key), value.dump(), rule));
}

double StrictReader::number(std::string_view key, double fallback, Range rule) {
  const auto* v = find(key);
  if (!v) return fallback;
  if (!v->is_number()) fail(key, *v, "must be a number, got " + type_name(*v));
  const double x = v->get<double>();
  if (!rule.contains(x)) fail(key, *v, rule.describe());
  return x;
}

std::int64_t StrictReader::integer(std::string_view key, std::int64_t fallback, Range rule) {
  const auto* v = find(key);
  if (!v) return fallback;
  if (!v->is_number_integer()) {
    // 1e5 is written by physicists for integers; accept a float only when it is integral.
    if (!v->is_number_float() || std::floor(v->get<double>()) != v->get<double>())
      fail(key, *v, "must be an integer, got " + type_name(*v));
    // A whole number past what a double holds exactly (2^64 is read as one) is out of range,
    // not "no integer" (the twelfth review's N4).
    if (std::abs(v->get<double>()) > 9.0e15)
      fail(key, *v, "out of range for an integer: one written as a real number, or past 64 bits, must be at most 9e15 in magnitude");
  }
  // An integer past the signed 64-bit range would wrap on conversion: refused, whatever the rule.
  if (v->is_number_unsigned() && v->get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    fail(key, *v, "must be an integer of at most " + std::to_string(std::numeric_limits<std::int64_t>::max()));
  const double x = v->get<double>();
  if (!rule.contains(x)) fail(key, *v, rule.describe());
  return v->is_number_integer() ? v->get<std::int64_t>() : static_cast<std::int64_t>(x);
}

std::vector<double> StrictReader::number_list(std::string_view key, std::vector<double> fallback,
                                              Range rule) {
  const auto* v = find(key);
  if (!v) return fallback;
  const std::string rule_text = "must be a non-empty array of numbers that " + rule.describe();
  if (!v->is_array() || v->empty()) fail(key, *v, rule_text);
  std::vector<double> out;
  for (const auto& e : *v) {
    if (!e.is_number() || !rule.contains(e.get<double>())) fail(key, *v, rule_text);
    out.push_back(e.get<double>());
  }
  return out;
}

std::vector<std::string> StrictReader::string_list(std::string_view key, std::vector<std::string> fallback) {
  const auto* v = find(key);
  if (!v) return fallback;
  if (!v->is_array()) fail(key, *v, "must be an array of strings, got " + type_name(*v));
  std::vector<std::string> out;
  for (const auto& e : *v) {
    if (!e.is_string()) fail(key, *v, "must be an array of strings");
    out.push_back(e.get<std::string>());
  }
  return out;
}

bool StrictReader::boolean(std::string_view key, bool fallback) {
  const auto* v = find(key);
  if (!v) return fallback;
  if (!v->is_boolean()) fail(key, *v, "must be true or false, got " + type_name(*v));
  return v->get<bool>();
}

std::string StrictReader::string(std::string_view key, std::string fallback) {
  const auto* v = find(key);
  if (!v) return fallback;
  if (!v->is_string()) fail(key, *v, "must be a string, got " + type_name(*v));
  return v->get<std::string>();
}

std::string StrictReader::choice(std::string_view key, std::string fallback,
                                 std::initializer_list<std::string_view> allowed) {
  const auto* v = find(key);
  std::string list;
  for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string("\"") + std::string(a) + "\"";
  if (!v) return fallback;
  if (!v->is_string()) fail(key, *v, "must be one of " + list + ", got " + type_name(*v));
  const auto s = v->get<std::string>();
  for (auto a : allowed)
    if (s == a) return s;
  fail(key, *v, "must be one of " + list);
}

StrictReader StrictReader::object(std::string_view key) {
  static const nlohmann::json empty = nlohmann::json::object();
  const auto* v = find(key);
  if (!v) return StrictReader(empty, key_path(key));
  return StrictReader(*v, key_path(key));
}

void StrictReader::finish() const {
  std::string unknown;
  for (const auto& [k, v] : object_.items()) {
    if (!read_.contains(k)) unknown += (unknown.empty() ? "'" : ", '") + key_path(k) + "'";
  }
  if (!unknown.empty()) {
    std::string known;
    for (const auto& k : read_) known += (known.empty() ? "" : ", ") + k;
    throw ConfigError("preset has unknown key " + unknown + " (allowed here: " + known + ")");
  }
}

}  // namespace sfs
