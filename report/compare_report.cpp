#include "report/compare_report.hpp"

#include <cmath>
#include <tuple>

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

json read_report(const fs::path& run) {
  return read_current_run_report(run, "report --compare", "; run `sfsreport report " + run.string() + "` first");
}

/// One compared quantity: B - A, the combined error, and the verdict.
json difference(const std::string& quantity, const std::string& symbol, std::optional<double> a, std::optional<double> ea,
                std::optional<double> b, std::optional<double> eb, double sigmas) {
  json row = {{"quantity", quantity}, {"symbol", symbol},
              {"a", a ? json_number(*a) : json(nullptr)}, {"a_err", ea ? json_number(*ea) : json(nullptr)},
              {"b", b ? json_number(*b) : json(nullptr)}, {"b_err", eb ? json_number(*eb) : json(nullptr)},
              {"difference", nullptr}, {"difference_err", nullptr}, {"deviation_sigmas", nullptr}, {"verdict", "not comparable"}};
  if (!a || !b || !std::isfinite(*a) || !std::isfinite(*b)) return row;
  row["difference"] = *b - *a;
  const double e = std::hypot(ea.value_or(0.0), eb.value_or(0.0));
  if (!(e > 0.0) || !std::isfinite(e)) return row;
  const double z = std::fabs(*b - *a) / e;
  row["difference_err"] = e, row["deviation_sigmas"] = z;
  row["verdict"] = z <= sigmas ? "consistent" : "different";
  return row;
}

void differing_keys(const json& a, const json& b, const std::string& prefix, json& out) {
  if (a.is_object() && b.is_object()) {
    json keys = json::object();
    for (const auto& [k, v] : a.items()) keys[k] = true;
    for (const auto& [k, v] : b.items()) keys[k] = true;
    for (const auto& [k, v] : keys.items()) {
      const std::string path = prefix.empty() ? k : prefix + "." + k;
      differing_keys(a.value(k, json(nullptr)), b.value(k, json(nullptr)), path, out);
    }
    return;
  }
  if (a != b) out.push_back({{"key", prefix}, {"a", a.dump()}, {"b", b.dump()}});
}

json run_summary(const json& r, const fs::path& dir) {
  // A folder's name may be any bytes; JSON text is UTF-8 (the name is a label here).
  return {{"folder", utf8_text(fs::absolute(dir).lexically_normal().string())},
          {"preset_name", r.at("preset_name")},
          {"description", r.at("description")},
          {"geometry", r.at("geometry")},
          {"git_revision", r.at("provenance").at("git_revision")},
          {"report_finished", r.at("provenance").at("finished")},
          {"report_sha256", sha256_file(dir / "report.json")}};
}

}  // namespace

// Rate independence as the paper tests it: W(z) of the two runs at every height both
// fitted, equal within analysis.tolerances.width_equal (relative).
json compare_width_profiles(const json& A, const json& B) {
  const double width_tol = A.at("preset").at("analysis").at("tolerances").at("width_equal");
  json heights = json::array();
  double worst = 0.0;
  int within = 0, both = 0;
  for (const auto& ha : A.at("width_profile"))
    for (const auto& hb : B.at("width_profile")) {
      if (std::fabs(ha.at("z").get<double>() - hb.at("z").get<double>()) > 1e-9) continue;
      if (!ha.at("W").is_number() || !hb.at("W").is_number()) continue;
      const double w_a = ha.at("W"), w_b = hb.at("W");
      const double rel = (w_b - w_a) / w_a;
      const double ea = number_at(ha, "W_err").value_or(0.0), eb = number_at(hb, "W_err").value_or(0.0);
      const double rel_err = std::hypot(eb / w_a, w_b * ea / (w_a * w_a));
      ++both;
      within += std::fabs(rel) <= width_tol;
      worst = std::max(worst, std::fabs(rel));
      heights.push_back({{"z", ha.at("z")}, {"a", w_a}, {"a_err", json_number(ea)}, {"b", w_b}, {"b_err", json_number(eb)},
                         {"relative_difference", rel}, {"relative_difference_err", json_number(rel_err)},
                         {"within", std::fabs(rel) <= width_tol}});
    }
  return {{"tolerance", width_tol}, {"heights", heights}, {"compared", both}, {"within", within},
          {"max_relative_difference", both ? json(worst) : json(nullptr)},
          {"equal", both > 0 && within == both}};
}

