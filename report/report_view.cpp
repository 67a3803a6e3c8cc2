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
                   {"ours", format_stat_sys(number_at(r, "ours"), number_at(r, "ours_err"), number_at(r, "ours_sys"))},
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
    const std::string status = c.at("status");
    const json& d = c.at("decisive");
    out.push_back({{"name", c.at("name")},
                   {"value", format_stat_sys(number_at(c, "value"), number_at(c, "value_err"), number_at(c, "value_sys"))},
                   {"tolerance", format_json_value(c.at("tolerance"))},
                   {"result", status},
                   {"result_class", status == "pass" ? "pass" : status == "fail" ? "fail" : "na"},
                   {"decisive", d.is_boolean() ? (d.get<bool>() ? "yes" : "no: within 2 errors of the tolerance") : "–"},
                   {"rule", c.contains("reason") ? c.at("rule").get<std::string>() + (status == "fail" ? ". Fails: " : ". Not applicable: ") +
                                                       c.at("reason").get<std::string>()
                                                 : c.at("rule").get<std::string>()}});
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
                   {"a", format_stat_sys(f, "a")}, {"b", f.at("even").get<bool>() ? "0" : format_stat_sys(f, "b")},
                   {"c", format_stat_sys(f, "c")}, {"r2", format_json_value(f.at("r2"), 2)}, {"n", f.at("n").dump()}});
  }
  return out;
}

json rows(std::initializer_list<std::pair<std::string, std::string>> items) {
  json out = json::array();
  for (const auto& [k, v] : items) out.push_back({{"key", k}, {"value", v}});
  return out;
}

/// The systematic budget: one row per source, its half-range of each headline number beyond
/// the variants' paired noise, the raw half-range in parentheses where it differs.
json budget_view(const json& sources) {
  json out = json::array();
  for (const auto& [name, src] : sources.items()) {
    const auto& h = src.at("half_range");
    const json raw = src.contains("raw_half_range") ? src.at("raw_half_range") : json::object();
    std::string values;
    for (const auto& v : src.at("variants")) values += (values.empty() ? "" : ", ") + v.at("value").get<std::string>();
    const auto num = [&](const char* k) {
      if (!h.contains(k)) return std::string("n/a");
      std::string text = format_json_value(h.at(k), 2);
      if (raw.contains(k)) {
        const std::string r = format_json_value(raw.at(k), 2);
        if (r != text) text += " (" + r + ")";
      }
      return text;
    };
    out.push_back({{"source", name}, {"variants", values}, {"kappa", num("kappa")}, {"alpha", num("alpha")},
                   {"alpha_W", num("alpha_W")}, {"difference", num("alpha_minus_alpha_W")}, {"mu0", num("at_theta_0")}});
  }
  return out;
}

json time_view(const json& t) {
  json out = json::array();
  for (const auto& b : t.at("series"))
    out.push_back({{"t", format_json_value(b.at("t_start"), 4) + " – " + format_json_value(b.at("t_end"), 4)},
                   {"W_mid", format_json_value(b.at("W_mid"), 3)}, {"zone", b.at("zone_cells").dump()},
                   {"colinear", b.at("colinear_cells").dump()}, {"I_cut", format_json_value(b.at("I_cut"), 2)}});
  return out;
}

