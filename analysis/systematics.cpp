#include "analysis/systematics.hpp"

#include <algorithm>
#include <cmath>

#include "analysis/resampling.hpp"
#include "core/prose_numbers.hpp"

namespace sfs::analysis {

using nlohmann::json;

std::vector<Variant> systematic_variants(const Preset& p) {
  std::vector<Variant> out;
  const auto& a = p.analysis;
  const auto add = [&](const std::string& source, const std::string& label, auto&& change) {
    Preset q = p;
    change(q.analysis);
    out.push_back({source, label, q});
  };
  const auto text = [](double v) { return prose::format_setting(v); };  // a variant's setting, as written
  for (double icut : a.I_cut_scan)
    if (icut != a.I_cut) add("I_cut", text(icut), [&](AnalysisParams& q) { q.I_cut = icut; });
  for (double d : {-1.0, 1.0}) {
    if (a.wall_margin + d >= 0.0)
      add("wall_margin", text(a.wall_margin + d), [&](AnalysisParams& q) { q.wall_margin += d; });
    if (a.surface_margin + d >= 0.0)
      add("surface_margin", text(a.surface_margin + d), [&](AnalysisParams& q) { q.surface_margin += d; });
  }
  for (double s : a.smoothing > 0.0 ? std::vector<double>{0.0, 2.0 * a.smoothing} : std::vector<double>{0.9})
    add("smoothing", text(s), [&](AnalysisParams& q) { q.smoothing = s; });
  const std::string other = a.height_origin == "floor_top" ? "floor_centres" : "floor_top";
  add("height_origin", other, [&](AnalysisParams& q) { q.height_origin = other; });
  const std::string width = a.sheet_width == "power_law" ? "free" : "power_law";
  add("sheet_width", width, [&](AnalysisParams& q) { q.sheet_width = width; });
  for (std::int64_t d : {std::int64_t{1}, a.sheet_centre_max_degree + 2})
    if (d != a.sheet_centre_max_degree)
      add("sheet_centre", "degree <= " + std::to_string(d), [&](AnalysisParams& q) { q.sheet_centre_max_degree = d; });
  return out;
}

const std::vector<std::string>& budget_headlines() {
  static const std::vector<std::string> h = {
      "/width_exponent/kappa", "/width_exponent/alpha", "/width_exponent/alpha_W", "/width_exponent/alpha_minus_alpha_W",
      "/mu_eff/at_theta_0",    "/deviations/s12",       "/deviations/s13",         "/deviations/s22"};
  return h;
}

double shift_beyond_noise(double shift, double error) {
  if (!std::isfinite(error) || error <= 0.0) return shift;
  const double excess = shift * shift - error * error;
  return excess > 0.0 ? std::copysign(std::sqrt(excess), shift) : 0.0;
}

SystematicBudget systematic_budget(const json& nominal, const std::vector<Variant>& variants, const std::vector<json>& values,
                                   const std::vector<std::map<std::string, double>>& shift_errors) {
  SystematicBudget B;
  const auto nom = numeric_leaves(nominal);
  // source -> pointer -> (min, max) of the shifts beyond their noise, and of the raw shifts
  using Ranges = std::map<std::string, std::pair<double, double>>;
  std::map<std::string, Ranges> range, raw;
  std::map<std::string, json> listed;
  const auto widen = [](std::pair<double, double>& r, double x) { r.first = std::min(r.first, x), r.second = std::max(r.second, x); };
  for (std::size_t v = 0; v < variants.size(); ++v) {
    const auto& src = variants[v].source;
    auto& r = range[src];
    auto& rr = raw[src];
    if (r.empty())
      for (const auto& [k, x] : nom)
        if (std::isfinite(x)) r[k] = {0.0, 0.0}, rr[k] = {0.0, 0.0};
    const auto* errors = v < shift_errors.size() ? &shift_errors[v] : nullptr;
    const auto error_of = [&](const std::string& k) {
      if (errors == nullptr) return std::nan("");
      const auto it = errors->find(k);
      return it == errors->end() ? std::nan("") : it->second;
    };
    for (const auto& [k, x] : numeric_leaves(values[v])) {
      auto it = r.find(k);
      if (it == r.end() || !std::isfinite(x)) continue;
      const double shift = x - nom.at(k);
      widen(it->second, shift_beyond_noise(shift, error_of(k)));
      widen(rr.at(k), shift);
    }
    json row = {{"value", variants[v].label}};
    for (const auto& h : budget_headlines()) {
      const json::json_pointer ptr(h);
      const std::string leaf = h.substr(h.rfind('/') + 1);
      row[leaf] = values[v].contains(ptr) ? values[v].at(ptr) : json(nullptr);
      const double e = error_of(h);
      row[leaf + "_shift_err"] = std::isfinite(e) ? json(e) : json(nullptr);
    }
    listed[src].push_back(row);
  }
  std::map<std::string, double> sum2;
  B.sources = json::object();
  const auto is_headline = [](const std::string& k) {
    return std::find(budget_headlines().begin(), budget_headlines().end(), k) != budget_headlines().end();
  };
  for (const auto& [src, r] : range) {
    json half = json::object(), raw_half = json::object();
    for (const auto& [k, mm] : r) {
      const double h = 0.5 * (mm.second - mm.first);
      sum2[k] += h * h;
      if (!is_headline(k)) continue;
      const auto& rm = raw.at(src).at(k);
      half[k.substr(k.rfind('/') + 1)] = h;
      raw_half[k.substr(k.rfind('/') + 1)] = 0.5 * (rm.second - rm.first);
    }
    B.sources[src] = {{"variants", listed[src]}, {"half_range", half}, {"raw_half_range", raw_half}};
  }
  for (const auto& [k, s] : sum2) B.total[k] = std::sqrt(s);
  return B;
}

}  // namespace sfs::analysis