namespace {

json compare_reports(const json& A, const json& B, const fs::path& run_a, const fs::path& run_b) {
  if (A.at("geometry") != B.at("geometry"))
    throw RuntimeError("report --compare: " + run_a.string() + " is a " + A.at("geometry").get<std::string>() + " cell and " +
                       run_b.string() + " a " + B.at("geometry").get<std::string>() + " one; compare runs of one geometry");
  const double sigmas = A.at("preset").at("analysis").at("tolerances").at("alpha_sigmas");

  json rows = json::array();
  const auto& wa = A.at("width_exponent");
  const auto& wb = B.at("width_exponent");
  // Statistical errors only: the systematic ones come from the analysis's own choices,
  // made alike for both runs, so they largely cancel in a difference.
  const auto we_row = [&](const char* q, const char* sym, const char* key, const char* err) {
    rows.push_back(difference(q, sym, number_at(wa, key), number_at(wa, err), number_at(wb, key), number_at(wb, err), sigmas));
  };
  we_row("curvature of μ_eff, normalised", "κ", "kappa", "kappa_err");
  we_row("width exponent from the stresses", "α", "alpha", "alpha_err");
  we_row("width exponent from the flow", "α_W", "alpha_W", "alpha_W_err");
  // The zone fits of every ratio (the even fit in the linear cell, as the analysis uses).
  const std::string region = A.at("geometry") == "linear" ? "inside_even" : "inside";
  for (const auto& fa : A.at("fits")) {
    if (fa.at("region") != region) continue;
    for (const auto& fb : B.at("fits")) {
      if (fb.at("region") != region || fb.at("ratio") != fa.at("ratio")) continue;
      for (const char* k : {"a", "b", "c"}) {
        if (k == std::string("b") && fa.at("even").get<bool>()) continue;
        const std::string err = std::string(k) + "_err";
        rows.push_back(difference(fa.at("label").get<std::string>() + ": " + k, k, number_at(fa, k), number_at(fa, err),
                                  number_at(fb, k), number_at(fb, err), sigmas));
      }
    }
  }
  // The zone's shape, height by height: its width and its centre (the cylinder's zone moves in
  // with height; a sector and its full cell must put it in the same place).
  for (const auto& ha : A.at("width_profile"))
    for (const auto& hb : B.at("width_profile")) {
      if (std::fabs(ha.at("z").get<double>() - hb.at("z").get<double>()) > 1e-9) continue;
      const std::string at = " at z = " + format_number(ha.at("z").get<double>(), 4) + " d";
      const char* centre = A.at("geometry") == "linear" ? "x_c" : "r_c";
      for (const auto& [key, what, sym] : {std::tuple{"W", "zone width", "W"}, std::tuple{"centre", "zone centre", centre}})
        rows.push_back(difference(what + at, sym, number_at(ha, key), number_at(ha, std::string(key) + "_err"), number_at(hb, key),
                                  number_at(hb, std::string(key) + "_err"), sigmas));
    }
  json checks = json::array();
  for (const auto& ca : A.at("checks"))
    for (const auto& cb : B.at("checks"))
      if (ca.at("name") == cb.at("name"))
        checks.push_back({{"name", ca.at("name")}, {"a", ca.at("value")}, {"a_status", ca.at("status")},
                          {"b", cb.at("value")}, {"b_status", cb.at("status")}, {"tolerance", ca.at("tolerance")}});

  const json width = compare_width_profiles(A, B);

  json preset_diff = json::array();
  differing_keys(A.at("preset"), B.at("preset"), "", preset_diff);

  int consistent = 0, compared = 0;
  for (const auto& r : rows)
    if (r.at("verdict") != "not comparable") ++compared, consistent += r.at("verdict") == "consistent";

  json figures = json::array();
  for (const auto& fa : A.at("figures"))
    for (const auto& fb : B.at("figures"))
      if (fa.at("path") == fb.at("path"))
        figures.push_back({{"file", fs::path(fa.at("path").get<std::string>()).filename().string()},
                           {"caption", fa.at("caption")},
                           {"a", {{"path", "figures/a/" + fs::path(fa.at("path").get<std::string>()).filename().string()},
                                  {"sha256", fa.at("sha256")}, {"width", fa.at("width")}, {"height", fa.at("height")}}},
                           {"b", {{"path", "figures/b/" + fs::path(fb.at("path").get<std::string>()).filename().string()},
                                  {"sha256", fb.at("sha256")}, {"width", fb.at("width")}, {"height", fb.at("height")}}}});

  json prov = provenance();
  return {{"format", "sfsreport-compare"},
          {"schema_version", compare_schema_version},
          {"title", "sfsreport comparison: " + A.at("preset_name").get<std::string>() + " vs " + B.at("preset_name").get<std::string>()},
          {"runs", {{"a", run_summary(A, run_a)}, {"b", run_summary(B, run_b)}}},
          {"tolerance_sigmas", sigmas},
          {"preset_differences", preset_diff},
          {"differences", rows},
          {"summary", {{"compared", compared}, {"consistent", consistent}}},
          {"width_profile", width},
          {"checks", checks},
          {"figures", figures},
          {"provenance", prov}};
}

}  // namespace

