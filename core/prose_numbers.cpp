#include "core/prose_numbers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace sfs::prose {

namespace {

/// The decimals that give e two significant digits, or nullopt where fixed notation would
/// not read well (errors below 1e-4 or from 1e6 on).
std::optional<int> decimals_for_error(double e) {
  if (!(e > 0.0) || !std::isfinite(e)) return std::nullopt;
  const int exponent = static_cast<int>(std::floor(std::log10(e)));
  if (exponent < -4 || exponent >= 6) return std::nullopt;
  return std::max(0, 1 - exponent);
}

std::string fixed(double x, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  return buf;
}

std::string general(double x, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

}  // namespace

std::string format_number(double x, int digits) {
  if (!std::isfinite(x)) return "n/a";
  if (x == 0.0) return "0";
  const double a = std::fabs(x);
  if (a >= 1e-3 && a < 1e6) {
    const int exponent = static_cast<int>(std::floor(std::log10(a)));
    return fixed(x, std::max(0, digits - 1 - exponent));
  }
  return general(x, digits);
}

std::string format_with_error(double v, double e) {
  if (!std::isfinite(v)) return "n/a";
  if (!(e > 0.0) || !std::isfinite(e)) return format_number(v);
  if (const auto d = decimals_for_error(e)) return fixed(v, *d) + " ± " + fixed(e, *d);
  return general(v, 3) + " ± " + general(e, 2);
}

std::string format_to_error(double v, double e) {
  if (!std::isfinite(v)) return "n/a";
  if (const auto d = decimals_for_error(e)) return fixed(v, *d);
  return format_number(v);
}

double round_down_to_error(double v, double e) {
  const auto d = decimals_for_error(e);
  if (!d || !std::isfinite(v)) return v;
  const double scale = std::pow(10.0, *d);
  // A hair above v, so that a value lying on the place (18.8 held as 18.799999999999997)
  // stays itself.
  return std::floor(v * scale * (1.0 + 1e-12)) / scale;
}

std::string format_stat_sys(std::optional<double> v, std::optional<double> stat, std::optional<double> sys) {
  if (!v || !std::isfinite(*v)) return "n/a";
  const double e = std::max(stat.value_or(0.0), sys.value_or(0.0));
  if (!(e > 0.0) || !std::isfinite(e)) return format_number(*v);
  const auto d = decimals_for_error(e);
  const auto text = [&](double x, int digits) { return d ? fixed(x, *d) : general(x, digits); };
  std::string out = text(*v, 3);
  if (stat && std::isfinite(*stat)) out += " ± " + text(*stat, 2);
  if (sys && std::isfinite(*sys)) out += " ± " + text(*sys, 2) + " (sys)";
  return out;
}

std::string format_setting(double v, int digits) {
  if (!std::isfinite(v)) return "n/a";
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

}  // namespace sfs::prose
