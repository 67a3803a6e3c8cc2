#include "analysis/analyze.hpp"

#include <H5Cpp.h>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "analysis/grid_field.hpp"
#include "analysis/sfs_basis.hpp"
#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/h5_util.hpp"
#include "core/log.hpp"
#include "core/paper.hpp"
#include "core/provenance.hpp"
#include "core/units.hpp"

namespace sfs::analysis {

using nlohmann::json;

namespace {

json fit_json(const PolyFit& f) {
  return {{"a", f.a}, {"b", f.b}, {"c", f.c}, {"a_err", f.sa}, {"b_err", f.sb}, {"c_err", f.sc},
          {"r2", f.r2}, {"n", f.n}, {"even", f.even}, {"ok", f.ok}};
}

}  // namespace

AnalysisResult analyze_fields(const Fields& f, const Preset& p) {
  AnalysisResult R;
  R.grid = f.grid;
  R.settings = p.to_json()["analysis"];
  R.settings["gradient_scheme"] = "Gaussian smoothing of the flow by `smoothing` [d], then second-order central differences (one-sided at mask edges)";
  const bool linear = f.grid.geometry == GeometryType::linear;
  const std::size_t nz = f.grid.nz(), nx = f.grid.nx();
  const double h = f.grid.spacing;
  const auto& a = p.analysis;
  const auto& gs = f.at("grain_samples");
  const auto& phi = f.at("packing_fraction");
  const auto& vel = f.at("velocity");
  const auto& sc = f.at("stress_contact");
  const auto& sk = f.at("stress_kinetic");
  if (!linear && !f.has("omega")) throw RuntimeError("cylindrical fields lack the omega array");

  // Free surface per column: the highest cell with a packing fraction above 0.3.
  std::vector<double> surface(nx, 0.0);
  for (std::size_t ix = 0; ix < nx; ++ix)
    for (std::size_t iz = 0; iz < nz; ++iz)
      if (phi(iz, ix) > 0.3) surface[ix] = f.grid.z[iz] + 0.5 * h;

  GridField flow(nz, nx);
  for (std::size_t iz = 0; iz < nz; ++iz)
    for (std::size_t ix = 0; ix < nx; ++ix) {
      const bool enough = gs(iz, ix) >= static_cast<double>(a.min_samples) && gs(iz, ix) > 0.0;
      flow.valid[iz * nx + ix] = enough;
      flow(iz, ix) = linear ? vel(iz, ix, 1) : f.at("omega")(iz, ix);
    }
  const GridField smooth_flow = smooth(flow, a.smoothing / h);
  const Gradient grad = gradient(smooth_flow, h, h);

  const double half_width = linear ? 0.5 * p.geometry.linear.width_x : p.geometry.cylindrical.outer_radius;
  const double floor_top = 0.5 * p.geometry.wall_grain_diameter;
  auto& C = R.cells;
  C.nz = nz, C.nx = nx;
  const std::size_t n = nz * nx;
  for (auto* v : {&C.theta, &C.gamma_dot, &C.pressure, &C.inertial, &C.sigma33, &C.colinearity, &C.valid, &C.zone})
    v->assign(n, std::nan(""));
  for (auto& r : C.ratio) r.assign(n, std::nan(""));
  const double rho_s = p.material.density;

  for (std::size_t iz = 0; iz < nz; ++iz)
    for (std::size_t ix = 0; ix < nx; ++ix) {
      const std::size_t k = iz * nx + ix;
      const double u = f.grid.x[ix], z = f.grid.z[iz];
      const double wall_distance = std::min(half_width - std::fabs(u), z - floor_top);
      const bool inside = flow.ok(iz, ix) && grad.du.ok(iz, ix) && wall_distance >= a.wall_margin &&
                          z <= surface[ix] - a.surface_margin;
      C.valid[k] = 0.0, C.zone[k] = 0.0;
      if (!inside) continue;
      const auto b = sfs_basis(grad.du(iz, ix), grad.dz(iz, ix), linear ? 1.0 : u);
      if (!(b.gamma_dot > 0.0)) continue;
      std::array<double, 6> sigma{};
      for (int q = 0; q < 6; ++q) sigma[q] = sc(iz, ix, q) + sk(iz, ix, q);
      const auto s = to_sfs(b, sigma);
      const double P = a.pressure == "trace" ? (sigma[0] + sigma[1] + sigma[2]) / 3.0 : s[2];
      if (!(P > 0.0) || !(s[2] > 0.0)) continue;
      C.valid[k] = 1.0;
      C.theta[k] = b.theta;
      C.gamma_dot[k] = b.gamma_dot;
      C.pressure[k] = P;
      C.sigma33[k] = s[2];
      C.inertial[k] = b.gamma_dot * units::diameter / std::sqrt(P / rho_s);
      C.ratio[0][k] = s[0] / s[2];
      C.ratio[1][k] = s[3] / s[2];
      C.ratio[2][k] = s[4] / s[2];
      C.ratio[3][k] = s[1] / s[2];
      C.ratio[4][k] = s[5] / s[2];
      C.colinearity[k] = colinearity_angle(s);
      C.zone[k] = C.inertial[k] > a.I_cut ? 1.0 : 0.0;
    }

  // Fits of each ratio against theta, inside and outside the zone.
  auto collect = [&](bool in_zone, double icut, int which, std::vector<double>& x, std::vector<double>& y) {
    x.clear(), y.clear();
    for (std::size_t k = 0; k < n; ++k) {
      if (C.valid[k] != 1.0) continue;
      if ((C.inertial[k] > icut) != in_zone) continue;
      x.push_back(C.theta[k]);
      y.push_back(C.ratio[which][k]);
    }
  };
  std::vector<double> x, y;
  for (int r = 0; r < 5; ++r) {
    collect(true, a.I_cut, r, x, y);
    R.inside[r] = fit_quadratic(x, y, false);
    R.inside_even[r] = fit_quadratic(x, y, true);
    collect(false, a.I_cut, r, x, y);
    R.outside[r] = fit_quadratic(x, y, false);
  }
  // The width exponent from mu(theta): the even fit in the linear cell (symmetric about
  // the split), the full quadratic in the cylindrical one.
  R.exponent = width_exponent(linear ? R.inside_even[4] : R.inside[4]);

  // What mu_eff follows: R^2 of a quadratic in theta, log10 gamma_dot, log10 I.
  {
    std::vector<double> th, lg, li, mu;
    for (std::size_t k = 0; k < n; ++k)
      if (C.zone[k] == 1.0) {
        th.push_back(C.theta[k]), lg.push_back(std::log10(C.gamma_dot[k]));
        li.push_back(std::log10(C.inertial[k])), mu.push_back(C.ratio[4][k]);
      }
    R.r2_theta = fit_quadratic(th, mu, false).r2;
    R.r2_gamma_dot = fit_quadratic(lg, mu, false).r2;
    R.r2_inertial = fit_quadratic(li, mu, false).r2;
  }
  {
    double si = 0, so = 0;
    int ni = 0, no = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (C.valid[k] != 1.0) continue;
      const double c2 = C.colinearity[k] * C.colinearity[k];
      if (C.zone[k] == 1.0) si += c2, ++ni; else so += c2, ++no;
    }
    R.colinearity_inside = ni ? std::sqrt(si / ni) : 0.0;
    R.colinearity_outside = no ? std::sqrt(so / no) : 0.0;
  }