namespace {
std::string render_comparison_html(const json& c);
}  // namespace

json build_comparison(const fs::path& run_a, const fs::path& run_b) {
  const json A = read_report(run_a), B = read_report(run_b);
  // Each report is first compared with itself and its page drawn, which reads every key the
  // comparison and its page read: a key missing or of another type is then named with its
  // file. (The geometry is read as text only where the two differ.)
  for (const auto& [r, dir] : {std::pair{&A, &run_a}, std::pair{&B, &run_b}}) {
    try {
      (void)r->at("geometry").get<std::string>();
      (void)render_comparison_html(compare_reports(*r, *r, *dir, *dir));
    } catch (const json::exception& e) {
      throw RuntimeError("report --compare: " + (*dir / "report.json").string() + ": " + json_error_text(e) +
                         " (not a report this sfsreport reads: re-run `sfsreport report --force " + dir->string() + "`)");
    }
  }
  return compare_reports(A, B, run_a, run_b);
}

namespace {


std::string render_comparison_html(const json& c) {
  json rows = json::array();
  for (const auto& r : c.at("differences")) {
    const std::string v = r.at("verdict");
    rows.push_back({{"quantity", r.at("quantity")}, {"a", format_value_error(r, "a", "a_err")}, {"b", format_value_error(r, "b", "b_err")},
                    {"difference", format_value_error(r, "difference", "difference_err")},
                    {"deviation", r.at("deviation_sigmas").is_null() ? "" : format_number(r.at("deviation_sigmas").get<double>(), 2) + " σ"},
                    {"verdict", v}, {"verdict_class", v == "consistent" ? "pass" : v == "different" ? "fail" : "na"}});
  }
  json checks = json::array();
  for (const auto& k : c.at("checks")) {
    const auto verdict = [&](const char* side) { return " (" + k.at(side).get<std::string>() + ")"; };
    checks.push_back({{"name", k.at("name")}, {"a", format_json_value(k.at("a")) + verdict("a_status")},
                      {"b", format_json_value(k.at("b")) + verdict("b_status")}, {"tolerance", format_json_value(k.at("tolerance"))}});
  }
  const auto& wp = c.at("width_profile");
  json heights = json::array();
  for (const auto& h : wp.at("heights"))
    heights.push_back({{"z", format_json_value(h.at("z"), 3)}, {"a", format_value_error(h, "a", "a_err")},
                       {"b", format_value_error(h, "b", "b_err")},
                       {"rel", format_stat_sys(number_at(h, "relative_difference").value() * 100.0,
                                               number_at(h, "relative_difference_err").value_or(0.0) * 100.0, std::nullopt) + " %"},
                       {"verdict", h.at("within").get<bool>() ? "within" : "outside"},
                       {"verdict_class", h.at("within").get<bool>() ? "pass" : "fail"}});
  const std::string width_summary =
      wp.at("compared").get<int>() == 0
          ? "No height was fitted in both runs."
          : std::string(wp.at("equal").get<bool>() ? "W(z) is equal" : "W(z) is not equal") + " within " +
                format_setting(wp.at("tolerance").get<double>() * 100.0) + " % at " + wp.at("within").dump() + " of " +
                wp.at("compared").dump() + " heights fitted in both runs (largest difference " +
                format_number(wp.at("max_relative_difference").get<double>() * 100.0) +
                " %): the paper's test of rate independence when the runs differ only in their driving rate.";
  json figures = json::array();
  for (const auto& f : c.at("figures"))
    figures.push_back({{"caption", f.at("caption")},
                       {"a_path", f.at("a").at("path")}, {"a_width", f.at("a").at("width").dump()}, {"a_height", f.at("a").at("height").dump()},
                       {"b_path", f.at("b").at("path")}, {"b_width", f.at("b").at("width").dump()}, {"b_height", f.at("b").at("height").dump()}});
  const auto& s = c.at("summary");
  const json view = {{"title", c.at("title")},
                     {"version", c.at("provenance").at("version")},
                     {"git_revision", c.at("provenance").at("git_revision")},
                     {"finished", c.at("provenance").at("time")},
                     {"a", c.at("runs").at("a")},
                     {"b", c.at("runs").at("b")},
                     {"sigmas", format_json_value(c.at("tolerance_sigmas"))},
                     {"summary", s.at("consistent").dump() + " of " + s.at("compared").dump() + " compared quantities agree within " +
                                     format_json_value(c.at("tolerance_sigmas")) + " combined errors"},
                     {"has_preset_differences", !c.at("preset_differences").empty()},
                     {"preset_differences", c.at("preset_differences")},
                     {"rows", rows},
                     {"width_summary", width_summary},
                     {"heights", heights},
                     {"checks", checks},
                     {"figures", figures}};
  return render_html("compare.html.mustache", view);
}

}  // namespace

std::string compare_stage(const fs::path& run_a, const fs::path& run_b, const fs::path& out) {
  const json c = build_comparison(run_a, run_b);
  const std::string html = render_comparison_html(c);
  // The figures are copied (atomically, each) before the pages that link them.
  for (const auto& f : c.at("figures"))
    for (const auto* side : {"a", "b"}) {
      const fs::path src = (std::string(side) == "a" ? run_a : run_b) / "figures" / f.at("file").get<std::string>();
      const fs::path dst = out / f.at(side).at("path").get<std::string>();
      fs::create_directories(dst.parent_path());
      write_text_atomic(dst, read_text(src));
      if (sha256_file(dst) != f.at(side).at("sha256"))
        throw RuntimeError("report --compare: " + src.string() + " changed since its report was made (re-run `sfsreport report --force`)");
    }
  write_text_atomic(out / "compare.json", c.dump(2) + "\n");
  write_text_atomic(out / "index.html", html);
  return c.at("summary").at("consistent").dump() + " of " + c.at("summary").at("compared").dump() + " quantities consistent";
}

}  // namespace sfs::report
