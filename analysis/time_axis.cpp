#include "analysis/time_axis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/prose_numbers.hpp"

namespace sfs::analysis {

using nlohmann::json;

namespace {
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

/// rms co-linearity angle of the valid cells with I > icut.
double colinearity_above(const CellMaps& c, double icut, int& cells) {
  double s = 0;
  cells = 0;
  for (std::size_t k = 0; k < c.valid.size(); ++k)
    if (c.valid[k] == 1.0 && c.inertial[k] > icut) s += c.colinearity[k] * c.colinearity[k], ++cells;
  return cells ? std::sqrt(s / cells) : std::nan("");
}

/// Standard errors by which the blocks MSER drops must differ from the kept ones for the cut
/// to count. MSER picks the cut where the dropped blocks deviate most, so the usual 2 would
/// flag 14 % of white-noise series of 20 blocks (20 % of 10); 3 flags 4 % (7 %) and still
/// finds 95 % of transients that start 5 block-sd high and decay over 2 blocks.
constexpr double transient_significance = 3.0;
constexpr const char* steady_rule =
    "MSER on the blocks' W_mid; its cut counts when the dropped blocks differ by more than 3 standard errors";

/// Warn when block means are correlated beyond this lag-1 autocorrelation.
constexpr double correlated_blocks = 0.3;
}  // namespace

SteadyStart steady_start(const std::vector<double>& series) {
  SteadyStart out;
  std::vector<std::size_t> at;  // block index of each finite point
  for (std::size_t i = 0; i < series.size(); ++i)
    if (std::isfinite(series[i])) at.push_back(i);
  const std::size_t n = at.size();
  out.first = series.size();
  if (n < 3) return out;
  const auto x = [&](std::size_t i) { return series[at[i]]; };
  const auto tail = [&](std::size_t d, double& mean, double& sse) {
    mean = 0, sse = 0;
    for (std::size_t i = d; i < n; ++i) mean += x(i);
    mean /= static_cast<double>(n - d);
    for (std::size_t i = d; i < n; ++i) sse += (x(i) - mean) * (x(i) - mean);
  };
  std::size_t best = 0;
  double best_score = std::numeric_limits<double>::infinity();
  for (std::size_t d = 0; d <= n / 2; ++d) {
    double mean = 0, sse = 0;
    tail(d, mean, sse);
    const double kept = static_cast<double>(n - d);
    if (const double score = sse / (kept * kept); score < best_score) best_score = score, best = d;
  }
  double mean = 0, sse = 0;
  tail(best, mean, sse);
  const double sd = std::sqrt(sse / static_cast<double>(n - best - 1));
  if (best > 0) {
    double dropped = 0;
    for (std::size_t i = 0; i < best; ++i) dropped += x(i);
    dropped /= static_cast<double>(best);
    const double se = sd * std::sqrt(1.0 / static_cast<double>(best) + 1.0 / static_cast<double>(n - best));
    out.transient = std::fabs(dropped - mean) > transient_significance * se;
  }
  if (!out.transient) {
    best = 0;
    tail(0, mean, sse);
    out.mean = mean, out.sd = std::sqrt(sse / static_cast<double>(n - 1));
  } else {
    out.mean = mean, out.sd = sd;
    out.at_bound = best == n / 2;
  }
  // Steady from the first block when no transient is cut, even if that block's point is not
  // finite (a failed fit there is no later start).
  out.first = out.transient ? at[best] : 0;
  return out;
}

double lag1_autocorrelation(const std::vector<double>& s) {
  std::vector<double> v;
  for (double x : s)
    if (std::isfinite(x)) v.push_back(x);
  if (v.size() < 3) return std::nan("");
  double mean = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double num = 0, den = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    den += (v[i] - mean) * (v[i] - mean);
    if (i + 1 < v.size()) num += (v[i] - mean) * (v[i + 1] - mean);
  }
  // A series constant to round-off has no autocorrelation to speak of.
  return den > 1e-20 * mean * mean * static_cast<double>(v.size()) && den > 0 ? num / den : std::nan("");
}