  // I_cut sensitivity.
  for (double icut : a.I_cut_scan) {
    collect(true, icut, 4, x, y);
    const auto fit = fit_quadratic(x, y, linear);
    const auto w = width_exponent(fit);
    R.scan.push_back({icut, static_cast<int>(x.size()), w.kappa, w.kappa_err});
  }

  // Flow width at each height: the erf profile of v (or omega / Omega).
  const double V = linear ? p.driving.velocity : p.driving.omega;
  const double A = linear ? 0.5 * V : (p.geometry.cylindrical.rotating == "disc" ? -0.5 : 0.5);
  const double B = linear ? 0.0 : 0.5;
  const double c0 = linear ? 0.0 : p.geometry.cylindrical.split_radius;
  std::vector<double> zf, wf, wef;
  for (std::size_t iz = 0; iz < nz; ++iz) {
    const double z = f.grid.z[iz];
    std::vector<double> us, vs;
    for (std::size_t ix = 0; ix < nx; ++ix) {
      const double u = f.grid.x[ix];
      if (!flow.ok(iz, ix) || half_width - std::fabs(u) < a.wall_margin || z > surface[ix] - a.surface_margin ||
          z - floor_top < a.wall_margin)
        continue;
      us.push_back(u);
      vs.push_back(linear ? flow(iz, ix) : flow(iz, ix) / V);
    }
    if (V == 0.0 || us.size() < 6) continue;
    const auto e = fit_erf(us, vs, A, B, c0, 3.0);
    if (!e.ok || e.width < 0.5 * h || e.width_err > e.width) continue;
    R.width.z.push_back(z), R.width.width.push_back(e.width), R.width.width_err.push_back(e.width_err);
    R.width.centre.push_back(e.centre), R.width.centre_err.push_back(e.centre_err);
    zf.push_back(z - floor_top), wf.push_back(e.width), wef.push_back(std::max(e.width_err, 1e-3));
  }
  R.width.law = fit_power_law(zf, wf, wef);

