#include "report/paper_comparison.hpp"

#include <cmath>

#include "core/paper.hpp"
#include "report/format.hpp"

namespace sfs::report {

namespace {

using nlohmann::json;

/// Fills deviation and verdict from ours and the paper's value with their errors.
void judge(ComparisonRow& r, double sigmas) {
  if (!r.ours || !r.paper_value) {
    r.verdict = "not comparable";
    return;
  }
  const double e = std::hypot(r.ours_err.value_or(0.0), r.paper_err.value_or(0.0));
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

}  // namespace

std::vector<ComparisonRow> compare_with_paper(const json& summary, std::optional<double> mu_eff_variation,
                                              double sigmas) {
  std::vector<ComparisonRow> rows;
  const auto& w = summary.at("width_exponent");
  const bool linear = summary.at("geometry") == "linear";

  {
    ComparisonRow r{"curvature of μ_eff(θ) at θ = 0, normalised", "κ = −μ''(0)/μ(0)", number_at(w, "kappa"),
                    number_at(w, "kappa_err"), format_with_error(paper::d2mu_dtheta2, paper::d2mu_dtheta2_err),
                    paper::d2mu_dtheta2, paper::d2mu_dtheta2_err, {}, {},
                    "the paper's ∂θθμ_eff ≈ 2.5(5); its α = 0.35 corresponds to κ = 1/α − 1 ≈ 1.9"};
    judge(r, sigmas);
    rows.push_back(r);
  }
  {
    const auto two_c = number_at(w, "two_c");
    // The error of 2c: twice that of the mu_eff fit's c (the even fit in the linear cell).
    const auto& fit = summary.at("fits").at("s23").at(linear ? "inside_even" : "inside");
    const auto c_err = number_at(fit, "c_err");
    ComparisonRow r{"curvature of μ_eff(θ) at θ = 0, as fitted", "−2c = −μ''(0)",
                    two_c ? std::optional<double>(-*two_c) : std::nullopt,
                    c_err ? std::optional<double>(2.0 * *c_err) : std::nullopt,
                    format_with_error(paper::d2mu_dtheta2, paper::d2mu_dtheta2_err), paper::d2mu_dtheta2,
                    paper::d2mu_dtheta2_err, {}, {},
                    "the quadratic coefficient itself, not divided by μ(0) (the paper's formula read literally)"};
    judge(r, sigmas);
    rows.push_back(r);
  }
  {
    ComparisonRow r{"width exponent from the stresses", "α = 1/(1 + κ)", number_at(w, "alpha"), number_at(w, "alpha_err"),
                    format_with_error(paper::alpha, paper::alpha_err), paper::alpha, paper::alpha_err, {}, {},
                    linear ? "force balance along the flow for sheets x ∝ z^α" : "no such relation is known in the cylinder"};
    judge(r, sigmas);
    if (!linear) r.verdict = "not comparable";
    rows.push_back(r);
  }
  {
    // The paper gives a range (its runs, Fenistein, Xiang), read as centre ± half-width.
    const double centre = 0.5 * (paper::alpha_W_range_low + paper::alpha_W_range_high);
    const double half = 0.5 * (paper::alpha_W_range_high - paper::alpha_W_range_low);
    ComparisonRow r{"width exponent from the flow profiles", "α_W (W ∝ z^α_W)", number_at(w, "alpha_W"),
                    number_at(w, "alpha_W_err"), "0.25–0.4", centre, half, {}, {},
                    "erf fits of v(x) at each height; the paper's key check is α_W = α"};
    judge(r, sigmas);
    rows.push_back(r);
  }
  {
    ComparisonRow r{"width exponents agree", "|α − α_W| / error", {}, {}, "agree (the paper's key check)", {}, {}, {}, {}, ""};
    if (const auto* c = check_named(summary, "alpha_matches_alpha_W")) {
      r.ours = c->at("value").get<double>();
      r.deviation = r.ours;
      r.verdict = c->at("pass").get<bool>() ? "agrees" : "differs";
      r.comment = "within " + format_number(c->at("tolerance").get<double>(), 2) + " combined errors";
    } else {
      r.verdict = "not comparable";
    }
    rows.push_back(r);
  }
  const auto ratio_row = [&](const char* check, const char* quantity, const char* symbol, const char* paper_text) {
    ComparisonRow r{quantity, symbol, {}, {}, paper_text, {}, {}, {}, {}, ""};
    if (const auto* c = check_named(summary, check)) {
      r.ours = c->at("value").get<double>();
      r.verdict = c->at("pass").get<bool>() ? "agrees" : "differs";
      r.comment = "rms deviation of the fit over the zone; tolerance " + format_number(c->at("tolerance").get<double>(), 2);
    } else {
      r.verdict = "not comparable";
    }
    rows.push_back(r);
  };
  ratio_row("sigma12_over_sigma33_zero", "σ12/σ33 vanishes", "rms |σ12/σ33|", "≈ 0");
  ratio_row("sigma13_over_sigma33_zero", "σ13/σ33 vanishes", "rms |σ13/σ33|", "≈ 0");
  ratio_row("sigma22_over_sigma33_one", "σ22/σ33 is one", "rms |σ22/σ33 − 1|", "≈ 1, independent of θ");
  if (linear) {
    ComparisonRow r{"μ_eff is maximal in the middle of the zone", "θ* of the μ_eff maximum", {}, {}, "θ* = 0", 0.0, {}, {}, {}, ""};
    if (const auto* c = check_named(summary, "mu_eff_maximal_near_theta_0")) {
      r.ours = c->at("value").get<double>();
      r.verdict = c->at("pass").get<bool>() ? "agrees" : "differs";
      r.comment = "tolerance " + format_number(c->at("tolerance").get<double>(), 2) + " rad";
    } else {
      r.verdict = "not comparable";
    }
    rows.push_back(r);
  }
  {
    ComparisonRow r{"variation of μ_eff over the zone", "(max − min)/max of the fit", mu_eff_variation, {}, "≈ 10 %",
                    paper::mu_eff_variation, {}, {}, {}, "the quadratic fit evaluated over the zone's θ range"};
    // "Roughly 10 %": agreement within a factor of two.
    if (mu_eff_variation) {
      const double q = *mu_eff_variation / paper::mu_eff_variation;
      r.verdict = q > 0.5 && q < 2.0 ? "agrees" : "differs";
      r.comment += "; agreement means within a factor of two of 10 %";
    } else {
      r.verdict = "not comparable";
    }
    rows.push_back(r);
  }
  return rows;
}

json to_json(const ComparisonRow& r) {
  const auto opt = [](const std::optional<double>& x) { return x ? json_number(*x) : json(nullptr); };
  return {{"quantity", r.quantity},       {"symbol", r.symbol},
          {"ours", opt(r.ours)},          {"ours_err", opt(r.ours_err)},
          {"paper", r.paper},             {"paper_value", opt(r.paper_value)},
          {"paper_err", opt(r.paper_err)}, {"deviation_sigmas", opt(r.deviation)},
          {"verdict", r.verdict},         {"comment", r.comment}};
}

}  // namespace sfs::report
