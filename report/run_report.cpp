#include "report/run_report.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>

#include "analysis/analyze.hpp"
#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/fields.hpp"
#include "core/log.hpp"
#include "core/provenance.hpp"
#include "core/sha256.hpp"
#include "report/departures.hpp"
#include "report/format.hpp"
#include "report/paper_comparison.hpp"

namespace sfs::report {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

/// Width and height of a PNG from its IHDR chunk (bytes 16-23, big-endian).
std::pair<int, int> png_size(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[24] = {};
  in.read(reinterpret_cast<char*>(h), sizeof h);
  static constexpr unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (!in || !std::equal(sig, sig + 8, h) || !std::equal(h + 12, h + 16, "IHDR"))
    throw RuntimeError("report: " + path.string() + " is not a PNG file (re-run `sfsreport render`)");
  const auto be32 = [&](int o) { return (h[o] << 24) | (h[o + 1] << 16) | (h[o + 2] << 8) | h[o + 3]; };
  return {be32(16), be32(20)};
}

json read_manifest(const RunFolder& run) {
  const fs::path path = run.figures() / "manifest.json";
  if (!fs::exists(path))
    throw RuntimeError("report: " + path.string() + " is missing; run `sfsreport render " + run.dir().string() + "` first");
  json m;
  try {
    m = json::parse(read_text(path));
  } catch (const json::exception& e) {
    throw RuntimeError("report: " + path.string() + " is not valid JSON: " + e.what());
  }
  if (!m.is_object() || m.value("format", "") != "sfsreport-figures" || !m.contains("figures"))
    throw RuntimeError("report: " + path.string() + " is not an sfsreport figure manifest (re-run `sfsreport render`)");
  return m;
}

/// Every file the report points to must exist: a report with a dead link is not made.
json file_entry(const RunFolder& run, const std::string& rel) {
  const fs::path path = run.figures() / rel;
  if (!fs::is_regular_file(path))
    throw RuntimeError("report: figure " + path.string() + " listed in figures/manifest.json is missing (re-run `sfsreport render --force`)");
  return {{"path", "figures/" + rel}, {"sha256", sha256_file(path)}, {"bytes", fs::file_size(path)}};
}

/// mu_eff's relative variation over the zone: the s23 fit evaluated over the zone's theta range.
std::optional<double> mu_eff_variation(const analysis::AnalysisFile& a, const json& fit) {
  if (!fit.value("ok", false)) return std::nullopt;
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t k = 0; k < a.cells.zone.size(); ++k)
    if (a.cells.zone[k] == 1.0 && std::isfinite(a.cells.theta[k])) lo = std::min(lo, a.cells.theta[k]), hi = std::max(hi, a.cells.theta[k]);
  if (!(hi > lo)) return std::nullopt;
  const double A = fit.at("a"), B = fit.at("b"), C = fit.at("c");
  const auto mu = [&](double t) { return A + B * t + C * t * t; };
  double mmin = std::min(mu(lo), mu(hi)), mmax = std::max(mu(lo), mu(hi));
  const double t_star = C != 0.0 ? -B / (2 * C) : NAN;  // the vertex, when inside the range
  if (t_star > lo && t_star < hi) mmin = std::min(mmin, mu(t_star)), mmax = std::max(mmax, mu(t_star));
  if (!(mmax > 0.0)) return std::nullopt;
  return (mmax - mmin) / mmax;
}

/// The shear zone at mid-height: W there and the 10-90 % span of the erf, 2 erfinv(0.8) W.
json shear_zone(const analysis::AnalysisFile& a, const Preset& p, json& checks) {
  const auto& w = a.width;
  json out = {{"heights_fitted", w.z.size()}};
  if (w.z.empty()) {
    out["z_mid"] = nullptr, out["width_mid"] = nullptr, out["width_mid_err"] = nullptr, out["span_10_90"] = nullptr;
    checks.push_back({{"name", "shear_zone_developed"}, {"value", nullptr}, {"tolerance", 2.0}, {"pass", false},
                      {"rule", "10-90 % span of the erf profile at mid-height >= tolerance [d]; no height could be fitted"},
                      {"source", "report"}});
    return out;
  }
  const double z_mid = 0.5 * (w.z.front() + w.z.back());
  std::size_t best = 0;
  for (std::size_t i = 1; i < w.z.size(); ++i)
    if (std::fabs(w.z[i] - z_mid) < std::fabs(w.z[best] - z_mid)) best = i;
  constexpr double two_erfinv_08 = 1.8124618;  // 2 erfinv(0.8): an erf rises from 10 % to 90 % over this many W
  const double span = two_erfinv_08 * w.width[best];
  out["z_mid"] = w.z[best], out["width_mid"] = w.width[best], out["width_mid_err"] = w.width_err[best];
  out["centre_mid"] = w.centre.size() > best ? json_number(w.centre[best]) : json(nullptr);
  out["span_10_90"] = span;
  // Developed: wider than a couple of grains (a resolved profile, not a slip plane) and
  // still clear of the side walls (the erf is not cut off).
  const double room = p.geometry.type == GeometryType::linear
                          ? 0.5 * p.geometry.linear.width_x
                          : p.geometry.cylindrical.outer_radius - p.geometry.cylindrical.split_radius;
  const bool pass = span >= 2.0 && w.width[best] < 0.5 * room;
  checks.push_back({{"name", "shear_zone_developed"}, {"value", span}, {"tolerance", 2.0}, {"pass", pass},
                    {"rule", "10-90 % span of the erf profile at mid-height >= tolerance [d], and W below half the room to the wall"},
                    {"source", "report"}});
  return out;
}