  // Summary checks, never hidden. A ratio's deviation is the rms over the zone's cells of
  // |quadratic fit(theta_i) - target|: noise averages out, while a systematic departure
  // (odd in theta too, which a plain zone mean would cancel) shows.
  auto fit_deviation = [&](const PolyFit& q, double target) {
    if (!q.ok) return 1e9;
    double s2 = 0;
    int m = 0;
    for (std::size_t k = 0; k < n; ++k)
      if (C.zone[k] == 1.0) {
        const double th = C.theta[k], d = q.a + q.b * th + q.c * th * th - target;
        s2 += d * d, ++m;
      }
    return m ? std::sqrt(s2 / m) : 1e9;
  };
  const auto& t = a.tolerances;
  const double m12 = fit_deviation(R.inside[1], 0.0), m13 = fit_deviation(R.inside[2], 0.0);
  const double m22 = fit_deviation(R.inside[3], 1.0);
  const std::string rule = "rms over the zone of |quadratic fit(theta) - target| < tolerance";
  R.checks.push_back({"sigma12_over_sigma33_zero", m12, t.zero_ratio, m12 < t.zero_ratio, rule});
  R.checks.push_back({"sigma13_over_sigma33_zero", m13, t.zero_ratio, m13 < t.zero_ratio, rule});
  R.checks.push_back({"sigma22_over_sigma33_one", m22, t.unit_ratio, m22 < t.unit_ratio, rule});
  if (linear) {
    const auto& q = R.inside[4];
    const double vertex = q.ok && q.c != 0.0 ? -q.b / (2.0 * q.c) : 1e9;
    const bool max_near_zero = q.ok && q.c < 0.0 && std::fabs(vertex) < 0.2;
    R.checks.push_back({"mu_eff_maximal_near_theta_0", vertex, 0.2, max_near_zero,
                        "quadratic fit has a maximum (c < 0) at |theta*| < tolerance [rad]"});
    const double aw = R.width.law.exponent, aw_err = R.width.law.exponent_err;
    const double combined = std::hypot(R.exponent.alpha_err, aw_err);
    const double dev = combined > 0 ? std::fabs(R.exponent.alpha - aw) / combined : 1e9;
    R.checks.push_back({"alpha_matches_alpha_W", dev, t.alpha_sigmas,
                        R.width.law.ok && R.inside_even[4].ok && dev < t.alpha_sigmas,
                        "|alpha - alpha_W| / combined error < tolerance"});
  }
  return R;
}

