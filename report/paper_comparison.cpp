#include "report/paper_comparison.hpp"

#include <cmath>

#include "core/paper.hpp"
#include "report/format.hpp"

namespace sfs::report {

namespace {

using nlohmann::json;

/// ours, ours_err, ours_sys from summary[object][key], key_err, key_sys.
void ours_from(ComparisonRow& r, const json& s, const char* object, const char* key, double scale = 1.0) {
  const json& o = s.at(object);
  const auto v = number_at(o, key), e = number_at(o, std::string(key) + "_err"), y = number_at(o, std::string(key) + "_sys");
  if (v) r.ours = scale * *v;
  if (e) r.ours_err = std::fabs(scale) * *e;
  if (y) r.ours_sys = std::fabs(scale) * *y;
}

/// Fills deviation and verdict from ours and the paper's value with all their errors.
void judge(ComparisonRow& r, double sigmas) {
  if (!r.ours || !r.paper_value) {
    r.verdict = "not comparable";
    return;
  }
  const double e = std::sqrt(std::pow(r.ours_err.value_or(0.0), 2) + std::pow(r.ours_sys.value_or(0.0), 2) +
                             std::pow(r.paper_err.value_or(0.0), 2));
  if (!(e > 0.0)) {
    r.verdict = "not comparable";
    return;
  }
  r.deviation = std::fabs(*r.ours - *r.paper_value) / e;
  r.verdict = *r.deviation <= sigmas ? "agrees" : "differs";
}

const json* check_named(const json& summary, const std::string& name) {
  for (const auto& c : summary.at("checks"))
    if (c.at("name") == name) return &c;
  return nullptr;
}

/// A row read from a check: its value, errors and status.
ComparisonRow from_check(const json& summary, const char* check, const char* quantity, const char* symbol, const char* paper,
                         const std::string& comment) {
  ComparisonRow r{quantity, symbol, {}, {}, {}, paper, {}, {}, {}, "", comment};
  const json* c = check_named(summary, check);
  if (!c) {
    r.verdict = "not comparable";
    return r;
  }
  const std::string status = c->at("status");
  if (status == "not applicable") {
    r.verdict = "not applicable";
    r.comment = c->value("reason", std::string());
    return r;
  }
  if (c->at("value").is_number()) r.ours = c->at("value").get<double>();
  if (c->at("value_err").is_number()) r.ours_err = c->at("value_err").get<double>();
  if (c->at("value_sys").is_number()) r.ours_sys = c->at("value_sys").get<double>();
  r.verdict = status == "pass" ? "agrees" : "differs";
  return r;
}

}  // namespace

std::vector<ComparisonRow> compare_with_paper(const json& s, double sigmas) {
  std::vector<ComparisonRow> rows;
  const bool linear = s.at("geometry") == "linear";
  {
    ComparisonRow r{"curvature of μ_eff(θ) at θ = 0, normalised", "κ = −μ''(0)/μ(0)", {}, {}, {},
                    format_with_error(paper::d2mu_dtheta2, paper::d2mu_dtheta2_err), paper::d2mu_dtheta2,
                    paper::d2mu_dtheta2_err, {}, {},
                    "the paper's ∂θθμ_eff ≈ 2.5(5); its α = 0.35 corresponds to κ = 1/α − 1 ≈ 1.9"};
    ours_from(r, s, "width_exponent", "kappa");
    judge(r, sigmas);
    rows.push_back(r);
  }
  {
    ComparisonRow r{"curvature of μ_eff(θ) at θ = 0, as fitted", "−2c = −μ''(0)", {}, {}, {},
                    format_with_error(paper::d2mu_dtheta2, paper::d2mu_dtheta2_err), paper::d2mu_dtheta2,
                    paper::d2mu_dtheta2_err, {}, {},
                    "the quadratic coefficient itself, not divided by μ(0) (the paper's formula read literally)"};
    ours_from(r, s, "width_exponent", "two_c", -1.0);
    judge(r, sigmas);
    rows.push_back(r);
  }
  {
    ComparisonRow r{"width exponent from the stresses", "α = 1/(1 + κ)", {}, {}, {},
                    format_with_error(paper::alpha, paper::alpha_err), paper::alpha, paper::alpha_err, {}, {},
                    "force balance along the flow for sheets x ∝ z^α"};
    ours_from(r, s, "width_exponent", "alpha");
    judge(r, sigmas);
    if (!linear) {
      r.verdict = "not applicable";
      r.comment = "no relation between μ_eff(θ) and the width is known in the cylindrical cell (paper)";
    }
    rows.push_back(r);
  }
  {
    // The paper gives a range (its runs, Fenistein, Xiang), read as centre ± half-width.
    const double centre = 0.5 * (paper::alpha_W_range_low + paper::alpha_W_range_high);
    const double half = 0.5 * (paper::alpha_W_range_high - paper::alpha_W_range_low);
    ComparisonRow r{"width exponent from the flow profiles", "α_W (W ∝ z^α_W)", {}, {}, {}, "0.25–0.4", centre, half, {}, {},
                    "erf fits of the flow at each height; the paper's key check is α_W = α"};
    ours_from(r, s, "width_exponent", "alpha_W");
    judge(r, sigmas);
    rows.push_back(r);
  }
  {
    ComparisonRow r = from_check(s, "alpha_matches_alpha_W", "width exponents agree", "|α − α_W| / error",
                                 "agree (the paper's key check)", "");
    if (const json* c = check_named(s, "alpha_matches_alpha_W"); c && r.verdict != "not applicable") {
      r.ours_err.reset(), r.ours_sys.reset();  // the value is already in combined errors
      r.deviation = r.ours;
      r.comment = "α − α_W = " + format_stat_sys(*c, "difference") + "; agreement within " +
                  format_setting(c->at("tolerance").get<double>()) + " combined errors";
      if (const auto smallest = number_at(*c, "smallest_detectable_difference"); smallest)
        r.comment += ", so the smallest difference it could detect is " + format_json_value(*smallest, 2);
    }
    rows.push_back(r);
  }
  const std::string rms = "rms deviation of the fit over the zone; tolerance ";
  const auto tol = [&](const char* name) {
    const json* c = check_named(s, name);
    return c ? format_setting(c->at("tolerance").get<double>()) : std::string("n/a");
  };
  rows.push_back(from_check(s, "sigma12_over_sigma33_zero", "σ12/σ33 vanishes", "rms |σ12/σ33|", "≈ 0", rms + tol("sigma12_over_sigma33_zero")));
  rows.push_back(from_check(s, "sigma13_over_sigma33_zero", "σ13/σ33 vanishes", "rms |σ13/σ33|", "≈ 0", rms + tol("sigma13_over_sigma33_zero")));
  rows.push_back(from_check(s, "sigma22_over_sigma33_one", "σ22/σ33 is one", "rms |σ22/σ33 − 1|", "≈ 1, independent of θ",
                            rms + tol("sigma22_over_sigma33_one")));
  rows.push_back(from_check(s, "stress_colinear_with_strain_rate", "stress and strain rate are co-linear",
                            "rms misalignment [rad]", "co-linear in the zone",
                            "principal axes of the fitted ratios against the strain rate's; tolerance " +
                                tol("stress_colinear_with_strain_rate") + " rad"));
  rows.push_back(from_check(s, "mu_eff_maximal_near_theta_0", "μ_eff is maximal in the middle of the zone", "θ* of the μ_eff maximum",
                            "θ* = 0", "tolerance " + tol("mu_eff_maximal_near_theta_0") + " rad"));
  {
    ComparisonRow r{"μ_eff at θ = 0", "μ_eff(0)", {}, {}, {}, "not given", {}, {}, {}, "not comparable",
                    "the fit's value at θ = 0; the paper's Fig. 2a reads about 0.3–0.35"};
    ours_from(r, s, "mu_eff", "at_theta_0");
    rows.push_back(r);
  }
  // The paper's Fig. 2 (linear) reads a variation of about 10 %; its Fig. 4 (cylinder) says only
  // that mu_eff and P'/P vary over the zone: there a variation counts when it is more than two
  // combined errors from none.
  const auto varies = [&](ComparisonRow& r) {
    if (!r.ours) {
      r.verdict = "not comparable";
      return;
    }
    const double e = std::hypot(r.ours_err.value_or(0.0), r.ours_sys.value_or(0.0));
    r.deviation = e > 0.0 ? std::optional<double>(*r.ours / e) : std::nullopt;
    r.verdict = e > 0.0 && *r.ours > 2.0 * e ? "agrees" : "not shown";
    r.comment += "; it varies where it is more than two combined errors from none";
  };
  {
    ComparisonRow r{"variation of μ_eff over the zone", "(max − min)/max of the fit", {}, {}, {},
                    linear ? "≈ 10 %" : "varies over the zone (Fig. 4)", linear ? std::optional<double>(paper::mu_eff_variation) : std::nullopt,
                    {}, {}, {}, "the headline fit evaluated over the zone's θ range"};
    ours_from(r, s, "mu_eff", "variation");
    if (!linear) {
      varies(r);
    } else if (r.ours) {
      // "Roughly 10 %": agreement within a factor of two.
      const double q = *r.ours / paper::mu_eff_variation;
      r.verdict = q > 0.5 && q < 2.0 ? "agrees" : "differs";
      r.comment += "; agreement means within a factor of two of 10 %";
    } else {
      r.verdict = "not comparable";
    }
    rows.push_back(r);
  }
  {
    ComparisonRow r{"P′/P = σ11/σ33 at θ = 0", "P′/P(0)", {}, {}, {}, "< 1 (P′ ≠ P, Fig. " + std::string(linear ? "2" : "4") + ")",
                    1.0, {}, {}, "not comparable",
                    "the headline fit's value at θ = 0; μ(I) rheology has P′ = P; below 1 where it is more than two combined errors below"};
    ours_from(r, s, "p_prime_over_p", "at_theta_0");
    if (r.ours) {
      const double e = std::hypot(r.ours_err.value_or(0.0), r.ours_sys.value_or(0.0));
      r.deviation = e > 0.0 ? std::optional<double>(std::fabs(1.0 - *r.ours) / e) : std::nullopt;
      r.verdict = e > 0.0 && 1.0 - *r.ours > 2.0 * e ? "agrees" : (e > 0.0 && *r.ours - 1.0 > 2.0 * e ? "differs" : "not shown");
    }
    rows.push_back(r);
  }
  {
    ComparisonRow r{"variation of P′/P over the zone", "(max − min)/max of the fit", {}, {}, {},
                    std::string("varies over the zone (Fig. ") + (linear ? "2" : "4") + ")", {}, {}, {}, {},
                    "the headline fit evaluated over the zone's θ range"};
    ours_from(r, s, "p_prime_over_p", "variation");
    varies(r);
    rows.push_back(r);
  }
  return rows;
}

json to_json(const ComparisonRow& r) {
  const auto opt = [](const std::optional<double>& x) { return x ? json_number(*x) : json(nullptr); };
  return {{"quantity", r.quantity},       {"symbol", r.symbol},
          {"ours", opt(r.ours)},          {"ours_err", opt(r.ours_err)},
          {"ours_sys", opt(r.ours_sys)},  {"paper", r.paper},
          {"paper_value", opt(r.paper_value)}, {"paper_err", opt(r.paper_err)},
          {"deviation_sigmas", opt(r.deviation)}, {"verdict", r.verdict},
          {"comment", r.comment}};
}

}  // namespace sfs::report
