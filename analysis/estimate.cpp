#include "analysis/estimate.hpp"

#include <algorithm>
#include <cmath>

#include "analysis/grid_field.hpp"
#include "analysis/sfs_basis.hpp"
#include "core/errors.hpp"
#include "core/units.hpp"

namespace sfs::analysis {

using nlohmann::json;

const char* headline_fit(GeometryType g) { return g == GeometryType::linear ? "inside_even" : "inside"; }

double height_origin(const Preset& p) {
  const double floor_top = 0.5 * p.geometry.wall_grain_diameter;  // floor grains' centres lie at z = 0
  return p.analysis.height_origin == "floor_centres" ? 0.0 : floor_top;
}

const PolyFit& Estimate::headline(int r) const {
  return grid.geometry == GeometryType::linear ? inside_even[r] : inside[r];
}

namespace {

/// Packing fraction above which a cell counts as filled when finding the free surface.
constexpr double surface_packing = 0.3;
/// 2 erfinv(0.8): an erf rises from 10 % to 90 % of its step over this many widths W.
constexpr double erf_span_10_90 = 1.8124618;

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json fit_values(const PolyFit& f) {
  if (!f.ok) return {{"a", nullptr}, {"b", nullptr}, {"c", nullptr}, {"r2", nullptr}, {"n", f.n}, {"even", f.even}, {"ok", false}};
  return {{"a", f.a}, {"b", f.b}, {"c", f.c}, {"a_fit_err", f.sa}, {"b_fit_err", f.sb}, {"c_fit_err", f.sc},
          {"r2", f.r2}, {"scatter", f.scatter}, {"n", f.n}, {"even", f.even}, {"ok", true}};
}

/// R^2 of a quadratic in x explaining y (0 when it cannot be fitted).
double r2_of(const std::vector<double>& x, const std::vector<double>& y) {
  const auto f = fit_quadratic(x, y, false);
  return f.ok ? f.r2 : std::nan("");
}

double rms(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

/// Where the cross-section is: the geometry's numbers every pass needs.
struct Section {
  bool linear = true;
  double h = 0.9;           ///< bin size
  double wall_room = 0.0;   ///< |u| (linear) or r (cylinder) of the side wall
  double inner_wall = -1e300;  ///< r of the cylinder's inner wall (none: far inside the axis)
  double origin = 0.0;      ///< height origin z0
  std::vector<double> surface;  ///< free-surface height per column
  ProfileModel profile;

  [[nodiscard]] double wall_distance(double u, double z) const {
    return std::min({wall_room - (linear ? std::fabs(u) : u), u - inner_wall, z - origin});
  }
};

Section section_of(const Fields& f, const Preset& p) {
  Section s;
  s.linear = f.grid.geometry == GeometryType::linear;
  s.h = f.grid.spacing;
  s.wall_room = s.linear ? 0.5 * p.geometry.linear.width_x : p.geometry.cylindrical.outer_radius;
  if (!s.linear && p.geometry.cylindrical.has_inner_wall()) s.inner_wall = p.geometry.cylindrical.inner_radius;
  s.origin = height_origin(p);
  const auto& phi = f.at("packing_fraction");
  s.surface.assign(f.grid.nx(), 0.0);
  for (std::size_t ix = 0; ix < f.grid.nx(); ++ix)
    for (std::size_t iz = 0; iz < f.grid.nz(); ++iz)
      if (phi(iz, ix) > surface_packing) s.surface[ix] = f.grid.z[iz] + 0.5 * s.h;
  if (s.linear) {
    s.profile = {0.5 * p.driving.velocity, 0.0, 0.0, 1.0};
  } else {
    const bool disc = p.geometry.cylindrical.rotating == "disc";
    s.profile = {disc ? -0.5 : 0.5, 0.5, p.geometry.cylindrical.split_radius, p.driving.omega};
  }
  return s;
}

}  // namespace

Estimate estimate(const Fields& f, const Preset& p, const PassInputs& in) {
  Estimate E;
  E.grid = f.grid;
  const auto& a = p.analysis;
  const Section S = section_of(f, p);
  const bool linear = S.linear;
  const std::size_t nz = f.grid.nz(), nx = f.grid.nx(), n = nz * nx;
  const auto& gs = f.at("grain_samples");
  const auto& vel = f.at("velocity");
  const auto& sc = f.at("stress_contact");
  const auto& sk = f.at("stress_kinetic");
  if (!linear && !f.has("omega")) throw RuntimeError("cylindrical fields lack the omega array");
  const CellArray* omega = linear ? nullptr : &f.at("omega");

  GridField flow(nz, nx);
  for (std::size_t iz = 0; iz < nz; ++iz)
    for (std::size_t ix = 0; ix < nx; ++ix) {
      flow.valid[iz * nx + ix] = gs(iz, ix) >= static_cast<double>(a.min_samples) && gs(iz, ix) > 0.0;
      flow(iz, ix) = linear ? vel(iz, ix, 1) : (*omega)(iz, ix);
    }
  const Gradient grad = gradient(smooth(flow, a.smoothing / S.h), S.h, S.h);

  // The sheets: erf fits per height over the cells clear of walls, floor and surface.
  ProfileRows rows;
  for (std::size_t iz = 0; iz < nz; ++iz) {
    const double z = f.grid.z[iz];
    std::vector<double> us, vs;
    for (std::size_t ix = 0; ix < nx; ++ix) {
      const double u = f.grid.x[ix];
      if (flow.ok(iz, ix) && S.wall_distance(u, z) >= a.wall_margin && z <= S.surface[ix] - a.surface_margin)
        us.push_back(u), vs.push_back(flow(iz, ix));
    }
    rows.z.push_back(z), rows.u.push_back(us), rows.v.push_back(vs);
  }
  const double drive = linear ? p.driving.velocity : p.driving.omega;
  if (drive != 0.0)
    E.sheets = fit_sheets(rows, S.profile, S.origin, 0.5 * S.h, {a.sheet_width == "free", static_cast<int>(a.sheet_centre_max_degree)});
  E.theta_source = E.sheets.ok ? "sheets" : "gradient";
  const double gradient_sign = S.profile.A * (S.profile.scale < 0 ? -1.0 : 1.0) < 0.0 ? -1.0 : 1.0;

  auto& C = E.cells;
  C.nz = nz, C.nx = nx;
  for (auto* v : {&C.theta, &C.gamma_dot, &C.pressure, &C.inertial, &C.sigma33, &C.colinearity})
    v->assign(n, std::nan(""));
  for (auto& r : C.ratio) r.assign(n, std::nan(""));
  C.valid.assign(n, 0.0), C.zone.assign(n, 0.0), C.fitted.assign(n, 0.0);
  const double rho_s = p.material.density;
  for (std::size_t iz = 0; iz < nz; ++iz)
    for (std::size_t ix = 0; ix < nx; ++ix) {
      const std::size_t k = iz * nx + ix;
      const double u = f.grid.x[ix], z = f.grid.z[iz];
      if (!flow.ok(iz, ix) || !grad.du.ok(iz, ix) || S.wall_distance(u, z) < a.wall_margin ||
          z > S.surface[ix] - a.surface_margin || (!in.excluded.empty() && in.excluded[k]))
        continue;
      const double scale = linear ? 1.0 : u;
      const double gdot = scale * std::hypot(grad.du(iz, ix), grad.dz(iz, ix));
      SfsBasis b;
      if (E.sheets.ok) {
        const double th = E.sheets.theta(u, z);
        if (!std::isfinite(th)) continue;
        b = sfs_basis_at(th, gradient_sign, gdot);
      } else {
        b = sfs_basis(grad.du(iz, ix), grad.dz(iz, ix), scale);
      }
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
      const bool undetermined = !in.undetermined.empty() && in.undetermined[k] != 0;
      C.fitted[k] = C.zone[k] == 1.0 && !undetermined ? 1.0 : 0.0;
    }

  // Fits of each ratio against theta, in the zone (weighted) and outside it.
  const auto collect = [&](auto&& take, int r, std::vector<double>& x, std::vector<double>& y, std::vector<double>& w) {
    x.clear(), y.clear(), w.clear();
    const auto& wr = in.errors[static_cast<std::size_t>(r)];
    for (std::size_t k = 0; k < n; ++k) {
      if (!take(k)) continue;
      x.push_back(C.theta[k]), y.push_back(C.ratio[r][k]);
      if (!wr.empty()) w.push_back(wr[k]);
    }
  };
  const auto fitted = [&](std::size_t k) { return C.fitted[k] == 1.0; };
  const auto outside = [&](std::size_t k) { return C.valid[k] == 1.0 && C.zone[k] != 1.0; };
  std::vector<double> x, y, w;
  for (int r = 0; r < 5; ++r) {
    collect(fitted, r, x, y, w);
    E.inside[r] = fit_quadratic(x, y, false, w);
    E.inside_even[r] = fit_quadratic(x, y, true, w);
    collect(outside, r, x, y, w);
    E.outside[r] = fit_quadratic(x, y, false);
  }
  const PolyFit& mu = E.headline(mu_eff_ratio);
  E.exponent = width_exponent(mu);
  // The headline fit with a drift of mu_eff with height at fixed theta beside it: the data
  // say whether the zone's mu_eff depends on height as well as on theta, and kappa at fixed
  // height is what remains of the curvature (fits.hpp).
  {
    std::vector<double> th, zs, mu_k, err;
    const auto& wr = in.errors[static_cast<std::size_t>(mu_eff_ratio)];
    for (std::size_t k = 0; k < n; ++k) {
      if (!fitted(k)) continue;
      th.push_back(C.theta[k]), zs.push_back(f.grid.z[k / nx]), mu_k.push_back(C.ratio[mu_eff_ratio][k]);
      if (!wr.empty()) err.push_back(wr[k]);
    }
    E.mu_height = fit_quadratic_with_height(th, zs, mu_k, linear, err, in.height_reference);
  }

  // The I_cut scan: kappa from the cells with I above each value.
  for (double icut : a.I_cut_scan) {
    collect([&](std::size_t k) { return C.valid[k] == 1.0 && C.inertial[k] > icut && (in.undetermined.empty() || !in.undetermined[k]); },
            mu_eff_ratio, x, y, w);
    const auto q = fit_quadratic(x, y, linear, w);
    E.scan.push_back({icut, static_cast<int>(x.size()), q.ok ? width_exponent(q).kappa : std::nan("")});
  }

  // Interior of the zone: fitted cells clear of walls, floor and surface by interior_margin.
  std::vector<char> interior(n, 0);
  for (std::size_t iz = 0; iz < nz; ++iz)
    for (std::size_t ix = 0; ix < nx; ++ix) {
      const std::size_t k = iz * nx + ix;
      const double u = f.grid.x[ix], z = f.grid.z[iz];
      interior[k] = C.fitted[k] == 1.0 && S.wall_distance(u, z) >= a.interior_margin &&
                    S.surface[ix] - z >= a.interior_margin;
    }

  // What mu_eff follows, and the noise of the ratios about their SFS values and fits.
  const auto explained = [&](const std::vector<char>* only) {
    std::vector<double> th, lg, li, m;
    for (std::size_t k = 0; k < n; ++k)
      if (C.fitted[k] == 1.0 && (!only || (*only)[k])) {
        th.push_back(C.theta[k]), lg.push_back(std::log10(C.gamma_dot[k]));
        li.push_back(std::log10(C.inertial[k])), m.push_back(C.ratio[mu_eff_ratio][k]);
      }
    return json{{"theta", number(r2_of(th, m))}, {"gamma_dot", number(r2_of(lg, m))},
                {"inertial_number", number(r2_of(li, m))}, {"cells", th.size()}};
  };
  const auto noise = [&](const std::vector<char>* only) {
    std::vector<double> d12, d13, d22, d23;
    for (std::size_t k = 0; k < n; ++k)
      if (C.fitted[k] == 1.0 && (!only || (*only)[k])) {
        const double th = C.theta[k];
        d12.push_back(C.ratio[1][k]), d13.push_back(C.ratio[2][k]);
        if (E.headline(3).ok) d22.push_back(C.ratio[3][k] - E.headline(3).at(th));
        if (mu.ok) d23.push_back(C.ratio[mu_eff_ratio][k] - mu.at(th));
      }
    return json{{"s12", number(rms(d12))}, {"s13", number(rms(d13))}, {"s22", number(rms(d22))},
                {"s23", number(rms(d23))}, {"cells", d12.size()}};
  };

  // Check statistics: rms over the zone of |quadratic fit(theta) - target|. Noise averages
  // out, while a systematic departure (odd in theta too, which a plain mean would cancel)
  // shows.
  // The co-linearity the fits imply: the principal axes of [[s22, s23], [s23, 1]] (the
  // fitted ratios) against 45 degrees, rms over the zone.
  const auto fit_colinearity = [&]() {
    const PolyFit &f22 = E.headline(3), &f23 = mu;
    if (!f22.ok || !f23.ok) return std::nan("");
    std::vector<double> d;
    for (std::size_t k = 0; k < n; ++k)
      if (C.fitted[k] == 1.0) {
        const double th = C.theta[k];
        d.push_back(colinearity_angle({0.0, f22.at(th), 1.0, 0.0, 0.0, f23.at(th)}));
      }
    return rms(d);
  };
  const auto deviation = [&](const PolyFit& q, double target) {
    if (!q.ok) return std::nan("");
    std::vector<double> d;
    for (std::size_t k = 0; k < n; ++k)
      if (C.fitted[k] == 1.0) d.push_back(q.at(C.theta[k]) - target);
    return rms(d);
  };

  // mu_eff and P'/P: their values at theta = 0, their relative variation over the zone's theta
  // range (the middle 90 % of its cells, so that a few extreme cells do not set it), and where
  // mu_eff's full quadratic has its extremum.
  double lo = INFINITY, hi = -INFINITY;
  {
    std::vector<double> th;
    for (std::size_t k = 0; k < n; ++k)
      if (C.fitted[k] == 1.0) th.push_back(C.theta[k]);
    if (th.size() >= 2) {
      std::sort(th.begin(), th.end());
      const auto at = [&](double q) { return th[static_cast<std::size_t>(std::lround(q * static_cast<double>(th.size() - 1)))]; };
      lo = at(0.05), hi = at(0.95);
    }
  }
  // (max - min) / max of a ratio's headline fit over [lo, hi] (its extremum included where it
  // lies inside): how much the ratio varies over the zone.
  const auto variation_of = [&](const PolyFit& q) {
    if (!q.ok || !(hi > lo)) return std::nan("");
    double qmin = std::min(q.at(lo), q.at(hi)), qmax = std::max(q.at(lo), q.at(hi));
    const double t_star = q.c != 0.0 ? -q.b / (2 * q.c) : NAN;
    if (t_star > lo && t_star < hi) qmin = std::min(qmin, q.at(t_star)), qmax = std::max(qmax, q.at(t_star));
    return qmax > 0.0 ? (qmax - qmin) / qmax : std::nan("");
  };
  const double variation = variation_of(mu);
  const PolyFit& p_ratio = E.headline(0);  // sigma11/sigma33 = P'/P
  const PolyFit& full_mu = E.inside[mu_eff_ratio];
  const double vertex = full_mu.ok && full_mu.c != 0.0 ? -full_mu.b / (2.0 * full_mu.c) : std::nan("");

  // The shear zone at mid-height: the fitted height nearest the middle of the fitted range.
  json zone_mid = {{"z_mid", nullptr}, {"width_mid", nullptr}, {"centre_mid", nullptr}, {"span_10_90", nullptr}};
  json width_rows = json::array();
  {
    double zlo = INFINITY, zhi = -INFINITY;
    for (const auto& hf : E.sheets.heights)
      if (hf.used) zlo = std::min(zlo, hf.z), zhi = std::max(zhi, hf.z);
    const HeightFit* best = nullptr;
    for (const auto& hf : E.sheets.heights) {
      if (hf.used && (!best || std::fabs(hf.z - 0.5 * (zlo + zhi)) < std::fabs(best->z - 0.5 * (zlo + zhi)))) best = &hf;
      width_rows.push_back(hf.used ? json{{"z", hf.z}, {"W", hf.fit.width}, {"W_fit_err", hf.fit.width_err},
                                          {"centre", hf.fit.centre}, {"centre_fit_err", hf.fit.centre_err}}
                                   : json{{"z", hf.z}, {"W", nullptr}, {"centre", nullptr}});
    }
    if (best)
      zone_mid = {{"z_mid", best->z}, {"width_mid", best->fit.width}, {"width_mid_fit_err", best->fit.width_err},
                  {"centre_mid", best->fit.centre}, {"span_10_90", erf_span_10_90 * best->fit.width}};
  }

  // Means over the fitted cells: P'/P = sigma11/sigma33 against the mu(I) picture's 1,
  // mu_eff, and the median inertial number (a sweep's rate axis); and how much better theta
  // explains mu_eff than log I does over the interior (its error keeps their correlation).
  const auto zone_means = [&]() {
    double s11 = 0, s23 = 0;
    std::vector<double> inertial;
    for (std::size_t k = 0; k < n; ++k)
      if (C.fitted[k] == 1.0) s11 += C.ratio[0][k], s23 += C.ratio[mu_eff_ratio][k], inertial.push_back(C.inertial[k]);
    const auto m = static_cast<double>(inertial.size());
    double med = std::nan("");
    if (!inertial.empty()) {
      std::nth_element(inertial.begin(), inertial.begin() + static_cast<std::ptrdiff_t>(inertial.size() / 2), inertial.end());
      med = inertial[inertial.size() / 2];
    }
    return json{{"s11", m > 0 ? number(s11 / m) : json(nullptr)}, {"s23", m > 0 ? number(s23 / m) : json(nullptr)},
                {"inertial_number_median", number(med)}};
  };
  int valid = 0, zone = 0, nfit = 0;
  for (std::size_t k = 0; k < n; ++k) valid += C.valid[k] == 1.0, zone += C.zone[k] == 1.0, nfit += C.fitted[k] == 1.0;
  json fits = json::object();
  for (int r = 0; r < 5; ++r)
    fits[ratio_names[r]] = {{"inside", fit_values(E.inside[r])}, {"inside_even", fit_values(E.inside_even[r])},
                            {"outside", fit_values(E.outside[r])}};
  json scan = json::array();
  for (const auto& s : E.scan) scan.push_back({{"I_cut", s.I_cut}, {"cells", s.cells}, {"kappa", number(s.kappa)}});
  double ci = 0, co = 0;
  int ni = 0, no = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (C.valid[k] != 1.0) continue;
    const double c2 = C.colinearity[k] * C.colinearity[k];
    if (C.fitted[k] == 1.0) ci += c2, ++ni; else co += c2, ++no;
  }
  const auto& law = E.sheets.width;
  const auto& e = E.exponent;
  const WidthExponent fixed_height = width_exponent(E.mu_height.quadratic);
  const bool have_mu = mu.ok;
  const bool have_w = law.ok;
  E.values = {
      {"cells", {{"valid", valid}, {"zone", zone}, {"fitted", nfit}, {"undetermined", zone - nfit}}},
      {"fits", fits},
      {"width_exponent",
       {{"kappa", have_mu ? number(e.kappa) : json(nullptr)}, {"kappa_fit_err", number(e.kappa_err)},
        {"two_c", have_mu ? number(2.0 * mu.c) : json(nullptr)},
        {"alpha", have_mu ? number(e.alpha) : json(nullptr)}, {"alpha_fit_err", number(e.alpha_err)},
        {"alpha_literal", have_mu ? number(e.alpha_literal) : json(nullptr)},
        {"alpha_W", have_w ? number(law.exponent) : json(nullptr)}, {"alpha_W_fit_err", number(law.exponent_err)},
        {"alpha_W_prefactor", have_w ? number(law.prefactor) : json(nullptr)},
        {"alpha_minus_alpha_W", have_mu && have_w ? number(e.alpha - law.exponent) : json(nullptr)},
        {"kappa_fixed_height", E.mu_height.quadratic.ok ? number(fixed_height.kappa) : json(nullptr)},
        {"kappa_fixed_height_fit_err", number(fixed_height.kappa_err)},
        {"alpha_fixed_height", E.mu_height.quadratic.ok ? number(fixed_height.alpha) : json(nullptr)},
        {"alpha_fixed_height_fit_err", number(fixed_height.alpha_err)},
        {"alpha_fixed_height_minus_alpha_W",
         E.mu_height.quadratic.ok && have_w ? number(fixed_height.alpha - law.exponent) : json(nullptr)}}},
      {"mu_eff", {{"at_theta_0", have_mu ? number(mu.a) : json(nullptr)}, {"variation", number(variation)},
                  {"vertex_theta", number(vertex)},
                  {"height_slope", E.mu_height.quadratic.ok ? number(E.mu_height.g) : json(nullptr)},
                  {"height_slope_fit_err", number(E.mu_height.sg)},
                  {"z_ref", E.mu_height.quadratic.ok ? number(E.mu_height.z_ref) : json(nullptr)}}},
      {"p_prime_over_p", {{"at_theta_0", p_ratio.ok ? number(p_ratio.a) : json(nullptr)},
                          {"variation", number(variation_of(p_ratio))}}},
      {"shear_zone", zone_mid},
      {"width_profile", width_rows},
      {"mu_eff_explained_by", [&] {
         json ex = {{"zone", explained(nullptr)}, {"interior", explained(&interior)}};
         const auto& inner = ex.at("interior");
         ex["interior_theta_minus_inertial"] = inner.at("theta").is_number() && inner.at("inertial_number").is_number()
                                                   ? json(inner.at("theta").get<double>() - inner.at("inertial_number").get<double>())
                                                   : json(nullptr);
         return ex;
       }()},
      {"noise", {{"zone", noise(nullptr)}, {"interior", noise(&interior)}}},
      {"deviations", {{"s12", number(deviation(E.inside[1], ratio_sfs_value[1]))},
                      {"s13", number(deviation(E.inside[2], ratio_sfs_value[2]))},
                      {"s22", number(deviation(E.inside[3], ratio_sfs_value[3]))}, {"colinearity", number(fit_colinearity())}}},
      {"zone_mean", zone_means()},
      {"colinearity_rms_rad", {{"inside", ni ? json(std::sqrt(ci / ni)) : json(nullptr)},
                               {"outside", no ? json(std::sqrt(co / no)) : json(nullptr)}}},
      {"I_cut_scan", scan}};
  return E;
}

}  // namespace sfs::analysis
