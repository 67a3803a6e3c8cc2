#include "render/sweep_figures.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "analysis/analyze.hpp"
#include "core/prose_numbers.hpp"
#include "render/xy_chart.hpp"

namespace sfs::render {

namespace {
/// Distinct colours for up to eight members (viridis-like, then repeated).
std::array<unsigned char, 3> colour(std::size_t k) {
  static constexpr std::array<std::array<unsigned char, 3>, 8> c = {{{68, 1, 84},
                                                                      {59, 82, 139},
                                                                      {33, 145, 140},
                                                                      {94, 201, 98},
                                                                      {200, 160, 0},
                                                                      {220, 80, 30},
                                                                      {170, 0, 80},
                                                                      {90, 90, 90}}};
  return c[k % c.size()];
}
}  // namespace

std::vector<FigureEntry> render_sweep_figures(const std::filesystem::path& out, const std::vector<SweepMember>& members,
                                              const analysis::MuOfI& law, const Preset& p) {
  const ChartStyle style = ChartStyle::of(p.render);
  const auto figs = out / "figures";
  std::filesystem::create_directories(figs);
  XYChart w, mi, mt;
  w.x_title = "z − z0 [d]", w.y_title = "W [d]", w.log_x = w.log_y = true;
  w.title = "W(z) of every member: rate independence where they collapse";
  mi.x_title = "I", mi.y_title = "μ_eff", mi.log_x = true;
  mi.title = "μ_eff against the inertial number, zone cells of every member";
  mt.x_title = "θ [rad]", mt.y_title = "μ_eff";
  mt.title = "μ_eff against θ, zone cells of every member";
  double imin = INFINITY, imax = -INFINITY;
  for (std::size_t k = 0; k < members.size(); ++k) {
    const auto a = analysis::read_analysis(members[k].folder / "analysis.h5");
    const double z0 = a.summary.at("sheets").at("origin");
    Series pts, line, cells_i, cells_t, fit;
    for (std::size_t j = 0; j < a.width.z.size(); ++j) pts.x.push_back(a.width.z[j] - z0), pts.y.push_back(a.width.width[j]);
    line = pts;
    line.line = true, line.size = 2.0f, line.label = members[k].label;
    pts.rgb = line.rgb = cells_i.rgb = cells_t.rgb = fit.rgb = colour(k);
    w.series.push_back(pts), w.series.push_back(line);
    const auto& c = a.cells;
    for (std::size_t j = 0; j < c.fitted.size(); ++j)
      if (c.fitted[j] == 1.0) {
        cells_i.x.push_back(c.inertial[j]), cells_i.y.push_back(c.ratio[analysis::mu_eff_ratio][j]);
        cells_t.x.push_back(c.theta[j]), cells_t.y.push_back(c.ratio[analysis::mu_eff_ratio][j]);
        imin = std::min(imin, c.inertial[j]), imax = std::max(imax, c.inertial[j]);
      }
    cells_i.size = cells_t.size = 3.0f;
    cells_i.label = cells_t.label = members[k].label;
    mi.series.push_back(cells_i);
    const auto& f = a.summary.at("fits").at("s23").at(a.summary.at("headline_fit").get<std::string>());
    if (f.at("a").is_number() && !cells_t.x.empty()) {
      const auto [lo, hi] = std::minmax_element(cells_t.x.begin(), cells_t.x.end());
      analysis::PolyFit q2;
      q2.a = f.at("a").get<double>(), q2.b = f.at("b").get<double>(), q2.c = f.at("c").get<double>();
      for (int q = 0; q <= 60; ++q) {
        const double th = *lo + (*hi - *lo) * q / 60.0;
        fit.x.push_back(th), fit.y.push_back(q2.at(th));
      }
      fit.line = true, fit.size = 2.5f;
    }
    mt.series.push_back(cells_t), mt.series.push_back(fit);
  }
  if (law.ok && imax > imin) {
    Series curve;
    for (int q = 0; q <= 80; ++q) {
      const double I = imin * std::pow(imax / imin, q / 80.0);
      curve.x.push_back(I), curve.y.push_back(law.at(I));
    }
    curve.line = true, curve.size = 3.5f, curve.rgb = {0, 0, 0};
    curve.label = "μ(I): μ_s = " + prose::format_with_error(law.mu_s, law.mu_s_err) + ", μ_2 = " +
                  prose::format_with_error(law.mu_2, law.mu_2_err) + ", I_0 = " + prose::format_with_error(law.I_0, law.I_0_err);
    mi.series.push_back(curve);
  }
  render_xy_chart(figs / "sweep_width.png", w, style);
  render_xy_chart(figs / "sweep_mu_vs_inertial_number.png", mi, style);
  render_xy_chart(figs / "sweep_mu_vs_theta.png", mt, style);
  return {{"sweep_width.png", "W(z) of every member on log axes: where the curves collapse, the width does not depend on the varied setting."},
          {"sweep_mu_vs_inertial_number.png", "μ_eff against the inertial number I (log) for the zone cells of every member, "
                                               "with the μ(I) law fitted to all of them (black)."},
          {"sweep_mu_vs_theta.png", "μ_eff against the sheet angle θ for the zone cells of every member, with each member's "
                                    "quadratic fit: the SFS picture where μ_eff follows θ whatever the rate."}};
}

}  // namespace sfs::render