json AnalysisResult::summary() const {
  json fits = json::object();
  for (int r = 0; r < 5; ++r)
    fits[ratio_names[r]] = {{"inside", fit_json(inside[r])}, {"inside_even", fit_json(inside_even[r])},
                            {"outside", fit_json(outside[r])}};
  int valid = 0, zone = 0;
  for (std::size_t k = 0; k < cells.valid.size(); ++k) valid += cells.valid[k] == 1.0, zone += cells.zone[k] == 1.0;
  json scan_rows = json::array();
  for (const auto& s : scan) scan_rows.push_back({{"I_cut", s.I_cut}, {"cells", s.cells}, {"kappa", s.kappa}, {"kappa_err", s.kappa_err}});
  json check_rows = json::array();
  for (const auto& c : checks)
    check_rows.push_back({{"name", c.name}, {"value", c.value}, {"tolerance", c.tolerance}, {"pass", c.pass}, {"rule", c.rule}});
  const auto& e = exponent;
  return {{"geometry", to_string(grid.geometry)},
          {"settings", settings},
          {"cells", {{"valid", valid}, {"zone", zone}}},
          {"fits", fits},
          {"width_exponent",
           {{"kappa", e.kappa}, {"kappa_err", e.kappa_err}, {"two_c", 2.0 * (grid.geometry == GeometryType::linear ? inside_even[4].c : inside[4].c)},
            {"alpha", e.alpha}, {"alpha_err", e.alpha_err},
            {"alpha_literal", e.alpha_literal}, {"alpha_literal_err", e.alpha_literal_err},
            {"alpha_W", width.law.exponent}, {"alpha_W_err", width.law.exponent_err},
            {"alpha_W_prefactor", width.law.prefactor},
            {"alpha_W_fit_range", {width.law.z_min, width.law.z_max}}, {"alpha_W_points", width.law.n},
            {"paper", {{"d2mu_dtheta2", paper::d2mu_dtheta2}, {"d2mu_dtheta2_err", paper::d2mu_dtheta2_err},
                       {"alpha", paper::alpha}, {"alpha_err", paper::alpha_err}}}}},
          {"mu_eff_explained_by", {{"theta", r2_theta}, {"gamma_dot", r2_gamma_dot}, {"inertial_number", r2_inertial}}},
          {"colinearity_rms_rad", {{"inside", colinearity_inside}, {"outside", colinearity_outside}}},
          {"I_cut_scan", scan_rows},
          {"checks", check_rows}};
}

void write_analysis(const std::filesystem::path& path, const AnalysisResult& r, const json& provenance) {
  H5::Exception::dontPrint();
  AtomicFile out(path);
  try {
    H5::H5File file(out.temp_path().string(), H5F_ACC_TRUNC);
    h5::put_string(file, "format", "sfsreport-analysis");
    h5::put_int(file, "schema_version", 1);
    h5::put_string(file, "summary", r.summary().dump());
    h5::put_string(file, "provenance", provenance.dump());
    auto grid = file.createGroup("grid");
    h5::write_array(grid, "x", r.grid.x, {r.grid.x.size()}, units::length);
    h5::write_array(grid, "z", r.grid.z, {r.grid.z.size()}, units::length);
    auto cells = file.createGroup("cells");
    const std::vector<hsize_t> dims = {r.cells.nz, r.cells.nx};
    h5::write_array(cells, "theta", r.cells.theta, dims, "rad");
    h5::write_array(cells, "gamma_dot", r.cells.gamma_dot, dims, "1/t0");
    h5::write_array(cells, "pressure", r.cells.pressure, dims, units::stress);
    h5::write_array(cells, "inertial_number", r.cells.inertial, dims, units::dimensionless);
    h5::write_array(cells, "sigma33", r.cells.sigma33, dims, units::stress);
    h5::write_array(cells, "colinearity", r.cells.colinearity, dims, "rad");
    h5::write_array(cells, "valid", r.cells.valid, dims, units::dimensionless);
    h5::write_array(cells, "zone", r.cells.zone, dims, units::dimensionless);
    for (int q = 0; q < 5; ++q)
      h5::write_array(cells, std::string("ratio_") + ratio_names[q], r.cells.ratio[q], dims, units::dimensionless);
    auto width = file.createGroup("width");
    const std::vector<hsize_t> wd = {r.width.z.size()};
    h5::write_array(width, "z", r.width.z, wd, units::length);
    h5::write_array(width, "W", r.width.width, wd, units::length);
    h5::write_array(width, "W_err", r.width.width_err, wd, units::length);
    h5::write_array(width, "centre", r.width.centre, wd, units::length);
    h5::write_array(width, "centre_err", r.width.centre_err, wd, units::length);
    file.close();
  } catch (const H5::Exception& e) {
    throw RuntimeError("cannot write analysis file '" + path.string() + "': " + e.getDetailMsg());
  }
  out.commit();
}

