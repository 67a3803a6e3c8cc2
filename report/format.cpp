#include "report/format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sfs::report {

std::string format_json_value(const nlohmann::json& v, int digits) {
  if (v.is_number()) return format_number(v.get<double>(), digits);
  if (v.is_null()) return "n/a";
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

std::string format_value_error(const nlohmann::json& obj, const char* value, const char* error) {
  const auto x = number_at(obj, value), dx = number_at(obj, error);
  if (!x) return "n/a";
  return dx ? format_with_error(*x, *dx) : format_number(*x);
}

std::string format_stat_sys(const nlohmann::json& obj, const std::string& key) {
  return format_stat_sys(number_at(obj, key), number_at(obj, key + "_err"), number_at(obj, key + "_sys"));
}

nlohmann::json json_number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

std::optional<double> number_at(const nlohmann::json& j, const std::string& key) {
  if (!j.is_object()) return std::nullopt;
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return std::nullopt;
  return it->get<double>();
}

}  // namespace sfs::report