json run_statistics(const Fields& f, const Preset& p) {
  const json& prov = f.provenance;
  const json run = prov.value("run", json::object());
  const auto num = [&](const char* k) { return run.contains(k) && run.at(k).is_number() ? run.at(k) : json(nullptr); };
  json out = {{"engine", prov.value("engine", std::string("unknown"))},
              {"grains", num("grains")},
              {"wall_grains", num("wall_grains")},
              {"settle_steps", num("settle_steps")},
              {"settle_time", num("settle_time")},
              {"drive_steps", num("drive_steps")},
              {"drive_time", num("drive_time")},
              {"wall_seconds", num("wall_seconds")},
              {"grain_steps_per_second", num("grain_steps_per_second")},
              {"resumed", run.value("resumed", false)},
              {"dt", p.integration.dt},
              {"window", {f.t_start, f.t_end}},
              {"samples", f.samples},
              {"grid", {{"nx", f.grid.nx()}, {"nz", f.grid.nz()}, {"spacing", f.grid.spacing}}}};
  const auto s = number_at(run, "settle_steps"), d = number_at(run, "drive_steps");
  out["steps"] = d ? json(static_cast<std::int64_t>(s.value_or(0.0) + *d)) : json(nullptr);
  const auto st = number_at(run, "settle_time"), dtm = number_at(run, "drive_time");
  out["simulated_time"] = st && dtm ? json(*st + *dtm) : (dtm ? json(*dtm) : json(nullptr));
  return out;
}

json fit_table(const json& fits) {
  static constexpr const char* labels[5] = {"σ11/σ33", "σ12/σ33", "σ13/σ33", "σ22/σ33", "σ23/σ33 = μ_eff"};
  json rows = json::array();
  for (int r = 0; r < 5; ++r) {
    const auto& per = fits.at(analysis::ratio_names[r]);
    for (const char* region : {"inside", "inside_even", "outside"}) {
      if (!per.contains(region)) continue;
      const auto& f = per.at(region);
      json row = {{"ratio", analysis::ratio_names[r]}, {"label", labels[r]}, {"region", region}};
      for (const char* k : {"a", "a_err", "b", "b_err", "c", "c_err", "r2"}) row[k] = json_number(f.at(k).get<double>());
      row["n"] = f.at("n"), row["ok"] = f.at("ok"), row["even"] = f.at("even");
      rows.push_back(row);
    }
  }
  return rows;
}

}  // namespace