json time_axis(const std::vector<Estimate>& blocks, const std::vector<FieldBlock>& spans, const Estimate& whole,
               const Preset& p, double analysed_from) {
  const std::size_t K = blocks.size();
  json out = {{"blocks", K}};
  json warnings = json::array();
  if (K < 2) {
    out["series"] = json::array();
    out["warnings"] = warnings;
    return out;
  }
  // The whole window's mid-height row.
  std::size_t mid_row = 0;
  bool have_mid = false;
  if (whole.values.at("shear_zone").at("z_mid").is_number()) {
    const double zm = whole.values.at("shear_zone").at("z_mid");
    for (std::size_t i = 0; i < whole.sheets.heights.size(); ++i)
      if (std::fabs(whole.sheets.heights[i].z - zm) < 1e-9) mid_row = i, have_mid = true;
  }
  const double tol = p.analysis.tolerances.colinearity;
  std::vector<double> t, wmid, rms_at_cut;
  for (std::size_t b = 0; b < K; ++b) {
    const auto& E = blocks[b];
    t.push_back(0.5 * (spans[b].t_start + spans[b].t_end));
    double w = std::nan("");
    if (have_mid && mid_row < E.sheets.heights.size()) {
      const auto& h = E.sheets.heights[mid_row];
      if (h.fit.ok && h.fit.width > 0 && h.fit.width_err < h.fit.width) w = h.fit.width;
    }
    wmid.push_back(w);
    int cells = 0;
    rms_at_cut.push_back(colinearity_above(E.cells, p.analysis.I_cut, cells));
  }
  // I_cut(t) at fixed co-linearity accuracy.
  const double target = median(rms_at_cut);
  std::vector<double> icut_t(K, std::nan(""));
  for (std::size_t b = 0; b < K && std::isfinite(target); ++b)
    for (int q = 0; q <= 60; ++q) {
      const double icut = std::pow(10.0, -7.0 + 0.1 * q);
      int cells = 0;
      const double r = colinearity_above(blocks[b].cells, icut, cells);
      if (cells >= 10 && r <= target) {
        icut_t[b] = icut;
        break;
      }
    }
  json series = json::array();
  for (std::size_t b = 0; b < K; ++b) {
    const auto& c = blocks[b].cells;
    int zone = 0, colinear = 0;
    for (std::size_t k = 0; k < c.valid.size(); ++k) {
      if (c.valid[k] != 1.0) continue;
      zone += c.zone[k] == 1.0;
      colinear += std::fabs(c.colinearity[k]) < tol;
    }
    series.push_back({{"t_start", spans[b].t_start}, {"t_end", spans[b].t_end}, {"t", t[b]}, {"W_mid", number(wmid[b])},
                      {"zone_cells", zone}, {"colinear_cells", colinear}, {"I_cut", number(icut_t[b])},
                      {"colinearity_rms_at_I_cut", number(rms_at_cut[b])}});
  }
  out["series"] = series;
  out["colinearity_target_rad"] = number(target);
  out["colinearity_tolerance_rad"] = tol;

  // I_cut ~ t^beta.
  {
    std::vector<double> lx, ly;
    for (std::size_t b = 0; b < K; ++b)
      if (std::isfinite(icut_t[b]) && t[b] > 0) lx.push_back(std::log(t[b])), ly.push_back(std::log(icut_t[b]));
    const auto f = fit_line(lx, ly);
    out["I_cut_exponent"] = f.ok ? json{{"beta", f.b}, {"beta_err", f.sb}, {"points", f.n}, {"paper_guess", -1.0}}
                                 : json{{"beta", nullptr}, {"beta_err", nullptr}, {"points", f.n}, {"paper_guess", -1.0}};
  }

  // The first analysed block (analysis.window_start keeps those whose middle is past it).
  std::size_t first_analysed = 0;
  while (first_analysed < K && 0.5 * (spans[first_analysed].t_start + spans[first_analysed].t_end) < analysed_from)
    ++first_analysed;

  // Steady state of W_mid.
  {
    double mw = 0;
    int nw = 0;
    for (double x : wmid)
      if (std::isfinite(x)) mw += x, ++nw;
    const SteadyStart st = steady_start(wmid);
    if (st.first < K && nw >= 2) {
      mw /= nw;
      out["steady"] = {{"rule", steady_rule},
                       {"W_mid_mean", mw}, {"W_mid_steady", st.mean}, {"W_mid_block_sd", st.sd},
                       {"transient", st.transient}, {"since", spans[st.first].t_start},
                       {"window_start", spans.front().t_start}, {"analysed_from", analysed_from}};
      // The steady time is known to a block: quoted at the blocks' mean length, rounded down
      // so that analysis.window_start set to it keeps that block (window_from keeps the blocks
      // whose middle is at or after it).
      const double block = (spans.back().t_end - spans.front().t_start) / static_cast<double>(K);
      const double settled = prose::round_down_to_error(spans[st.first].t_start, block);
      const std::string since = prose::format_to_error(settled, block);
      if (st.at_bound)
        warnings.push_back("W at mid-height may not be steady in the window: its transient reaches the half of the blocks "
                           "that the steady-state rule can cut (from t = " + since + " t0); run longer");
      else if (st.first > first_analysed)  // by block: the first sample's time lies past analysed_from
        warnings.push_back("the averaging window starts before the flow is steady: W at mid-height settles only from t = " +
                           since + " t0 (window from " + prose::format_to_error(analysed_from, block) +
                           " t0); start sampling.t_start later, or set analysis.window_start = " + since +
                           " to average from there");
    } else {
      out["steady"] = {{"rule", steady_rule},
                       {"W_mid_mean", nullptr}, {"W_mid_steady", nullptr}, {"W_mid_block_sd", nullptr},
                       {"transient", nullptr}, {"since", nullptr},
                       {"window_start", spans.front().t_start}, {"analysed_from", analysed_from}};
    }
  }

  // Lag-1 autocorrelations of the block series.
  {
    // Over the analysed blocks only: they are the jackknife's, whose independence this judges
    // (a transient before analysis.window_start would read as correlation).
    const std::size_t a0 = first_analysed;
    const std::size_t KA = K - a0;
    std::vector<double> flow_r, mu_r;
    const std::vector<double> wmid_analysed(wmid.begin() + static_cast<std::ptrdiff_t>(a0), wmid.end());
    const auto& wc = whole.cells;
    for (std::size_t k = 0; k < wc.fitted.size(); ++k) {
      if (wc.fitted[k] != 1.0) continue;
      std::vector<double> mu;
      for (std::size_t b = a0; b < K; ++b) mu.push_back(blocks[b].cells.ratio[mu_eff_ratio][k]);
      mu_r.push_back(lag1_autocorrelation(mu));
    }
    for (std::size_t k = 0; k < wc.fitted.size(); ++k) {
      if (wc.fitted[k] != 1.0) continue;
      std::vector<double> g;
      for (std::size_t b = a0; b < K; ++b) g.push_back(blocks[b].cells.gamma_dot[k]);
      flow_r.push_back(lag1_autocorrelation(g));
    }
    const double rw = lag1_autocorrelation(wmid_analysed), rf = median(flow_r), rm = median(mu_r);
    out["lag1_autocorrelation"] = {{"W_mid", number(rw)}, {"gamma_dot_median", number(rf)}, {"mu_eff_median", number(rm)},
                                   {"blocks", KA}, {"white_noise", -1.0 / static_cast<double>(KA)}, {"warn_above", correlated_blocks}};
    for (const auto& [name, r] : {std::pair<const char*, double>{"W at mid-height", rw}, {"the strain rate (median over the zone)", rf},
                                  {"mu_eff (median over the zone)", rm}})
      if (std::isfinite(r) && r > correlated_blocks)
        warnings.push_back(std::string("time blocks may be too short to be independent: the lag-1 autocorrelation of ") + name +
                           " is " + prose::format_number(r) + " (about -1/K for independent blocks); errors may be understated (the flow's "
                           "profile's are widened by the blocks' memory, errors.memory; the others are not)");
  }
  out["warnings"] = warnings;
  return out;
}

}  // namespace sfs::analysis
