#include "render/render_stage.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <vtkVersion.h>

#include "analysis/analyze.hpp"
#include "core/atomic_file.hpp"
#include "render/figure_io.hpp"
#include "core/fields.hpp"
#include "core/log.hpp"
#include "core/errors.hpp"
#include "core/prose_numbers.hpp"
#include "core/json_text.hpp"
#include "core/provenance.hpp"
#include "core/sha256.hpp"
#include "render/map_figure.hpp"
#include "render/offscreen_window.hpp"
#include "render/paraview_export.hpp"
#include "render/ratio_chart.hpp"
#include "render/snapshot_figure.hpp"
#include "render/xy_chart.hpp"

namespace sfs::render {

namespace {

constexpr const auto& ratio_titles = analysis::ratio_labels;
// Expected values of the SFS form (paper eq. 1): diverging maps centre there; NaN: none.
constexpr const auto& ratio_expected = analysis::ratio_sfs_value;

double nan_unless_valid(const analysis::CellMaps& c, std::size_t k, double v) {
  return c.valid[k] == 1.0 ? v : std::nan("");
}

/// A JSON number, or NaN where the analysis could not compute it (null).
double num(const nlohmann::json& j) { return j.is_number() ? j.get<double>() : std::nan(""); }

std::vector<FigureEntry> render_figures(const Preset& p, const RunFolder& run, const std::filesystem::path& figures_dir) {
  const auto t_start = std::chrono::steady_clock::now();
  const Fields f = analysis::analysed_window(read_fields(run.fields()), p);
  const auto a = analysis::read_analysis(run.analysis());
  // The analysis must be of these fields (an interrupted or partial rebuild can leave an old one).
  const std::string fields_hash = sha256_file(run.fields());
  if (a.provenance.value("fields_sha256", std::string()) != fields_hash)
    throw RuntimeError("render: " + run.analysis().string() + " was made from another fields.h5 than " + run.fields().string() +
                       "; re-run `sfsreport analyze " + run.dir().string() + "`");
  const std::string analysis_hash = sha256_file(run.analysis());
  const auto& C = a.cells;
  const bool linear = f.grid.geometry == GeometryType::linear;
  const auto& dir = figures_dir;
  std::filesystem::create_directories(dir);
  const ChartStyle style = ChartStyle::of(p.render);
  std::vector<FigureEntry> figs;
  // Maps keep d in x and z alike: the plot's height follows the grid's aspect (margins for
  // title, axes and colour bar are about 150 px across and 120 px down at this font size).
  ChartStyle map_style = style;
  if (!a.x.empty() && !a.z.empty()) {
    const double aspect = (a.z.back() - a.z.front() + f.grid.spacing) / (a.x.back() - a.x.front() + f.grid.spacing);
    const double plot_w = style.width - 5.5 * style.font_size;
    map_style.height = std::clamp(static_cast<int>(plot_w * aspect + 4.5 * style.font_size), 200, 4 * style.width);
  }
  const std::string u_title = linear ? "x [d]" : "r [d]";
  const double icut = p.analysis.I_cut;
  const std::size_t n = C.nx * C.nz;

  // The I = I_cut boundary, dashed on every map.
  std::vector<double> log_i(n);
  for (std::size_t k = 0; k < n; ++k) log_i[k] = nan_unless_valid(C, k, std::log10(C.inertial[k]));
  auto map_panel = [&](const std::string& title, const std::vector<double>& values) {
    MapPanel m;
    m.x = a.x, m.z = a.z, m.title = title, m.x_title = u_title;
    m.values.resize(n);
    for (std::size_t k = 0; k < n; ++k) m.values[k] = nan_unless_valid(C, k, values[k]);
    m.contour = log_i, m.contour_level = std::log10(icut);
    return m;
  };

  // Fig. 2 / Fig. 4: the five ratios against theta.
  const auto& fits = a.summary.at("fits");
  const std::string headline = a.summary.at("headline_fit");
  // Ratio r's cells (zone cells in the fits black) and its headline fit.
  const auto ratio_panel = [&](int r) {
    RatioPanel panel;
    for (std::size_t k = 0; k < n; ++k)
      if (C.valid[k] == 1.0)
        panel.theta.push_back(C.theta[k]), panel.ratio.push_back(C.ratio[r][k]), panel.zone.push_back(C.fitted[k] == 1.0);
    const auto& fit = fits.at(analysis::ratio_names[r]).at(headline);
    panel.a = num(fit.value("a", nlohmann::json())), panel.b = num(fit.value("b", nlohmann::json())),
    panel.c = num(fit.value("c", nlohmann::json()));
    panel.y_title = ratio_titles[r];
    return panel;
  };
  for (int r = 0; r < 5; ++r) {
    const RatioPanel panel = ratio_panel(r);
    const std::string file = std::string("ratio_") + analysis::ratio_names[r] + "_vs_theta.png";
    render_ratio_chart(dir / file, panel, style);
    figs.push_back({file, std::string(ratio_titles[r]) + " against θ (paper Fig. " + (linear ? "2" : "4") +
                              "): zone cells in the fits black (I > I_cut, basis determined), others red; the line is the " +
                              (linear ? "even " : "") + "quadratic fit of the zone."});
  }
  // The same five panels as one figure, the paper's way: stacked, sharing one theta axis.
  {
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t k = 0; k < n; ++k)
      if (C.valid[k] == 1.0) lo = std::min(lo, C.theta[k]), hi = std::max(hi, C.theta[k]);
    if (hi > lo) {
      ChartStyle panel_style = style;
      panel_style.height = std::max(200, static_cast<int>(0.42 * style.height));
      std::vector<std::unique_ptr<AtomicFile>> tiles;
      std::vector<std::filesystem::path> paths;
      for (int r = 0; r < 5; ++r) {
        RatioPanel panel = ratio_panel(r);
        panel.fixed_theta = true, panel.theta_min = lo, panel.theta_max = hi;
        panel.legend = r == 0;
        tiles.push_back(std::make_unique<AtomicFile>(dir / ("ratio_panel_" + std::to_string(r) + ".png")));
        render_ratio_chart(tiles.back()->temp_path(), panel, panel_style);
        paths.push_back(tiles.back()->temp_path());
      }
      const std::string file = linear ? "fig2_ratios_vs_theta.png" : "fig4_ratios_vs_theta.png";
      compose_png(dir / file, paths, 1);
      figs.push_back({file, std::string("The paper's Fig. ") + (linear ? "2" : "4") +
                                ": the five ratios σij/σ33 against θ on one θ axis (top to bottom σ11, σ12, σ13, σ22, σ23 = μ_eff); "
                                "zone cells in the fits black, others red; lines: the " + (linear ? "even " : "") +
                                "quadratic fits of the zone."});
    }
  }
  // Fig. 3: maps of the ratios, sigma33, theta, gamma_dot and I.
  for (int r = 0; r < 5; ++r) {
    auto m = map_panel(ratio_titles[r], C.ratio[r]);
    if (!std::isnan(ratio_expected[r])) m.diverging = true, m.centre = ratio_expected[r];
    const std::string file = std::string("map_") + analysis::ratio_names[r] + ".png";
    render_map(dir / file, m, map_style);
    figs.push_back({file, std::string("Map of ") + ratio_titles[r] + "; dashed: I = I_cut."});
  }
  struct Extra { const char* file; const char* title; const std::vector<double>* v; bool log; bool div; const char* caption; };
  const Extra extras[] = {
      {"map_sigma33.png", "σ33 [m g/d²]", &C.sigma33, false, false, "Normal stress on the sheets σ33."},
      {"map_theta.png", "θ [rad]", &C.theta, false, true, "Sheet angle θ from the vertical."},
      {"map_gamma_dot.png", "γ̇ [1/t0]", &C.gamma_dot, true, false, "Strain rate γ̇ (log10)."},
      {"map_inertial_number.png", "I", &C.inertial, true, false, "Inertial number I (log10)."},
  };
  for (const auto& e : extras) {
    auto m = map_panel(e.title, *e.v);
    m.log10 = e.log, m.diverging = e.div, m.centre = 0.0;
    render_map(dir / e.file, m, map_style);
    figs.push_back({e.file, std::string(e.caption) + " Dashed: I = I_cut."});
  }
  // The paper's Fig. 3 as one figure: the ratio maps, sigma33, theta, gamma_dot and I.
  {
    std::vector<std::filesystem::path> tiles;
    for (int r = 0; r < 5; ++r) tiles.push_back(dir / (std::string("map_") + analysis::ratio_names[r] + ".png"));
    for (const auto& e : extras) tiles.push_back(dir / e.file);
    compose_png(dir / "fig3_maps.png", tiles, 3);
    figs.push_back({"fig3_maps.png", "The paper's Fig. 3: maps of σ11/σ33, σ12/σ33, σ13/σ33 (top row), σ22/σ33, "
                                     "μ_eff = σ23/σ33, σ33 (middle), θ, γ̇ and I (bottom; log10), each with the dashed "
                                     "I = I_cut boundary."});
  }
  // Velocity (or omega) with iso-lines: the shear-free sheets.
  {
    MapPanel m;
    m.x = a.x, m.z = a.z, m.x_title = u_title;
    const auto& vel = f.at("velocity");
    const auto& gs = f.at("grain_samples");
    m.values.resize(n);
    for (std::size_t iz = 0; iz < C.nz; ++iz)
      for (std::size_t ix = 0; ix < C.nx; ++ix)
        m.values[iz * C.nx + ix] = gs(iz, ix) > 0 ? (linear ? vel(iz, ix, 1) : f.at("omega")(iz, ix)) : std::nan("");
    m.title = linear ? "v_y [d/t0]" : "ω [rad/t0]";
    m.diverging = linear, m.centre = 0.0;
    m.iso = m.values;
    const double V = linear ? 0.5 * p.driving.velocity : p.driving.omega;
    for (int k = 1; k < 10; ++k) m.iso_levels.push_back(linear ? V * (-1.0 + 0.2 * k) : V * 0.1 * k);
    m.contour = log_i, m.contour_level = std::log10(icut);
    render_map(dir / "map_velocity.png", m, map_style);
    figs.push_back({"map_velocity.png", std::string(linear ? "Velocity along the split" : "Angular velocity") +
                                            "; white iso-lines are the shear-free sheets; dashed: I = I_cut."});
  }
  // Packing fraction.
  {
    MapPanel m;
    m.x = a.x, m.z = a.z, m.x_title = u_title, m.title = "φ";
    m.values = f.at("packing_fraction").values();
    for (std::size_t k = 0; k < n; ++k)
      if (f.at("grain_samples").values()[k] <= 0) m.values[k] = std::nan("");
    render_map(dir / "map_packing_fraction.png", m, map_style);
    figs.push_back({"map_packing_fraction.png", "Packing fraction φ."});
  }
  // Velocity profiles at five heights with their erf fits.
  {
    XYChart c;
    c.x_title = u_title;
    c.y_title = linear ? "v_y [d/t0]" : "ω/Ω";
    const auto& w = a.width;
    const double V = linear ? p.driving.velocity : p.driving.omega;
    const double A = linear ? 0.5 * V : (p.geometry.cylindrical.rotating == "disc" ? -0.5 : 0.5);
    const double B = linear ? 0.0 : 0.5;
    const std::array<std::array<unsigned char, 3>, 5> colours = {{{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {200, 160, 0}}};
    for (int q = 0; q < 5 && !w.z.empty(); ++q) {
      const std::size_t j = (w.z.size() - 1) * static_cast<std::size_t>(q) / 4;
      std::size_t iz = 0;
      while (iz + 1 < a.z.size() && a.z[iz] < w.z[j] - 1e-9) ++iz;
      Series pts, line;
      for (std::size_t ix = 0; ix < C.nx; ++ix) {
        if (f.at("grain_samples")(iz, ix) <= 0) continue;
        pts.x.push_back(a.x[ix]);
        pts.y.push_back(linear ? f.at("velocity")(iz, ix, 1) : f.at("omega")(iz, ix) / V);
      }
      for (int k = 0; k <= 200; ++k) {
        const double u = a.x.front() + (a.x.back() - a.x.front()) * k / 200.0;
        line.x.push_back(u), line.y.push_back(A * std::erf((u - w.centre[j]) / w.width[j]) + B);
      }
      pts.rgb = line.rgb = colours[static_cast<std::size_t>(q)];
      line.line = true, line.size = 2.5f;
      line.label = "z = " + prose::format_setting(w.z[j]) + " d, W = " +
                   (j < w.width_err.size() ? prose::format_with_error(w.width[j], w.width_err[j]) : prose::format_number(w.width[j])) + " d";
      c.series.push_back(pts), c.series.push_back(line);
    }
    render_xy_chart(dir / "velocity_profiles.png", c, style);
    figs.push_back({"velocity_profiles.png", "Flow profiles at five heights with their erf fits."});
  }
  // W(z) on log axes with the fitted exponent alpha_W, and the alpha the stresses predict.
  {
    const auto& w = a.width;
    const auto& we = a.summary.at("width_exponent");
    XYChart c;
    c.log_x = c.log_y = true;
    c.x_title = "z [d]";
    c.y_title = "W [d]";
    c.title = "α_W = " + prose::format_with_error(num(we["alpha_W"]), num(we["alpha_W_err"])) + " (flow), α = " +
              prose::format_with_error(num(we["alpha"]), num(we["alpha_err"])) + " (stresses)";
    Series pts, law;
    const double floor_top = 0.5 * p.geometry.wall_grain_diameter;
    for (std::size_t j = 0; j < w.z.size(); ++j) pts.x.push_back(w.z[j] - floor_top), pts.y.push_back(w.width[j]);
    const double aw = num(we["alpha_W"]);
    const double w0 = num(we["alpha_W_prefactor"]);
    if (!pts.x.empty() && w0 > 0.0) {
      // The fitted law itself: W = W0 z^alpha_W over the fitted range.
      const double z0 = pts.x.front(), z1 = pts.x.back();
      for (int k = 0; k <= 50; ++k) {
        const double z = z0 * std::pow(z1 / z0, k / 50.0);
        law.x.push_back(z), law.y.push_back(w0 * std::pow(z, aw));
      }
    }
    law.line = true, law.rgb = {30, 90, 200}, law.size = 3.0f, law.label = "W ∝ z^α_W";
    pts.label = "erf fits";
    c.series = {pts, law};
    render_xy_chart(dir / "width_vs_height.png", c, style);
    figs.push_back({"width_vs_height.png", "Shear-zone width W(z) on log axes with the fitted exponent α_W, beside the α = 1/(1+κ) predicted by the curvature of μ_eff(θ)."});
  }
  // The zone by height: its fitted centre with its statistical error, and its width as the
  // band centre +- W, in the cross-section (z up), with the walls the check measures to.
  if (!a.width.z.empty()) {
    const auto& w = a.width;
    XYChart c;
    c.x_title = u_title, c.y_title = "z [d]";
    c.title = linear ? "The shear zone by height: centre x_c(z) and centre ± W(z)" : "The shear zone by height: centre r_c(z) and centre ± W(z)";
    Series centre, lo, hi;
    for (std::size_t j = 0; j < w.z.size(); ++j) {
      centre.x.push_back(w.centre[j]), centre.y.push_back(w.z[j]);
      lo.x.push_back(w.centre[j] - w.width[j]), lo.y.push_back(w.z[j]);
      hi.x.push_back(w.centre[j] + w.width[j]), hi.y.push_back(w.z[j]);
      Series bar;  // the centre's statistical error
      bar.x = {w.centre[j] - w.centre_err[j], w.centre[j] + w.centre_err[j]}, bar.y = {w.z[j], w.z[j]};
      bar.line = true, bar.size = 2.0f;
      c.series.push_back(bar);
    }
    centre.label = linear ? "x_c (erf fits, ± stat)" : "r_c (erf fits, ± stat)";
    lo.line = hi.line = true, lo.size = hi.size = 2.5f, lo.rgb = hi.rgb = {30, 90, 200};
    lo.label = "centre ± W";
    c.series.push_back(centre), c.series.push_back(lo), c.series.push_back(hi);
    const double wall = linear ? 0.5 * p.geometry.linear.width_x : p.geometry.cylindrical.outer_radius;
    const double inner = linear ? -wall : (p.geometry.cylindrical.has_inner_wall() ? p.geometry.cylindrical.inner_radius : 0.0);
    const double z_top = w.z.back() + 1.0;
    for (const double u : {inner, wall}) {
      Series edge;
      edge.x = {u, u}, edge.y = {0.0, z_top};
      edge.line = true, edge.size = 2.0f, edge.rgb = {150, 150, 150};
      c.series.push_back(edge);
    }
    c.series.back().label = linear ? "side walls" : (p.geometry.cylindrical.has_inner_wall() ? "inner and outer walls" : "axis and outer wall");
    render_xy_chart(dir / "zone_by_height.png", c, style);
    figs.push_back({"zone_by_height.png", std::string("The shear zone at each fitted height: its centre ") +
                                              (linear ? "x_c" : "r_c") +
                                              " from the erf fit (bars: statistical error) and the band centre ± W, with the walls "
                                              "that shear_zone_developed measures the room to."});
  }
  // The time axis from the blocks: W at mid-height, the zone's size, I_cut at fixed co-linearity.
  if (const auto& t = a.summary.at("time_axis"); !t.at("series").empty()) {
    XYChart w;
    w.x_title = "driven time t [t0]", w.y_title = "W at mid-height [d]";
    w.title = "Shear-zone width at mid-height, per time block";
    Series pts;
    XYChart z;
    z.x_title = "driven time t [t0]", z.y_title = "cells";
    z.title = "Fluidized zone (I > I_cut) and co-linear cells, per time block";
    Series zc, cc;
    XYChart ic;
    ic.log_x = ic.log_y = true;
    ic.x_title = "driven time t [t0]", ic.y_title = "I_cut at fixed co-linearity";
    Series ip, fit;
    for (const auto& b : t.at("series")) {
      if (b.at("W_mid").is_number()) pts.x.push_back(b.at("t")), pts.y.push_back(b.at("W_mid"));
      zc.x.push_back(b.at("t")), zc.y.push_back(b.at("zone_cells"));
      cc.x.push_back(b.at("t")), cc.y.push_back(b.at("colinear_cells"));
      if (b.at("I_cut").is_number() && b.at("t").get<double>() > 0) ip.x.push_back(b.at("t")), ip.y.push_back(b.at("I_cut"));
    }
    pts.label = "erf fit of each block";
    w.series = {pts};
    zc.line = cc.line = true, zc.size = cc.size = 3.0f;
    zc.rgb = {30, 90, 200}, cc.rgb = {200, 80, 30};
    zc.label = "I > I_cut", cc.label = "co-linear within the tolerance";
    z.series = {zc, cc};
    render_xy_chart(dir / "time_width.png", w, style);
    figs.push_back({"time_width.png", "W at mid-height against driven time, one erf fit per time block: the flow is steady "
                                      "where the points scatter about a constant."});
    render_xy_chart(dir / "time_zone.png", z, style);
    figs.push_back({"time_zone.png", "The zone's size against driven time: cells with I > I_cut, and cells whose stress is "
                                     "co-linear with the strain rate within the check's tolerance (per block)."});
    if (ip.x.size() >= 2) {
      const auto& e = t.at("I_cut_exponent");
      ic.title = "I_cut ∝ t^β: β = " + prose::format_with_error(num(e.at("beta")), num(e.at("beta_err"))) + " (paper's guess −1)";
      ip.label = "per block";
      ic.series = {ip};
      render_xy_chart(dir / "time_I_cut.png", ic, style);
      figs.push_back({"time_I_cut.png", "The I_cut that keeps the co-linearity accuracy of each block's zone fixed, against "
                                        "driven time, on log axes (the paper's outlook: the zone spreads, I_cut ~ 1/t)."});
    }
  }
  // ParaView: every field and analysis map.
  {
    ExtraMaps maps = {{"theta", C.theta}, {"gamma_dot", C.gamma_dot}, {"pressure", C.pressure},
                      {"inertial_number", C.inertial}, {"sigma33", C.sigma33}, {"colinearity", C.colinearity},
                      {"zone", C.zone}, {"fitted", C.fitted}, {"valid", C.valid}};
    for (int r = 0; r < 5; ++r) maps[std::string("ratio_") + analysis::ratio_names[r]] = C.ratio[r];
    write_cross_section_vti(dir / "cross_section.vti", f, maps);
  }
  // The grains at the last sample, in 3-D and for ParaView.
  if (f.snapshot.size() > 0) {
    const double v = linear ? 0.5 * std::fabs(p.driving.velocity)
                            : std::fabs(p.driving.omega) * p.geometry.cylindrical.split_radius;
    render_snapshot(dir / "snapshot.png", f.snapshot, !linear, v, style);
    write_snapshot_vtp(dir / "snapshot.vtp", f.snapshot);
    figs.push_back({"snapshot.png", std::string("The grains at the end of the averaging window, coloured by ") +
                                        (linear ? "v_y" : "v_φ") + "."});
  }
  // The manifest the report reads: every figure with its caption, the ParaView files,
  // and how they were drawn (VTK version, GL back end).
  // Each file with its hash, so the report can tell a figure of this render from one an
  // interrupted later render left.
  nlohmann::json figures = nlohmann::json::array();
  for (const auto& e : figs)
    figures.push_back({{"file", e.file}, {"caption", e.caption}, {"sha256", sha256_file(dir / e.file)}});
  nlohmann::json data_files = nlohmann::json::array();
  for (const char* d : {"cross_section.vti", "snapshot.vtp"})
    if (std::string(d) == "cross_section.vti" || f.snapshot.size() > 0)
      data_files.push_back({{"file", d}, {"sha256", sha256_file(dir / d)}});
  auto prov = provenance();
  prov["fields_sha256"] = fields_hash;
  prov["analysis_sha256"] = analysis_hash;
  prov["vtk_version"] = vtkVersion::GetVTKVersion();
  prov["gl_backend"] = OffscreenWindow::glx_backend() ? "GLX on Xvfb" : "OSMesa";
  const nlohmann::json manifest = {{"format", "sfsreport-figures"}, {"schema_version", 2},
                                   {"figures", figures}, {"data_files", data_files}, {"provenance", prov}};
  write_text_atomic(dir / "manifest.json", manifest.dump(2) + "\n");
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  log::info("render: " + std::to_string(figs.size()) + " figures in " + std::to_string(el) + " s (" +
            (OffscreenWindow::glx_backend() ? "GLX on Xvfb" : "OSMesa") + ")");
  return figs;
}

}  // namespace

std::vector<FigureEntry> render_stage(const Preset& p, const RunFolder& run, const std::filesystem::path& figures_dir) {
  // The one JSON it reads is analysis.h5's summary and provenance (checked to be objects).
  try {
    return render_figures(p, run, figures_dir);
  } catch (const nlohmann::json::exception& e) {
    throw RuntimeError("render: the summary in " + run.analysis().string() + " is not one this sfsreport reads (" +
                       json_error_text(e) + "); re-run `sfsreport analyze --force " + run.dir().string() + "`");
  }
}

}  // namespace sfs::render