json build_report(const Preset& p, const RunFolder& run) {
  if (!fs::exists(run.fields()))
    throw RuntimeError("report: " + run.fields().string() + " is missing; run `sfsreport simulate` (or `lammps import`) first");
  if (!fs::exists(run.analysis()))
    throw RuntimeError("report: " + run.analysis().string() + " is missing; run `sfsreport analyze " + run.dir().string() + "` first");
  const Fields f = read_fields(run.fields());
  const analysis::AnalysisFile a = analysis::read_analysis(run.analysis());
  const json manifest = read_manifest(run);
  const json& s = a.summary;

  json checks = json::array();
  for (auto c : s.at("checks")) {
    c["source"] = "analysis";
    c["value"] = json_number(c.at("value").get<double>());
    checks.push_back(c);
  }
  const json zone_shape = shear_zone(a, p, checks);

  const bool linear = s.at("geometry") == "linear";
  const json& mu_fit = s.at("fits").at("s23").at(linear ? "inside_even" : "inside");
  const auto variation = mu_eff_variation(a, mu_fit);
  json comparison = json::array();
  for (const auto& r : compare_with_paper(s, variation, p.analysis.tolerances.alpha_sigmas)) comparison.push_back(to_json(r));

  json departures = json::array();
  for (const auto& d : departures_from_paper(p))
    departures.push_back({{"key", d.key}, {"ours", d.ours}, {"paper", d.paper}, {"effect", d.effect}});

  // Results that change how the comparison reads, stated beside the departures.
  json notes = json::array();
  const int valid = s.at("cells").at("valid"), zone = s.at("cells").at("zone");
  if (valid > 0 && zone == valid)
    notes.push_back("Every analysed cell has I > I_cut: the whole cross-section is fluidized, so there are no "
                    "'outside' points to contrast with the zone (the paper's runs have a quasi-static outer region).");
  if (zone == 0) notes.push_back("No cell has I > I_cut: the fluidized zone is empty and the zone fits are missing.");
  const auto& expl = s.at("mu_eff_explained_by");
  if (expl.at("theta").get<double>() < std::max(expl.at("gamma_dot").get<double>(), expl.at("inertial_number").get<double>()))
    notes.push_back("μ_eff follows the strain rate or the inertial number more closely than θ (R² " +
                    format_number(expl.at("theta").get<double>(), 2) + " for θ against " +
                    format_number(std::max(expl.at("gamma_dot").get<double>(), expl.at("inertial_number").get<double>()), 2) +
                    "): this flow is in the rate-dependent regime, unlike the paper's.");

  json figures = json::array();
  for (const auto& e : manifest.at("figures")) {
    auto entry = file_entry(run, e.at("file").get<std::string>());
    const auto [w, h] = png_size(run.figures() / e.at("file").get<std::string>());
    entry["caption"] = e.at("caption");
    entry["width"] = w, entry["height"] = h;
    figures.push_back(entry);
  }
  json data_files = json::array();
  for (const auto& d : manifest.value("data_files", json::array())) data_files.push_back(file_entry(run, d.get<std::string>()));

  const json& render_prov = manifest.value("provenance", json::object());
  json prov = provenance();
  prov["vtk_version"] = render_prov.value("vtk_version", std::string("unknown"));
  prov["gl_backend"] = render_prov.value("gl_backend", std::string("unknown"));
  prov["started"] = f.provenance.value("started", f.provenance.value("time", std::string("unknown")));
  prov["finished"] = prov.at("time");
  prov["seeds"] = {{"preset", p.seed}};
  if (f.provenance.contains("seed")) prov["seeds"]["simulation"] = f.provenance.at("seed");
  prov["stages"] = {{"simulate", f.provenance}, {"analyze", a.provenance}, {"render", render_prov}};

  json we = s.at("width_exponent");
  we.erase("paper");
  for (auto& [k, v] : we.items())
    if (v.is_number_float()) v = json_number(v.get<double>());

  return {{"format", "sfsreport-report"},
          {"schema_version", report_schema_version},
          {"title", "sfsreport: " + p.name},
          {"preset_name", p.name},
          {"description", p.description},
          {"geometry", s.at("geometry")},
          {"departures", departures},
          {"notes", notes},
          {"paper_comparison", comparison},
          {"width_exponent", we},
          {"shear_zone", zone_shape},
          {"zone",
           {{"I_cut", p.analysis.I_cut},
            {"cells_valid", valid},
            {"cells_zone", zone},
            {"I_cut_scan", s.at("I_cut_scan")},
            {"colinearity_rms_deg",
             {{"inside", json_number(s.at("colinearity_rms_rad").at("inside").get<double>() * 180.0 / std::numbers::pi)},
              {"outside", json_number(s.at("colinearity_rms_rad").at("outside").get<double>() * 180.0 / std::numbers::pi)}}},
            {"mu_eff_explained_by", expl}}},
          {"fits", fit_table(s.at("fits"))},
          {"checks", checks},
          {"run", run_statistics(f, p)},
          {"provenance", prov},
          {"figures", figures},
          {"data_files", data_files},
          {"preset", p.to_json()}};
}

void report_stage(const Preset& p, const RunFolder& run) {
  const json report = build_report(p, run);
  const std::string html = render_report_html(report);
  // Both are made before either is written, so a failure leaves the old pair intact.
  write_text_atomic(run.report_json(), report.dump(2) + "\n");
  write_text_atomic(run.index_html(), html);
  int failed = 0;
  for (const auto& c : report.at("checks")) failed += !c.at("pass").get<bool>();
  log::info("report: " + std::to_string(report.at("figures").size()) + " figures, " +
            std::to_string(report.at("checks").size() - failed) + "/" + std::to_string(report.at("checks").size()) +
            " checks pass -> " + run.index_html().string());
}

}  // namespace sfs::report
