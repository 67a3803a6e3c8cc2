#include "report/ensemble_report.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/json_text.hpp"
#include "core/log.hpp"
#include "core/provenance.hpp"
#include "core/sha256.hpp"
#include "report/format.hpp"
#include "report/html.hpp"
#include "report/report_currency.hpp"
#include "report/run_report.hpp"

namespace sfs::report {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

/// The numbers compared across realisations: where each sits in report.json.
struct Quantity {
  const char* key;
  const char* symbol;
  const char* object;  ///< JSON pointer of the object holding key, key_err, key_sys
};
constexpr Quantity quantities[] = {
    {"kappa", "κ", "/width_exponent"},
    {"alpha", "α", "/width_exponent"},
    {"alpha_W", "α_W", "/width_exponent"},
    {"alpha_minus_alpha_W", "α − α_W", "/width_exponent"},
    {"at_theta_0", "μ_eff(0)", "/mu_eff"},
    {"width_mid", "W at mid-height [d]", "/shear_zone"},
};

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

json opt(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

/// The realisations' values v and their reported statistical errors e of one quantity: n,
/// mean, standard deviation, standard error, the median error and its ratio to the deviation.
json spread_of(const std::vector<double>& v, const std::vector<double>& e) {
  const auto n = static_cast<double>(v.size());
  double mean = 0, sd = std::nan("");
  for (double x : v) mean += x;
  mean = v.empty() ? std::nan("") : mean / n;
  if (v.size() >= 2) {
    double s2 = 0;
    for (double x : v) s2 += (x - mean) * (x - mean);
    sd = std::sqrt(s2 / (n - 1.0));
  }
  const double med = median(e);
  const double ratio = sd > 0 && std::isfinite(med) ? med / sd : std::nan("");
  return {{"n", v.size()},
          {"mean", opt(mean)},
          {"sd", opt(sd)},
          {"sem", opt(v.size() >= 2 ? sd / std::sqrt(n) : std::nan(""))},
          {"median_block_error", opt(med)},
          {"block_error_over_sd", opt(ratio)}};
}

bool within_factor(const json& spread, double factor) {
  const json& r = spread.at("block_error_over_sd");
  return r.is_number() && r.get<double>() <= factor && r.get<double>() >= 1.0 / factor;
}

/// W(z) height by height over the realisations (their reports' width_profile; heights matched
/// to 0.01 d): the error model's check at every height, not only at mid-height.
json width_profile_spread(const std::vector<json>& reports, double factor) {
  std::map<long, std::pair<std::vector<double>, std::vector<double>>> by_height;
  for (const auto& r : reports) {
    if (!r.contains("width_profile") || !r.at("width_profile").is_array()) continue;
    for (const auto& h : r.at("width_profile")) {
      if (!h.is_object() || !h.contains("z") || !h.at("z").is_number()) continue;
      auto& [v, e] = by_height[std::lround(h.at("z").get<double>() * 100.0)];
      if (h.contains("W") && h.at("W").is_number()) v.push_back(h.at("W"));
      if (h.contains("W_err") && h.at("W_err").is_number()) e.push_back(h.at("W_err"));
    }
  }
  json rows = json::array();
  for (const auto& [z, ve] : by_height) {
    json row = spread_of(ve.first, ve.second);
    row["z"] = static_cast<double>(z) / 100.0;
    row["within"] = within_factor(row, factor);
    rows.push_back(row);
  }
  return rows;
}

/// The ensemble's row of realisation i (a 0-based index) from its report r.
json realisation_row(const json& r, std::size_t i, const EnsembleMember& m) {
  json row = {{"index", i + 1}, {"seed", m.seed}, {"folder", m.folder.string()},
              {"report", (m.folder / "index.html").string()}};
  for (const auto& q : quantities) {
    const json& o = r.at(json::json_pointer(q.object));
    for (const std::string suffix : {"", "_err", "_sys"}) {
      const std::string k = q.key + suffix;
      row[k] = o.contains(k) ? o.at(k) : json(nullptr);
    }
  }
  const CheckTally checks = tally_checks(r.at("checks"));
  row["checks_passed"] = checks.passed, row["checks_applicable"] = checks.applicable;
  return row;
}

}  // namespace

json build_ensemble(const fs::path& dir, const std::vector<EnsembleMember>& members, double factor) {
  if (members.empty()) throw RuntimeError("ensemble: no realisations");
  json rows = json::array();
  std::vector<json> reports;
  for (std::size_t i = 0; i < members.size(); ++i) {
    const fs::path file = dir / members[i].folder / "report.json";
    const json r = read_current_run_report(dir / members[i].folder, "ensemble", " (the realisation's build failed?)");
    // Everything the ensemble reads of a report is read here, so that a key missing or of
    // another type is named with its file.
    try {
      rows.push_back(realisation_row(r, i, members[i]));
      rows.back()["report_sha256"] = sha256_file(file);
      (void)r.at("preset_name").get<std::string>(), (void)r.at("description").get<std::string>(), (void)r.at("geometry");
    } catch (const json::exception& e) {
      throw RuntimeError("ensemble: " + file.string() + ": " + json_error_text(e) + " (not a report this sfsreport reads)");
    }
    reports.push_back(r);
  }
  json ensemble = json::object();
  json model = json::object();
  bool model_ok = true;
  for (const auto& q : quantities) {
    std::vector<double> v, e;
    for (const auto& row : rows) {
      if (row.at(q.key).is_number()) v.push_back(row.at(q.key));
      if (row.at(std::string(q.key) + "_err").is_number()) e.push_back(row.at(std::string(q.key) + "_err"));
    }
    ensemble[q.key] = spread_of(v, e);
    ensemble[q.key]["symbol"] = q.symbol;
    // The mean's systematic error: the mean of the members' systematic budgets, not divided by
    // √N. A budget is the shift of the value when the analysis' choices (margins, sheet width,
    // ...) are varied; a choice moves every realisation the same way, so its shift does not
    // average out over realisations as their noise does (docs/design.md §9.7).
    std::vector<double> sys;
    for (const auto& row : rows)
      if (row.at(std::string(q.key) + "_sys").is_number()) sys.push_back(row.at(std::string(q.key) + "_sys"));
    double sys_mean = sys.empty() ? std::nan("") : 0.0;
    for (double x : sys) sys_mean += x / static_cast<double>(sys.size());
    const json& sem = ensemble[q.key].at("sem");
    ensemble[q.key]["sys"] = opt(sys_mean);
    ensemble[q.key]["total_error"] = sem.is_number() ? opt(std::hypot(sem.get<double>(), sys_mean)) : json(nullptr);
    if (std::string(q.key) == "kappa" || std::string(q.key) == "alpha_W") {
      const bool within = within_factor(ensemble[q.key], factor);
      model_ok = model_ok && within;
      model[q.key] = {{"block_error_over_sd", ensemble[q.key].at("block_error_over_sd")}, {"within", within}};
    }
  }
  // W(z) at every height: reported beside the rule, which the fidelity issue may extend to it.
  const json profile = width_profile_spread(reports, factor);
  int heights_within = 0;
  for (const auto& h : profile) heights_within += h.at("within").get<bool>() ? 1 : 0;
  model["width_heights_within"] = heights_within;
  model["width_heights"] = profile.size();
  model["factor"] = factor;
  model["pass"] = model_ok && members.size() >= 2;
  model["rule"] = "the median over the realisations of each one's statistical error (from its time blocks) lies within "
                  "a factor of the tolerance of the realisations' standard deviation, for kappa and alpha_W";
  const json& first = reports.front();
  return {{"format", "sfsreport-ensemble"},
          {"schema_version", ensemble_schema_version},
          {"title", "sfsreport ensemble: " + first.at("preset_name").get<std::string>() + ", " + std::to_string(members.size()) +
                        " realisations"},
          {"preset_name", first.at("preset_name")},
          {"description", first.at("description")},
          {"geometry", first.at("geometry")},
          {"realisations", rows},
          {"ensemble", ensemble},
          {"width_profile", profile},
          {"error_model", model},
          {"provenance", provenance()}};
}

namespace {

std::string render_ensemble_html(const json& e) {
  json rows = json::array();
  for (const auto& r : e.at("realisations")) {
    json row = {{"index", r.at("index").dump()}, {"seed", r.at("seed").dump()}, {"report", r.at("report")},
                {"checks", r.at("checks_passed").dump() + "/" + r.at("checks_applicable").dump()}};
    for (const auto& q : quantities) row[q.key] = format_stat_sys(r, q.key);
    rows.push_back(row);
  }
  json stats = json::array();
  for (const auto& q : quantities) {
    const auto& s = e.at("ensemble").at(q.key);
    // (Ensembles made before the mean's systematic error was recorded have none: shown as "—".)
    const json combined = {{"mean", s.at("mean")}, {"mean_err", s.at("sem")}, {"mean_sys", s.contains("sys") ? s.at("sys") : json(nullptr)}};
    stats.push_back({{"symbol", q.symbol}, {"mean", format_stat_sys(combined, "mean")},
                     {"total", format_json_value(s.contains("total_error") ? s.at("total_error") : json(nullptr), 2)},
                     {"sd", format_json_value(s.at("sd"), 2)},
                     {"median", format_json_value(s.at("median_block_error"), 2)},
                     {"ratio", format_json_value(s.at("block_error_over_sd"), 2)}});
  }
  json width_rows = json::array();
  for (const auto& h : e.at("width_profile"))
    width_rows.push_back({{"z", format_json_value(h.at("z"), 3)}, {"n", h.at("n").dump()}, {"mean", format_value_error(h, "mean", "sem")},
                          {"sd", format_json_value(h.at("sd"), 2)}, {"median", format_json_value(h.at("median_block_error"), 2)},
                          {"ratio", format_json_value(h.at("block_error_over_sd"), 2)}});
  const auto& m = e.at("error_model");
  const std::string width_summary =
      m.at("width_heights_within").dump() + " of " + m.at("width_heights").dump() +
      " heights have their median block error within a factor " + format_setting(m.at("factor").get<double>()) +
      " of the realisations' standard deviation (shown beside the error model's rule, which is κ's and α_W's).";
  const std::string verdict =
      std::string(m.at("pass").get<bool>() ? "passes" : "fails") + ": the median block error over the realisations' standard deviation is " +
      format_json_value(m.at("kappa").at("block_error_over_sd")) + " for κ and " +
      format_json_value(m.at("alpha_W").at("block_error_over_sd")) + " for α_W (tolerance: within a factor " +
      format_setting(m.at("factor").get<double>()) + " of one)";
  const json view = {{"title", e.at("title")},
                     {"description", e.at("description")},
                     {"version", e.at("provenance").at("version")},
                     {"git_revision", e.at("provenance").at("git_revision")},
                     {"finished", e.at("provenance").at("time")},
                     {"rows", rows},
                     {"stats", stats},
                     {"width_rows", width_rows},
                     {"width_summary", width_summary},
                     {"verdict", verdict},
                     {"verdict_class", m.at("pass").get<bool>() ? "pass" : "fail"}};
  return render_html("ensemble.html.mustache", view);
}

}  // namespace

void ensemble_report_stage(const fs::path& dir, const fs::path& out, const std::vector<EnsembleMember>& members, double factor) {
  const json e = build_ensemble(dir, members, factor);
  const std::string html = render_ensemble_html(e);
  write_text_atomic(out / "ensemble.json", e.dump(2) + "\n");
  write_text_atomic(out / "index.html", html);
  const auto& m = e.at("error_model");
  log::info("ensemble: " + std::to_string(members.size()) + " realisations; error model " +
            (m.at("pass").get<bool>() ? "passes" : "fails") + " (block error / sd: kappa " +
            format_json_value(m.at("kappa").at("block_error_over_sd"), 2) + ", alpha_W " +
            format_json_value(m.at("alpha_W").at("block_error_over_sd"), 2) + ") -> " + (dir / "index.html").string());
}

}  // namespace sfs::report