void analyze_stage(const Preset& p, const RunFolder& run) {
  const Fields f = read_fields(run.fields());
  const auto r = analyze_fields(f, p);
  auto prov = provenance();
  prov["preset"] = p.name;
  prov["seed"] = p.seed;
  prov["fields_provenance"] = f.provenance;
  const json doc = {{"preset", p.to_json()}, {"provenance", prov}, {"summary", r.summary()}};
  write_text_atomic(run.dir() / "analysis.json", doc.dump(2) + "\n");
  write_analysis(run.analysis(), r, prov);
  const auto s = r.summary();
  log::info("analysis: " + std::to_string(s["cells"]["zone"].get<int>()) + " zone cells of " +
            std::to_string(s["cells"]["valid"].get<int>()) + "; kappa " +
            std::to_string(r.exponent.kappa) + ", alpha " + std::to_string(r.exponent.alpha) + ", alpha_W " +
            std::to_string(r.width.law.exponent));
  for (const auto& c : r.checks)
    log::info("  check " + c.name + ": " + std::to_string(c.value) + " (tolerance " + std::to_string(c.tolerance) +
              ") " + (c.pass ? "pass" : "FAIL"));
}

}  // namespace sfs::analysis

namespace sfs::analysis {

namespace {
std::vector<double> read_doubles(const H5::Group& g, const std::string& name) {
  auto ds = g.openDataSet(name);
  const auto n = static_cast<std::size_t>(ds.getSpace().getSimpleExtentNpoints());
  std::vector<double> v(n);
  ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
  return v;
}
}  // namespace

AnalysisFile read_analysis(const std::filesystem::path& path) {
  H5::Exception::dontPrint();
  const std::string name = path.string();
  if (!std::filesystem::exists(path)) throw RuntimeError("analysis file '" + name + "' does not exist");
  if (H5Fis_hdf5(name.c_str()) <= 0) throw RuntimeError("analysis file '" + name + "' is not an HDF5 file");
  AnalysisFile a;
  try {
    H5::H5File file(name, H5F_ACC_RDONLY);
    if (!file.attrExists("format") || h5::get_string(file, "format") != "sfsreport-analysis")
      throw RuntimeError("analysis file '" + name + "' is not an sfsreport analysis file");
    if (h5::get_int(file, "schema_version") != 1)
      throw RuntimeError("analysis file '" + name + "' has another schema version than 1");
    a.summary = json::parse(h5::get_string(file, "summary"));
    a.provenance = json::parse(h5::get_string(file, "provenance"));
    auto grid = file.openGroup("grid");
    a.x = read_doubles(grid, "x"), a.z = read_doubles(grid, "z");
    auto cells = file.openGroup("cells");
    auto& c = a.cells;
    c.nz = a.z.size(), c.nx = a.x.size();
    c.theta = read_doubles(cells, "theta");
    c.gamma_dot = read_doubles(cells, "gamma_dot");
    c.pressure = read_doubles(cells, "pressure");
    c.inertial = read_doubles(cells, "inertial_number");
    c.sigma33 = read_doubles(cells, "sigma33");
    c.colinearity = read_doubles(cells, "colinearity");
    c.valid = read_doubles(cells, "valid");
    c.zone = read_doubles(cells, "zone");
    for (int q = 0; q < 5; ++q) c.ratio[q] = read_doubles(cells, std::string("ratio_") + ratio_names[q]);
    auto width = file.openGroup("width");
    a.width.z = read_doubles(width, "z");
    a.width.width = read_doubles(width, "W");
    a.width.width_err = read_doubles(width, "W_err");
    a.width.centre = read_doubles(width, "centre");
    a.width.centre_err = read_doubles(width, "centre_err");
  } catch (const H5::Exception& e) {
    throw RuntimeError("analysis file '" + name + "' cannot be read: " + e.getDetailMsg());
  } catch (const json::exception& e) {
    throw RuntimeError("analysis file '" + name + "' has a corrupt summary: " + e.what());
  }
  return a;
}

}  // namespace sfs::analysis
