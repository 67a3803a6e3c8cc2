#include "analysis/checks.hpp"

#include <cmath>
#include <string>

namespace sfs::analysis {

using nlohmann::json;

namespace {

struct Value {
  double v = std::nan(""), stat = std::nan(""), sys = std::nan("");
  [[nodiscard]] bool known() const { return std::isfinite(v); }
  [[nodiscard]] double total() const {
    const double s = std::isfinite(stat) ? stat : 0.0, y = std::isfinite(sys) ? sys : 0.0;
    return std::isfinite(stat) || std::isfinite(sys) ? std::hypot(s, y) : std::nan("");
  }
};

Value value_at(const json& s, const std::string& object, const std::string& key) {
  Value v;
  const json::json_pointer ptr(object);
  if (!s.contains(ptr)) return v;
  const auto& o = s.at(ptr);
  const auto num = [&](const std::string& k) {
    return o.contains(k) && o.at(k).is_number() ? o.at(k).get<double>() : std::nan("");
  };
  v.v = num(key), v.stat = num(key + "_err"), v.sys = num(key + "_sys");
  return v;
}

json opt(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json tolerance_check(const std::string& name, const Value& v, double tol, const std::string& rule) {
  const bool pass = v.known() && v.v < tol;
  const double e = v.total();
  json c = {{"name", name}, {"value", opt(v.v)}, {"value_err", opt(v.stat)}, {"value_sys", opt(v.sys)},
            {"tolerance", tol}, {"pass", pass}, {"status", pass ? "pass" : "fail"}, {"rule", rule}};
  c["decisive"] = v.known() && std::isfinite(e) ? json(std::fabs(v.v - tol) > 2.0 * e) : json(nullptr);
  return c;
}

json not_applicable(const std::string& name, double tol, const std::string& rule, const std::string& reason) {
  return {{"name", name}, {"value", nullptr}, {"value_err", nullptr}, {"value_sys", nullptr}, {"tolerance", tol},
          {"pass", nullptr}, {"status", "not applicable"}, {"decisive", nullptr}, {"rule", rule}, {"reason", reason}};
}

}  // namespace

json summary_checks(const json& s, const Preset& p) {
  const auto& t = p.analysis.tolerances;
  const bool linear = s.at("geometry") == "linear";
  json out = json::array();
  const std::string rule = "rms over the zone of |quadratic fit(theta) - target| < tolerance";
  out.push_back(tolerance_check("sigma12_over_sigma33_zero", value_at(s, "/deviations", "s12"), t.zero_ratio, rule));
  out.push_back(tolerance_check("sigma13_over_sigma33_zero", value_at(s, "/deviations", "s13"), t.zero_ratio, rule));
  out.push_back(tolerance_check("sigma22_over_sigma33_one", value_at(s, "/deviations", "s22"), t.unit_ratio, rule));
  out.push_back(tolerance_check("stress_colinear_with_strain_rate", value_at(s, "/deviations", "colinearity"), t.colinearity,
                                "rms over the zone of the angle between the principal axes of the fitted stress ratios "
                                "in the 2-3 plane and those of the strain rate < tolerance [rad]"));
  const std::string max_rule = "quadratic fit has a maximum (c < 0) at |theta*| < tolerance [rad]";
  const std::string alpha_rule = "|alpha - alpha_W| / combined error (statistical and systematic) < tolerance";
  if (linear) {
    const Value vertex = value_at(s, "/mu_eff", "vertex_theta");
    const auto& full = s.at("fits").at("s23").at("inside");
    const bool maximum = full.at("c").is_number() && full.at("c").get<double>() < 0.0;
    json c = tolerance_check("mu_eff_maximal_near_theta_0", Value{std::fabs(vertex.v), vertex.stat, vertex.sys}, 0.2, max_rule);
    c["value"] = opt(vertex.v);
    if (!maximum) c["pass"] = false, c["status"] = "fail", c["decisive"] = nullptr;
    out.push_back(c);
    const Value d = value_at(s, "/width_exponent", "alpha_minus_alpha_W");
    const double e = d.total();
    const double dev = d.known() && e > 0 ? std::fabs(d.v) / e : std::nan("");
    const bool pass = std::isfinite(dev) && dev < t.alpha_sigmas;
    // What the check can tell apart: a difference below tolerance x the combined error passes
    // whatever its truth (the kappa-precision issue: with 0.12 it could not tell alpha = alpha_W
    // from alpha = alpha_W / 2).
    const double detectable = e > 0 ? t.alpha_sigmas * e : std::nan("");
    out.push_back({{"name", "alpha_matches_alpha_W"}, {"value", opt(dev)}, {"value_err", nullptr}, {"value_sys", nullptr},
                   {"difference", opt(d.v)}, {"difference_err", opt(d.stat)}, {"difference_sys", opt(d.sys)},
                   {"smallest_detectable_difference", opt(detectable)},
                   {"tolerance", t.alpha_sigmas}, {"pass", pass}, {"status", pass ? "pass" : "fail"}, {"decisive", nullptr},
                   {"rule", alpha_rule}});
  } else {
    out.push_back(not_applicable("mu_eff_maximal_near_theta_0", 0.2, max_rule,
                                 "in the cylindrical cell there is no reason for mu_eff to be maximal in the middle of the zone (paper, cylindrical results)"));
    out.push_back(not_applicable("alpha_matches_alpha_W", t.alpha_sigmas, alpha_rule,
                                 "the relation alpha = 1/(1 + kappa) follows from force balance for straight sheets x ~ z^alpha; "
                                 "in the cylindrical cell no relation between mu_eff(theta) and the zone's width is known (paper)"));
  }
  return out;
}

}  // namespace sfs::analysis
