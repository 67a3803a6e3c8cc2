// index.html for one run: report.json reshaped into the template's view, every number
// formatted here (templates/report.html.mustache only places text).
#include <cmath>
#include <map>

#include "report/format.hpp"
#include "report/html.hpp"
#include "report/run_report.hpp"

namespace sfs::report {

namespace {

using nlohmann::json;


json comparison_view(const json& rows) {
  json out = json::array();
  for (const auto& r : rows) {
    const std::string verdict = r.at("verdict");
    out.push_back({{"quantity", r.at("quantity")},
                   {"symbol", r.at("symbol")},
                   {"ours", format_value_error(r, "ours", "ours_err")},
                   {"paper", r.at("paper")},
                   {"deviation", r.at("deviation_sigmas").is_null() ? "" : format_number(r.at("deviation_sigmas").get<double>(), 2) + " σ"},
                   {"verdict", verdict},
                   {"verdict_class", verdict == "agrees" ? "pass" : verdict == "differs" ? "fail" : "na"},
                   {"comment", r.at("comment")}});
  }
  return out;
}

json checks_view(const json& checks) {
  json out = json::array();
  for (const auto& c : checks) {
    const bool pass = c.at("pass");
    out.push_back({{"name", c.at("name")}, {"value", format_json_value(c.at("value"))}, {"tolerance", format_json_value(c.at("tolerance"))},
                   {"result", pass ? "pass" : "fail"}, {"result_class", pass ? "pass" : "fail"}, {"rule", c.at("rule")}});
  }
  return out;
}

json fits_view(const json& fits) {
  static const std::map<std::string, std::string> regions = {
      {"inside", "zone"}, {"inside_even", "zone, even (b = 0)"}, {"outside", "outside"}};
  json out = json::array();
  for (const auto& f : fits) {
    if (!f.at("ok").get<bool>() && f.at("n").get<int>() == 0) continue;  // no points: nothing to show
    out.push_back({{"label", f.at("label")}, {"region", regions.at(f.at("region"))},
                   {"a", format_value_error(f, "a", "a_err")}, {"b", f.at("even").get<bool>() ? "0" : format_value_error(f, "b", "b_err")},
                   {"c", format_value_error(f, "c", "c_err")}, {"r2", format_json_value(f.at("r2"), 2)}, {"n", f.at("n").dump()}});
  }
  return out;
}

json rows(std::initializer_list<std::pair<std::string, std::string>> items) {
  json out = json::array();
  for (const auto& [k, v] : items) out.push_back({{"key", k}, {"value", v}});
  return out;
}

}  // namespace

std::string render_report_html(const json& r) {
  const auto& we = r.at("width_exponent");
  const auto& run = r.at("run");
  const auto& prov = r.at("provenance");
  const auto& zone = r.at("zone");
  const auto& sz = r.at("shear_zone");

  json figures = json::array();
  int n = 0;
  for (const auto& f : r.at("figures"))
    figures.push_back({{"number", std::to_string(++n)}, {"path", f.at("path")}, {"caption", f.at("caption")},
                       {"width", std::to_string(f.at("width").get<int>())}, {"height", std::to_string(f.at("height").get<int>())}});
  json data_files = json::array();
  for (const auto& f : r.at("data_files"))
    data_files.push_back({{"path", f.at("path")}, {"sha256", f.at("sha256")}, {"bytes", f.at("bytes").dump()}});
  json figure_hashes = json::array();
  for (const auto& f : r.at("figures")) figure_hashes.push_back({{"path", f.at("path")}, {"sha256", f.at("sha256")}});

  json scan = json::array();
  for (const auto& s : zone.at("I_cut_scan"))
    scan.push_back({{"I_cut", format_json_value(s.at("I_cut"))}, {"cells", s.at("cells").dump()}, {"kappa", format_value_error(s, "kappa", "kappa_err")}});

  const auto steps = run.at("steps"), gsps = run.at("grain_steps_per_second");
  json notes = json::array();
  for (const auto& t : r.at("notes")) notes.push_back({{"text", t}});

  int passed = 0;
  for (const auto& c : r.at("checks")) passed += c.at("pass").get<bool>();

  const json view = {
      {"title", r.at("title")},
      {"description", r.at("description")},
      {"preset_name", r.at("preset_name")},
      {"geometry", r.at("geometry")},
      {"version", prov.at("version")},
      {"git_revision", prov.at("git_revision")},
      {"finished", prov.at("finished")},
      {"has_departures", !r.at("departures").empty()},
      {"departures", r.at("departures")},
      {"has_notes", !notes.empty()},
      {"notes", notes},
      {"comparison", comparison_view(r.at("paper_comparison"))},
      {"checks_summary", std::to_string(passed) + " of " + std::to_string(r.at("checks").size()) + " checks pass"},
      {"checks", checks_view(r.at("checks"))},
      {"figures", figures},
      {"data_files", data_files},
      {"figure_hashes", figure_hashes},
      {"fits", fits_view(r.at("fits"))},
      {"exponents", rows({{"κ = −2c/a", format_value_error(we, "kappa", "kappa_err")},
                          {"2c", format_json_value(we.at("two_c"))},
                          {"α = 1/(1 + κ)", format_value_error(we, "alpha", "alpha_err")},
                          {"α literal = 1/(1 + |2c|)", format_value_error(we, "alpha_literal", "alpha_literal_err")},
                          {"α_W (W ∝ z^α_W)", format_value_error(we, "alpha_W", "alpha_W_err")},
                          {"α_W fit: heights above the floor",
                           format_json_value(we.at("alpha_W_fit_range").at(0)) + " – " + format_json_value(we.at("alpha_W_fit_range").at(1)) +
                               " d, " + format_json_value(we.at("alpha_W_points")) + " points"},
                          {"W at mid-height (z = " + format_json_value(sz.value("z_mid", json(nullptr))) + " d)",
                           format_value_error(sz, "width_mid", "width_mid_err") + " d (10–90 % over " +
                               format_json_value(sz.value("span_10_90", json(nullptr))) + " d)"}})},
      {"zone_rows", rows({{"I_cut", format_json_value(zone.at("I_cut"))},
                          {"cells analysed", zone.at("cells_valid").dump()},
                          {"cells in the zone", zone.at("cells_zone").dump()},
                          {"stress–strain-rate misalignment, rms (zone / outside)",
                           format_json_value(zone.at("colinearity_rms_deg").at("inside"), 2) + "° / " +
                               format_json_value(zone.at("colinearity_rms_deg").at("outside"), 2) + "°"},
                          {"μ_eff explained by θ (R²)", format_json_value(zone.at("mu_eff_explained_by").at("theta"), 2)},
                          {"μ_eff explained by log γ̇ (R²)", format_json_value(zone.at("mu_eff_explained_by").at("gamma_dot"), 2)},
                          {"μ_eff explained by log I (R²)", format_json_value(zone.at("mu_eff_explained_by").at("inertial_number"), 2)}})},
      {"scan", scan},
      {"run_rows", rows({{"engine", format_json_value(run.at("engine"))},
                         {"grains (free / wall)", format_json_value(run.at("grains"), 6) + " / " + format_json_value(run.at("wall_grains"), 6)},
                         {"time step", format_json_value(run.at("dt")) + " t0"},
                         {"steps (settle + drive)", format_json_value(run.at("settle_steps"), 7) + " + " + format_json_value(run.at("drive_steps"), 7) +
                                                        " = " + format_json_value(steps, 7)},
                         {"simulated time (settle + drive)", format_json_value(run.at("settle_time"), 4) + " + " +
                                                                 format_json_value(run.at("drive_time"), 4) + " t0"},
                         {"averaging window", format_json_value(run.at("window").at(0)) + " – " + format_json_value(run.at("window").at(1)) +
                                                  " t0, " + run.at("samples").dump() + " samples"},
                         {"wall time", format_json_value(run.at("wall_seconds")) + " s"},
                         {"speed", gsps.is_number() ? format_number(gsps.get<double>() / 1e6, 3) + " M grain-steps/s" : "n/a"}})},
      {"preset_rows", flatten_for_table(r.at("preset"))},
      {"provenance_rows", rows({{"tool", format_json_value(prov.at("tool")) + " " + format_json_value(prov.at("version"))},
                                {"git revision", format_json_value(prov.at("git_revision"))},
                                {"compiler", format_json_value(prov.at("compiler")) + " (" + format_json_value(prov.at("build_type")) + ")"},
                                {"VTK", format_json_value(prov.at("vtk_version")) + " (" + format_json_value(prov.at("gl_backend")) + ")"},
                                {"HDF5", format_json_value(prov.at("hdf5_version"))},
                                {"host", format_json_value(prov.at("host"))},
                                {"simulation started", format_json_value(prov.at("started"))},
                                {"report finished", format_json_value(prov.at("finished"))},
                                {"seed", prov.at("seeds").at("preset").dump()}})},
  };
  return render_html("report.html.mustache", view);
}

}  // namespace sfs::report
