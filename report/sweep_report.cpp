#include "report/sweep_report.hpp"

#include <algorithm>
#include <cmath>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/json_text.hpp"
#include "core/log.hpp"
#include "core/provenance.hpp"
#include "core/sha256.hpp"
#include "report/compare_report.hpp"
#include "report/format.hpp"
#include "report/html.hpp"
#include "report/report_currency.hpp"
#include "report/run_report.hpp"

namespace sfs::report {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

/// value, _err and _sys of key in object o, as a JSON object.
json triple(const json& o, const std::string& key) {
  json t = json::object();
  for (const std::string s : {"", "_err", "_sys"}) t[s.empty() ? "value" : s.substr(1)] = o.contains(key + s) ? o.at(key + s) : json(nullptr);
  return t;
}

double num(const json& t, const char* k) { return t.contains(k) && t.at(k).is_number() ? t.at(k).get<double>() : std::nan(""); }

/// The sweep's row of member i (a 0-based index) from its report r.
json member_row(const json& r, std::size_t i, const SweepEntry& m) {
  const auto& we = r.at("width_exponent");
  const auto& ex = r.at("zone").at("mu_eff_explained_by");
  const auto& cells = r.at("zone").at("cells");
  json row = {{"index", i + 1}, {"folder", m.folder.string()}, {"report", (m.folder / "index.html").string()},
              {"values", m.values},
              {"kappa", triple(we, "kappa")}, {"alpha", triple(we, "alpha")}, {"alpha_W", triple(we, "alpha_W")},
              {"width_mid", triple(r.at("shear_zone"), "width_mid")},
              {"mu_eff_at_theta_0", triple(r.at("mu_eff"), "at_theta_0")},
              {"r2_theta", triple(ex.at("interior"), "theta")}, {"r2_inertial", triple(ex.at("interior"), "inertial_number")},
              {"r2_theta_minus_inertial", triple(ex, "interior_theta_minus_inertial")},
              {"p_prime_over_p", triple(r.at("zone_mean"), "s11")},
              {"inertial_number_median", triple(r.at("zone_mean"), "inertial_number_median")},
              {"zone_cells", cells.at("fitted")}};
  // What mu_eff follows, decisively: theta, I, or neither (the difference of the two R^2
  // against twice its combined error).
  const double d = num(row.at("r2_theta_minus_inertial"), "value");
  const double e = std::hypot(std::isfinite(num(row.at("r2_theta_minus_inertial"), "err")) ? num(row.at("r2_theta_minus_inertial"), "err") : 0.0,
                              std::isfinite(num(row.at("r2_theta_minus_inertial"), "sys")) ? num(row.at("r2_theta_minus_inertial"), "sys") : 0.0);
  row["mu_eff_follows"] = !std::isfinite(d) ? "unknown" : (e > 0 && d > 2 * e) ? "theta" : (e > 0 && d < -2 * e) ? "inertial number" : "neither decisively";
  return row;
}

}  // namespace

