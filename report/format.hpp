#pragma once
// Numbers as a physicist reads them in a report: the prose formats of core/prose_numbers.hpp
// ("0.392 ± 0.017", "18.8"), read from JSON objects, and JSON numbers that are never NaN
// (JSON has none: they become null).
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/prose_numbers.hpp"

namespace sfs::report {

/// The prose formats of every number the reports print (core/prose_numbers.hpp).
using prose::format_number;
using prose::format_setting;
using prose::format_stat_sys;
using prose::format_to_error;
using prose::format_with_error;
/// A JSON number, or null when x is NaN or infinite.
[[nodiscard]] nlohmann::json json_number(double x);
/// A JSON value as report text: numbers by format_number, null as "n/a", strings as
/// they are, anything else as JSON.
[[nodiscard]] std::string format_json_value(const nlohmann::json& v, int digits = 3);
/// obj[value] +- obj[error] (format_with_error), the value alone when there is no error,
/// "n/a" when there is no value.
[[nodiscard]] std::string format_value_error(const nlohmann::json& obj, const char* value, const char* error);
/// obj[key] with obj[key_err] and obj[key_sys], by format_stat_sys.
[[nodiscard]] std::string format_stat_sys(const nlohmann::json& obj, const std::string& key);
/// The number at j[key] when it is one, else nullopt (null, missing, or not a number).
[[nodiscard]] std::optional<double> number_at(const nlohmann::json& j, const std::string& key);

}  // namespace sfs::report