json noise_view(const json& noise) {
  json out = json::array();
  for (const char* region : {"interior", "zone"}) {
    const auto& n = noise.at(region);
    out.push_back({{"region", region}, {"cells", n.at("cells").dump()}, {"s12", format_stat_sys(n, "s12")},
                   {"s13", format_stat_sys(n, "s13")}, {"s22", format_stat_sys(n, "s22")}, {"s23", format_stat_sys(n, "s23")}});
  }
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

  // The zone at each fitted height: its centre (x_c or r_c) and width W, both errors.
  json zone_heights = json::array();
  for (const auto& h : r.at("width_profile"))
    if (h.at("W").is_number())
      zone_heights.push_back({{"z", format_json_value(h.at("z"), 4)}, {"centre", format_stat_sys(h, "centre")},
                              {"W", format_stat_sys(h, "W")}});

  json scan = json::array();
  for (const auto& s : zone.at("I_cut_scan"))
    scan.push_back({{"I_cut", format_json_value(s.at("I_cut"))}, {"cells", s.at("cells").dump()}, {"kappa", format_stat_sys(s, "kappa")}});

  const auto steps = run.at("steps"), gsps = run.at("grain_steps_per_second");
  json notes = json::array();
  for (const auto& t : r.at("notes")) notes.push_back({{"text", t}});

  const auto [passed, applicable] = tally_checks(r.at("checks"));
  const auto& t = r.at("time_axis");
  std::string steady = "n/a", icut_exp = "n/a", lag = "n/a";
  if (t.contains("steady") && t.at("steady").at("since").is_number())
    steady = "from t = " + format_json_value(t.at("steady").at("since"), 4) + " t0 (sampled from " +
             format_json_value(t.at("steady").at("window_start"), 4) + " t0, analysed from " +
             format_json_value(t.at("steady").value("analysed_from", t.at("steady").at("window_start")), 4) + " t0)";
  if (t.contains("I_cut_exponent") && t.at("I_cut_exponent").at("beta").is_number())
    icut_exp = format_value_error(t.at("I_cut_exponent"), "beta", "beta_err") + " (the paper's guess: −1)";
  if (t.contains("lag1_autocorrelation")) {
    const auto& l = t.at("lag1_autocorrelation");
    lag = "W_mid " + format_json_value(l.at("W_mid"), 2) + ", γ̇ " + format_json_value(l.at("gamma_dot_median"), 2) + ", μ_eff " +
          format_json_value(l.at("mu_eff_median"), 2) + " (independent blocks: about " + format_json_value(l.at("white_noise"), 2) + ")";
  }
  const auto& errs = r.at("errors");
  // Which error dominates each headline number, and where it comes from.
  json dominant = json::array();
  if (errs.contains("dominant"))
    for (const auto& d : errs.at("dominant")) {
      if (d.at("dominant").is_null()) continue;
      const std::string stat = format_json_value(d.at("statistical"), 2) + " statistical (" +
                               (d.at("statistical_source").is_string() ? d.at("statistical_source").get<std::string>() : "—") + ")";
      const std::string sys = format_json_value(d.at("systematic"), 2) + " systematic" +
                              (d.at("systematic_source").is_string()
                                   ? " (largest source " + d.at("systematic_source").get<std::string>() + ", " +
                                         format_json_value(d.at("systematic_source_half_range"), 2) + ")"
                                   : std::string());
      const bool s_dom = d.at("dominant") == "statistical";
      static const std::map<std::string, std::string> names = {
          {"/width_exponent/kappa", "κ"},           {"/width_exponent/alpha", "α"},
          {"/width_exponent/alpha_W", "α_W"},       {"/width_exponent/alpha_minus_alpha_W", "α − α_W"},
          {"/mu_eff/at_theta_0", "μ_eff(0)"},       {"/deviations/s12", "rms σ12/σ33"},
          {"/deviations/s13", "rms σ13/σ33"},       {"/deviations/s22", "rms σ22/σ33 − 1"},
          {"/shear_zone/width_mid", "W at mid-height"}};
      const std::string q = d.at("quantity");
      const auto name = names.find(q);
      dominant.push_back({{"key", name != names.end() ? name->second : q}, {"value", s_dom ? stat + " > " + sys : sys + " > " + stat}});
    }
  const auto& expl = zone.at("mu_eff_explained_by");
  const auto& mu = r.at("mu_eff");
  const auto& cells = zone.at("cells");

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
      {"checks_summary", std::to_string(passed) + " of " + std::to_string(applicable) + " applicable checks pass"},
      {"errors_text", "Errors: " + errs.at("method").get<std::string>() + " (" + errs.at("blocks").dump() + " time blocks" +
                          (errs.contains("memory") ? "; the flow's profile's block errors widened ×" +
                                                         format_json_value(errs.at("memory").at("factor"), 2) +
                                                         " for the blocks' memory (variance factor tau = " +
                                                         format_json_value(errs.at("memory").at("tau"), 2) + ")"
                                                   : std::string()) +
                          "). "
                      "Values read value ± statistical ± systematic (sys); the systematic error is the quadrature sum of "
                      "the half-ranges below."},
      {"budget", budget_view(r.at("systematics"))},
      {"dominant_errors", dominant},
      {"has_time", !t.at("series").empty()},
      {"time_rows", time_view(t)},
      {"time_summary", rows({{"W at mid-height steady", steady}, {"I_cut(t) ∝ t^β at fixed co-linearity", icut_exp},
                             {"lag-1 autocorrelation of the block means", lag}})},
      {"noise", noise_view(r.at("noise"))},
      {"checks", checks_view(r.at("checks"))},
      {"figures", figures},
      {"data_files", data_files},
      {"figure_hashes", figure_hashes},
      {"fits", fits_view(r.at("fits"))},
      {"exponents", rows({{"κ = −2c/a", format_stat_sys(we, "kappa")},
                          {"2c", format_stat_sys(we, "two_c")},
                          {"α = 1/(1 + κ)", format_stat_sys(we, "alpha")},
                          {"α literal = 1/(1 + |2c|)", format_stat_sys(we, "alpha_literal")},
                          {"α_W (W ∝ z^α_W)", format_stat_sys(we, "alpha_W")},
                          {"α − α_W", format_stat_sys(we, "alpha_minus_alpha_W")},
                          {"α_W fit: heights above the floor",
                           format_json_value(we.at("alpha_W_fit_range").at(0)) + " – " + format_json_value(we.at("alpha_W_fit_range").at(1)) +
                               " d, " + format_json_value(we.at("alpha_W_points")) + " points"},
                          {"μ_eff(0)", format_stat_sys(mu, "at_theta_0")},
                          {"variation of μ_eff over the zone", format_stat_sys(mu, "variation")},
                          {"P′/P(0) = σ11/σ33 at θ = 0", format_stat_sys(r.at("p_prime_over_p"), "at_theta_0")},
                          {"variation of P′/P over the zone", format_stat_sys(r.at("p_prime_over_p"), "variation")},
                          {"W at mid-height (z = " + format_json_value(sz.value("z_mid", json(nullptr))) + " d)",
                           format_stat_sys(sz, "width_mid") + " d (10–90 % over " + format_stat_sys(sz, "span_10_90") + " d)"}})},
      {"zone_rows", rows({{"I_cut", format_json_value(zone.at("I_cut"))},
                          {"cells analysed", format_stat_sys(cells, "valid")},
                          {"cells in the zone (I > I_cut)", format_stat_sys(cells, "zone")},
                          {"zone cells in the fits (basis determined)", format_stat_sys(cells, "fitted")},
                          {"stress–strain-rate misalignment, rms per cell (zone / outside)",
                           format_json_value(zone.at("colinearity_rms_deg").at("inside"), 2) + "° / " +
                               format_json_value(zone.at("colinearity_rms_deg").at("outside"), 2) + "°"},
                          {"μ_eff explained by θ (R², zone / interior)",
                           format_stat_sys(expl.at("zone"), "theta") + " / " + format_stat_sys(expl.at("interior"), "theta")},
                          {"μ_eff explained by log γ̇ (R², zone / interior)",
                           format_stat_sys(expl.at("zone"), "gamma_dot") + " / " + format_stat_sys(expl.at("interior"), "gamma_dot")},
                          {"μ_eff explained by log I (R², zone / interior)",
                           format_stat_sys(expl.at("zone"), "inertial_number") + " / " +
                               format_stat_sys(expl.at("interior"), "inertial_number")}})},
      {"scan", scan},
      {"has_zone_heights", !zone_heights.empty()},
      {"zone_heights", zone_heights},
      {"centre_symbol", r.at("geometry") == "linear" ? "x_c" : "r_c"},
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