json build_sweep(const fs::path& dir, const fs::path& figures_dir, const std::vector<std::string>& keys, const std::vector<SweepEntry>& members,
                 const analysis::MuOfI& law, const std::vector<SweepFigure>& figures) {
  if (members.empty()) throw RuntimeError("sweep: no members");
  json rows = json::array();
  std::vector<json> reports;
  for (std::size_t i = 0; i < members.size(); ++i) {
    const fs::path file = dir / members[i].folder / "report.json";
    const json r = read_current_run_report(dir / members[i].folder, "sweep", " (the member's build failed?)");
    reports.push_back(r);
    // Everything the sweep reads of a report is read here, so that a key missing or of
    // another type is named with its file.
    try {
      rows.push_back(member_row(r, i, members[i]));
      rows.back()["report_sha256"] = sha256_file(file);
      (void)compare_width_profiles(r, r);
      (void)r.at("preset_name").get<std::string>(), (void)r.at("description").get<std::string>(), (void)r.at("geometry");
    } catch (const json::exception& e) {
      throw RuntimeError("sweep: " + file.string() + ": " + json_error_text(e) + " (not a report this sfsreport reads)");
    }
  }
  // The crossover along the first varied key, members ordered by its value.
  std::vector<std::size_t> order(rows.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  const std::string key = keys.empty() ? std::string() : keys.front();
  const auto value_of = [&](std::size_t k) {
    const auto& v = rows[k].at("values");
    return v.contains(key) && v.at(key).is_number() ? v.at(key).get<double>() : static_cast<double>(k);
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return value_of(a) < value_of(b); });
  // "key = value" of member k as its values give it (a non-numeric key orders by member).
  const auto named = [&](std::size_t k) {
    const auto& v = rows[k].at("values");
    if (!v.contains(key)) return "member " + std::to_string(k + 1);
    return key + " = " + (v.at(key).is_number() ? format_number(v.at(key).get<double>()) : v.at(key).dump());
  };
  json crossover = {{"key", key}, {"bracketed", false}, {"between", nullptr}};
  std::string statement;
  int last_theta = -1, first_inertial = -1;
  for (std::size_t q = 0; q < order.size(); ++q) {
    const std::string f = rows[order[q]].at("mu_eff_follows");
    if (f == "theta") last_theta = static_cast<int>(q);
    if (f == "inertial number" && first_inertial < 0) first_inertial = static_cast<int>(q);
  }
  if (last_theta >= 0 && first_inertial >= 0 && last_theta < first_inertial) {
    const auto a = order[static_cast<std::size_t>(last_theta)], b = order[static_cast<std::size_t>(first_inertial)];
    crossover["bracketed"] = true;
    crossover["between"] = {value_of(a), value_of(b)};
    statement = "μ_eff follows θ better than log I up to " + named(a) + " and log I better than θ from " + named(b) +
                " (R² differences beyond twice their errors): the crossover lies between.";
  } else if (last_theta >= 0 && first_inertial >= 0) {
    statement = "Members where μ_eff follows θ and members where it follows log I do not separate along " + key +
                ": no single crossover.";
  } else {
    statement = "The sweep does not bracket the crossover: " +
                std::string(last_theta >= 0 ? "no member follows log I decisively" :
                            first_inertial >= 0 ? "no member follows θ decisively" : "no member decides between θ and log I") +
                " (see each member's R² and their errors).";
  }
  crossover["statement"] = statement;

  // W(z) against the member with the smallest value of the first key (the slowest of a rate
  // sweep): where the others' W(z) collapse onto its, the flow is rate-independent (the
  // paper's test, as in report --compare).
  const std::size_t ref = order.front();
  std::string collapse = "W(z) against member " + std::to_string(ref + 1) + " (" + named(ref) + "), " +
                         "within " + format_setting(100.0 * reports[ref].at("preset").at("analysis").at("tolerances").at("width_equal").get<double>()) +
                         " %: ";
  bool first_row = true;
  for (const std::size_t k : order) {
    const json w = compare_width_profiles(reports[ref], reports[k]);
    rows[k]["width_against_reference"] = {{"reference", ref + 1}, {"compared", w.at("compared")}, {"within", w.at("within")},
                                          {"max_relative_difference", w.at("max_relative_difference")}, {"equal", w.at("equal")}};
    if (k == ref) continue;
    collapse += std::string(first_row ? "" : "; ") + named(k) + ": " + w.at("within").dump() + " of " +
                w.at("compared").dump() + " heights" +
                (w.at("max_relative_difference").is_number()
                     ? " (largest difference " + format_number(100.0 * w.at("max_relative_difference").get<double>()) + " %)"
                     : std::string());
    first_row = false;
  }
  if (first_row) collapse += "no other member to compare.";
  else collapse += ".";

  // mu_eff(0) against the reference: rate-independent in the SFS picture, rising with I in
  // mu(I). The difference's error is statistical only: the members share the analysis's
  // choices, and differencing each variant's shift between members is not done here.
  const double mu_ref = num(rows[ref].at("mu_eff_at_theta_0"), "value"), mu_ref_err = num(rows[ref].at("mu_eff_at_theta_0"), "err");
  std::string mu_shift, unknown;
  int compared = 0;
  for (const std::size_t k : order) {
    if (k == ref) {
      rows[k]["mu_eff_at_theta_0_shift"] = {{"value", std::isfinite(mu_ref) ? json(0.0) : json(nullptr)}, {"err", nullptr},
                                            {"beyond_two_errors", false}};
      continue;
    }
    const double d = num(rows[k].at("mu_eff_at_theta_0"), "value") - mu_ref;
    const double e = std::hypot(num(rows[k].at("mu_eff_at_theta_0"), "err"), mu_ref_err);
    const bool known = std::isfinite(d) && std::isfinite(e) && e > 0.0;
    const bool shifted = known && std::fabs(d) > 2.0 * e;
    rows[k]["mu_eff_at_theta_0_shift"] = {{"value", std::isfinite(d) ? json(d) : json(nullptr)},
                                          {"err", std::isfinite(e) ? json(e) : json(nullptr)}, {"beyond_two_errors", shifted}};
    if (!known) unknown += (unknown.empty() ? "" : ", ") + named(k);
    compared += known;
    if (shifted && mu_shift.empty()) mu_shift = named(k);
  }
  std::string mu_statement =
      !std::isfinite(mu_ref) || !std::isfinite(mu_ref_err) ? "μ_eff(0) of the reference member, or its error, is unknown."
      : compared == 0                                      ? "No member's μ_eff(0) could be compared with the reference's."
      : mu_shift.empty() ? "μ_eff(0) of every compared member equals the reference's within twice the statistical error of the difference."
                         : "μ_eff(0) differs from the reference's by more than twice the statistical error of the difference first at " +
                               mu_shift + " (along " + key + " from the reference).";
  if (!unknown.empty() && std::isfinite(mu_ref)) mu_statement += " Not compared (value or error unknown): " + unknown + ".";
  mu_statement += " The error is statistical only: the members share the analysis's choices, whose systematic shifts are not "
                  "differenced here.";
  json figs = json::array();
  for (const auto& f : figures) {
    const fs::path path = figures_dir / f.file;
    figs.push_back({{"path", "figures/" + f.file}, {"caption", f.caption}, {"sha256", sha256_file(path)}, {"bytes", fs::file_size(path)}});
  }
  json varied = json::array();
  for (const auto& k : keys) {
    json values = json::array();
    for (const auto& m : members)
      if (std::find(values.begin(), values.end(), m.values.at(k)) == values.end()) values.push_back(m.values.at(k));
    varied.push_back({{"key", k}, {"values", values}});
  }
  const auto opt = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  return {{"format", "sfsreport-sweep"},
          {"schema_version", sweep_schema_version},
          {"title", "sfsreport sweep: " + reports.front().at("preset_name").get<std::string>()},
          {"preset_name", reports.front().at("preset_name")},
          {"description", reports.front().at("description")},
          {"geometry", reports.front().at("geometry")},
          {"varied", varied},
          {"members", rows},
          {"mu_of_I", {{"ok", law.ok}, {"points", law.n}, {"mu_s", opt(law.mu_s)}, {"mu_s_err", opt(law.mu_s_err)},
                       {"mu_2", opt(law.mu_2)}, {"mu_2_err", opt(law.mu_2_err)}, {"I_0", opt(law.I_0)}, {"I_0_err", opt(law.I_0_err)},
                       {"rms", opt(law.rms)},
                       {"errors", "least-squares errors treating the zone cells as independent (understated)"}}},
          {"crossover", crossover},
          {"width_collapse", {{"reference", ref + 1}, {"statement", collapse}}},
          {"mu_eff_at_theta_0_shift", {{"reference", ref + 1}, {"statement", mu_statement}}},
          {"figures", figs},
          {"provenance", provenance()}};
}

namespace {

std::string render_sweep_html(const json& s) {
  json rows = json::array();
  for (const auto& m : s.at("members")) {
    std::string values;
    for (const auto& [k, v] : m.at("values").items()) values += (values.empty() ? "" : ", ") + k + " = " + v.dump();
    const auto t = [&](const char* k) {
      const auto& o = m.at(k);
      return format_stat_sys(number_at(o, "value"), number_at(o, "err"), number_at(o, "sys"));
    };
    rows.push_back({{"index", m.at("index").dump()}, {"report", m.at("report")}, {"values", values}, {"kappa", t("kappa")},
                    {"alpha", t("alpha")}, {"alpha_W", t("alpha_W")}, {"width_mid", t("width_mid")}, {"mu0", t("mu_eff_at_theta_0")}, {"r2_theta", t("r2_theta")},
                    {"r2_inertial", t("r2_inertial")}, {"p_prime", t("p_prime_over_p")}, {"I", t("inertial_number_median")},
                    {"cells", m.at("zone_cells").dump()}, {"follows", m.at("mu_eff_follows")},
                    {"width_vs_reference",
                     m.at("width_against_reference").at("within").dump() + "/" + m.at("width_against_reference").at("compared").dump() +
                         (m.at("width_against_reference").at("max_relative_difference").is_number()
                              ? " (≤ " + format_number(100.0 * m.at("width_against_reference").at("max_relative_difference").get<double>()) + " %)"
                              : std::string())}});
  }
  json figures = json::array();
  int n = 0;
  for (const auto& f : s.at("figures")) figures.push_back({{"number", std::to_string(++n)}, {"path", f.at("path")}, {"caption", f.at("caption")}});
  const auto& law = s.at("mu_of_I");
  const std::string law_text =
      law.at("ok").get<bool>()
          ? "μ(I) = μ_s + (μ_2 − μ_s)/(1 + I_0/I) fitted to " + law.at("points").dump() + " zone cells: μ_s = " +
                format_value_error(law, "mu_s", "mu_s_err") + ", μ_2 = " + format_value_error(law, "mu_2", "mu_2_err") +
                ", I_0 = " + format_value_error(law, "I_0", "I_0_err") + " (rms " + format_json_value(law.at("rms"), 2) + "; " +
                law.at("errors").get<std::string>() + ")."
          : "The μ(I) law could not be fitted.";
  const json view = {{"title", s.at("title")}, {"description", s.at("description")},
                     {"version", s.at("provenance").at("version")}, {"git_revision", s.at("provenance").at("git_revision")},
                     {"finished", s.at("provenance").at("time")}, {"rows", rows}, {"figures", figures},
                     {"law", law_text}, {"crossover", s.at("crossover").at("statement")},
                     {"width_collapse", s.at("width_collapse").at("statement")},
                     {"mu_shift", s.at("mu_eff_at_theta_0_shift").at("statement")}};
  return render_html("sweep.html.mustache", view);
}

}  // namespace

void sweep_report_stage(const fs::path& dir, const fs::path& out, const std::vector<std::string>& keys, const std::vector<SweepEntry>& members,
                        const analysis::MuOfI& law, const std::vector<SweepFigure>& figures) {
  const json s = build_sweep(dir, out / "figures", keys, members, law, figures);
  const std::string html = render_sweep_html(s);
  write_text_atomic(out / "sweep.json", s.dump(2) + "\n");
  write_text_atomic(out / "index.html", html);
  log::info("sweep: " + std::to_string(members.size()) + " members; " + s.at("crossover").at("statement").get<std::string>() + " -> " +
            (dir / "index.html").string());
}

}  // namespace sfs::report
