#include "report/run_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>

#include "analysis/analyze.hpp"
#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/fields.hpp"
#include "core/json_text.hpp"
#include "core/log.hpp"
#include "core/preset_notes.hpp"
#include "core/provenance.hpp"
#include "core/sha256.hpp"
#include "report/departures.hpp"
#include "report/format.hpp"
#include "report/paper_comparison.hpp"
#include "report/schema_check.hpp"

namespace sfs::report {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

/// o[key] when it is a string, else fallback (o is an object: the readers check).
std::string text_at(const json& o, const char* key, const std::string& fallback) {
  return o.contains(key) && o.at(key).is_string() ? o.at(key).get<std::string>() : fallback;
}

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
    m = parse_tool_json(read_text(path), "report: " + path.string());
  } catch (const json::exception& e) {
    throw RuntimeError("report: " + path.string() + " is not valid JSON: " + json_error_text(e));
  }
  // The shape the report reads, so that no entry of another shape reaches it.
  const auto entries = [&](const char* key) {
    if (!m.contains(key)) return std::string(key) != "figures";
    if (!m.at(key).is_array()) return false;
    for (const auto& e : m.at(key))
      if (!e.is_object() || (e.contains("caption") && !e.at("caption").is_string())) return false;
    return true;
  };
  if (!m.is_object() || m.value("format", json()) != "sfsreport-figures" || m.value("schema_version", json()) != 2 ||
      !entries("figures") || !entries("data_files") || (m.contains("provenance") && !m.at("provenance").is_object()))
    throw RuntimeError("report: " + path.string() + " is not an sfsreport figure manifest of schema 2 (re-run `sfsreport render --force`)");
  return m;
}

/// A figure or data file named in the manifest: a plain name inside figures/ (no folders,
/// no "..", not absolute, no link leading out), present, and with the hash its render
/// recorded. A report with a dead link, a file from outside the run folder, or a figure of
/// another render is not made.
json file_entry(const RunFolder& run, const json& e) {
  const std::string rel = e.is_object() && e.contains("file") && e.at("file").is_string() ? e.at("file").get<std::string>() : "";
  const fs::path name(rel);
  if (rel.empty() || name.is_absolute() || name.has_parent_path() || rel == "." || rel == ".." ||
      rel.find_first_of("/\\") != std::string::npos)
    throw RuntimeError("report: figures/manifest.json names '" + rel + "', which is not a plain file name inside figures/");
  const fs::path path = run.figures() / name;
  std::error_code ec;
  if (fs::is_symlink(path, ec) || !fs::is_regular_file(path, ec))
    throw RuntimeError("report: figure " + path.string() + " listed in figures/manifest.json is missing or not a plain file (re-run `sfsreport render --force`)");
  const fs::path real = fs::canonical(path, ec), root = fs::canonical(run.figures(), ec);
  if (ec || real.parent_path() != root)
    throw RuntimeError("report: figure " + path.string() + " does not lie inside " + run.figures().string());
  const std::string hash = sha256_file(path);
  if (!e.contains("sha256") || e.at("sha256") != hash)
    throw RuntimeError("report: " + path.string() + " is not the file its render made (its SHA-256 differs from "
                       "figures/manifest.json: an interrupted render?); re-run `sfsreport render --force`");
  return {{"path", "figures/" + rel}, {"sha256", hash}, {"bytes", fs::file_size(path)}};
}

/// The folder's files must belong together: the figures of this analysis, the analysis of
/// these fields, made with the preset's analysis settings.
void check_inputs_belong(const RunFolder& run, const Preset& p, const analysis::AnalysisFile& a, const json& manifest) {
  const json& mp = manifest.value("provenance", json::object());
  const std::string fields_hash = sha256_file(run.fields()), analysis_hash = sha256_file(run.analysis());
  if (a.provenance.value("fields_sha256", std::string()) != fields_hash)
    throw RuntimeError("report: " + run.analysis().string() + " was made from another fields.h5; re-run `sfsreport analyze`");
  if (text_at(mp, "analysis_sha256", "") != analysis_hash || text_at(mp, "fields_sha256", "") != fields_hash)
    throw RuntimeError("report: the figures were drawn from another analysis.h5 or fields.h5; re-run `sfsreport render`");
  const auto diff = differing_keys(a.provenance.value("analysis_settings", json::object()), p.to_json()["analysis"]);
  if (!diff.empty()) {
    std::string keys;
    for (const auto& k : diff) keys += (keys.empty() ? "" : ", ") + ("analysis." + k);
    throw RuntimeError("report: " + run.analysis().string() + " was made with other analysis settings than the preset's (" + keys +
                       "); re-run `sfsreport analyze`");
  }
}

double room_to_side_wall(const json& sz, const Preset& p) {
  // Measured from the zone's fitted centre at mid-height, not from the split: in the
  // cylinder the zone moves inward with height. There the axis cuts the erf off as a wall
  // would (omega(r) cannot continue past r = 0), and so does an inner wall, so the room is
  // to the nearer of the outer wall and the inner wall (or the axis).
  const auto centre = number_at(sz, "centre_mid");
  if (p.geometry.type == GeometryType::linear) return 0.5 * p.geometry.linear.width_x - (centre ? std::fabs(*centre) : 0.0);
  const auto& g = p.geometry.cylindrical;
  const double c = centre ? *centre : g.split_radius;
  return std::min(g.outer_radius - c, c - g.inner_radius);
}

}  // namespace

json read_run_report(const fs::path& path, const std::string& who, const std::string& missing_hint) {
  if (!fs::exists(path)) throw RuntimeError(who + ": " + path.string() + " is missing" + missing_hint);
  json r;
  try {
    r = parse_tool_json(read_text(path), who + ": " + path.string());
  } catch (const json::exception& e) {
    throw RuntimeError(who + ": " + path.string() + " is not valid JSON: " + json_error_text(e));
  }
  if (!r.is_object() || string_value(r, "format") != "sfsreport-report")
    throw RuntimeError(who + ": " + path.string() + " is not an sfsreport report");
  if (r.value("schema_version", json()) != report_schema_version)
    throw RuntimeError(who + ": " + path.string() + " has schema version " + r.value("schema_version", json(0)).dump() +
                       ", this sfsreport reads " + std::to_string(report_schema_version) + " (re-run `sfsreport report --force`)");
  // Its whole shape before any of it is read: a departure is named by its key.
  if (const std::string departure = schema_departure(r, "report.schema.json"); !departure.empty())
    throw RuntimeError(who + ": " + path.string() + " does not have the shape sfsreport writes, at " + departure +
                       " (edited by hand? re-run `sfsreport report --force " + path.parent_path().string() + "`)");
  return r;
}

json shear_zone_check(const json& sz, const Preset& p) {
  const double room = std::max(0.0, room_to_side_wall(sz, p));
  const std::string rule =
      "10-90 % span of the erf profile at mid-height >= tolerance [d], and W below half the room between its centre and the side "
      "wall (in the cylinder: or the inner wall, or the axis where there is none)";
  json c = {{"name", "shear_zone_developed"}, {"tolerance", 2.0}, {"rule", rule}, {"source", "report"},
            {"value_err", nullptr}, {"value_sys", nullptr}, {"decisive", nullptr}};
  const auto span = number_at(sz, "span_10_90"), w = number_at(sz, "width_mid");
  if (!span || !w) {
    c["value"] = nullptr, c["pass"] = false, c["status"] = "fail";
    c["reason"] = "no height could be fitted";
    return c;
  }
  // Developed: wider than a couple of grains (a resolved profile, not a slip plane) and
  // still clear of the side walls (the erf is not cut off).
  const bool resolved = *span >= 2.0, clear = *w < 0.5 * room;
  c["value"] = *span, c["pass"] = resolved && clear, c["status"] = resolved && clear ? "pass" : "fail";
  // The span and W with their statistical errors where there are some; the room (from the
  // fitted centre) to three significant digits.
  const auto with_error = [&](double v, const char* err) {
    const auto e = number_at(sz, err);
    return e ? format_with_error(v, *e) : format_number(v);
  };
  if (!resolved)
    c["reason"] = "the profile at mid-height spans " + with_error(*span, "span_10_90_err") + " d, a slip plane rather than a zone";
  else if (room <= 0.0)
    c["reason"] = "the zone's fitted centre at mid-height lies outside the cell";
  else if (!clear)
    c["reason"] = "W at mid-height, " + with_error(*w, "width_mid_err") + " d, is above half the " + format_number(room) +
                  " d between the zone's centre and the nearer wall (or the axis): the profile is cut off";
  if (const auto y = number_at(sz, "span_10_90_sys"); y) c["value_sys"] = *y;
  // Decisive as to the condition that decides it: the span against 2 d while the profile is
  // resolved and clear or unresolved; W against half the room when the room decides.
  if (resolved && !clear) {
    if (const auto e = number_at(sz, "width_mid_err"); e) c["decisive"] = std::fabs(*w - 0.5 * room) > 2.0 * *e;
    if (const auto e = number_at(sz, "span_10_90_err"); e) c["value_err"] = *e;
  } else if (const auto e = number_at(sz, "span_10_90_err"); e) {
    c["value_err"] = *e, c["decisive"] = std::fabs(*span - 2.0) > 2.0 * *e;
  }
  return c;
}

namespace {

json run_statistics(const Fields& f, const Preset& p) {
  const json& prov = f.provenance;
  const json run = prov.is_object() && prov.contains("run") && prov.at("run").is_object() ? prov.at("run") : json::object();
  const auto num = [&](const char* k) { return run.contains(k) && run.at(k).is_number() ? run.at(k) : json(nullptr); };
  json out = {{"engine", string_value(prov, "engine", "unknown")},
              {"grains", num("grains")},
              {"wall_grains", num("wall_grains")},
              {"settle_steps", num("settle_steps")},
              {"settle_time", num("settle_time")},
              {"drive_steps", num("drive_steps")},
              {"drive_time", num("drive_time")},
              {"wall_seconds", num("wall_seconds")},
              {"grain_steps_per_second", num("grain_steps_per_second")},
              {"resumed", run.contains("resumed") && run.at("resumed").is_boolean() ? run.at("resumed") : json(false)},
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
  const auto& labels = analysis::ratio_labels;
  json rows = json::array();
  for (int r = 0; r < 5; ++r) {
    const auto& per = fits.at(analysis::ratio_names[r]);
    for (const char* region : {"inside", "inside_even", "outside"}) {
      if (!per.contains(region)) continue;
      const auto& f = per.at(region);
      json row = {{"ratio", analysis::ratio_names[r]}, {"label", labels[r]}, {"region", region}};
      for (const char* k : {"a", "a_err", "a_sys", "b", "b_err", "b_sys", "c", "c_err", "c_sys", "r2"})
        row[k] = f.contains(k) && f.at(k).is_number() ? json_number(f.at(k).get<double>()) : json(nullptr);
      if (f.at("even").get<bool>()) row["b"] = 0.0, row["b_err"] = nullptr, row["b_sys"] = nullptr;
      row["n"] = f.at("n"), row["ok"] = f.at("ok"), row["even"] = f.at("even");
      rows.push_back(row);
    }
  }
  return rows;
}


/// value ± stat ± sys of o[k], as the comparison table writes it.
std::string stat_sys(const json& o, const std::string& k) {
  return format_stat_sys(number_at(o, k), number_at(o, k + "_err"), number_at(o, k + "_sys"));
}

/// A number's statistical and systematic errors in quadrature (a missing one counts as 0).
double combined_error(const json& o, const std::string& k) {
  return std::hypot(number_at(o, k + "_err").value_or(0.0), number_at(o, k + "_sys").value_or(0.0));
}

/// The paper's findings on the form of the stress (its Fig. 2 in the linear cell, Fig. 4 in the
/// cylinder), as this run measures them with both errors: sigma12/sigma33 and sigma13/sigma33
/// about zero, sigma22/sigma33 about one, P'/P and mu_eff varying over the zone.
std::string sfs_form_findings(const json& s) {
  const auto check = [&](const char* name) -> const json* {
    for (const auto& c : s.at("checks"))
      if (c.at("name") == name) return &c;
    return nullptr;
  };
  const json* c12 = check("sigma12_over_sigma33_zero");
  const json* c13 = check("sigma13_over_sigma33_zero");
  const json* c22 = check("sigma22_over_sigma33_one");
  if (!c12 || !c13 || !c22 || !c12->at("value").is_number()) return "";
  const auto verdict = [](const json& c) { return c.at("status") == "pass" ? "passes" : "fails"; };
  // A variation is shown when it is more than two combined errors from none.
  const auto varies = [&](const json& o) {
    const auto v = number_at(o, "variation");
    if (!v) return std::string("could not be measured");
    const double e = combined_error(o, "variation");
    return "is " + stat_sys(o, "variation") + " of its largest value, " +
           (e > 0.0 && *v > 2.0 * e ? std::string("more") : std::string("not more")) + " than two combined errors from none";
  };
  const bool linear = s.at("geometry") == "linear";
  return std::string("The paper's Fig. ") + (linear ? "2" : "4") + " findings, as this run measures them (value ± statistical ± "
         "systematic): the rms of σ12/σ33 over the zone is " + stat_sys(*c12, "value") + " (" + verdict(*c12) +
         " its ≈ 0 check), of σ13/σ33 " + stat_sys(*c13, "value") + " (" + verdict(*c13) + "), and of σ22/σ33 − 1 " +
         stat_sys(*c22, "value") + " (" + verdict(*c22) + "); P′/P at θ = 0 is " + stat_sys(s.at("p_prime_over_p"), "at_theta_0") +
         ", and its variation over the zone " + varies(s.at("p_prime_over_p")) + "; μ_eff's variation over the zone " +
         varies(s.at("mu_eff")) + ".";
}

/// Whether mu_eff drifts with height at fixed theta (the fit with a height term, fits.hpp),
/// and in the linear cell kappa with that drift fitted beside the paper's whole-zone quadratic.
std::string height_drift_note(const json& s) {
  const json& mu = s.at("mu_eff");
  const auto g = number_at(mu, "height_slope");
  if (!g) return "";
  const double e = combined_error(mu, "height_slope");
  std::string note = "At fixed θ, μ_eff drifts with height by " + stat_sys(mu, "height_slope") + " per d";
  if (e > 0.0) {
    const double gap = std::fabs(*g) / e;
    char sigmas[32];
    std::snprintf(sigmas, sizeof sigmas, "%.1f", gap);
    note += std::string(", ") + sigmas + " combined errors from none (" +
            (gap > 2.0 ? "a drift the data resolve" : "no drift the data resolve") + ").";
  } else {
    note += " (no error to weigh it against).";
  }
  const json& we = s.at("width_exponent");
  if (s.at("geometry") == "linear" && number_at(we, "kappa_fixed_height"))
    note += " The paper's quadratic over the whole zone reads such a drift as curvature, because |θ| falls as the zone "
            "widens upward; with the drift fitted beside it, κ = " + stat_sys(we, "kappa_fixed_height") + " and α = 1/(1 + κ) = " +
            stat_sys(we, "alpha_fixed_height") + ", against α_W by " + stat_sys(we, "alpha_fixed_height_minus_alpha_W") +
            " (the comparison with the paper keeps the paper's own estimator).";
  return note;
}

/// W(z) at every fitted height, with its errors (heights the erf fit did not take are left out).
json width_profile(const json& s) {
  json out = json::array();
  for (const auto& h : s.at("width_profile"))
    if (h.at("W").is_number()) {
      json row = {{"z", h.at("z")}, {"W", h.at("W")}};
      for (const char* k : {"W_err", "W_sys", "centre", "centre_err", "centre_sys"})
        row[k] = h.contains(k) ? h.at(k) : json(nullptr);
      out.push_back(row);
    }
  return out;
}

/// Results that change how the comparison reads, stated beside the departures.
json flow_notes(const Preset& p, const json& s) {
  json notes = json::array();
  // The preset's notes with this run's values; a note written for another value is left out
  // and said to be (core/preset_notes.hpp).
  const RenderedNotes own = render_notes(p.notes, p.to_json());
  for (const auto& n : own.notes) notes.push_back(n);
  if (!own.left_out.empty()) {
    std::string list;
    for (const auto& l : own.left_out) list += (list.empty() ? "" : "; ") + l;
    notes.push_back(std::to_string(own.left_out.size()) + (own.left_out.size() == 1 ? " of the preset's notes was" : " of the preset's notes were") +
                    " left out: written for " + list + ".");
  }
  if (const std::string changed = changes_from_bundled_note(p); !changed.empty()) notes.push_back(changed);
  if (s.at("errors").at("source") == "cells")
    notes.push_back("The error bars of this run come from the scatter of the cells about the fits, which treats "
                    "neighbouring cells as independent and understates the errors: its fields.h5 has no time blocks "
                    "(schema 1, or sampling.blocks = 1). Re-run simulate (or lammps import) for errors from time blocks.");
  const auto& c = s.at("cells");
  const int valid = c.at("valid"), zone = c.at("zone");
  if (valid > 0 && zone == valid)
    notes.push_back("Every analysed cell has I > I_cut: the whole cross-section is fluidized, so there are no "
                    "'outside' points to contrast with the zone (the paper's runs have a quasi-static outer region).");
  if (zone == 0) notes.push_back("No cell has I > I_cut: the fluidized zone is empty and the zone fits are missing.");
  if (c.at("undetermined").get<int>() > 0)
    notes.push_back(std::to_string(c.at("undetermined").get<int>()) +
                    " zone cells leave the fits: their flow gradient is within analysis.gradient_snr of its block error, "
                    "so their SFS basis is undetermined.");
  const auto& ex = s.at("mu_eff_explained_by");
  const auto& in = ex.at("interior");
  if (in.at("theta").is_number() && in.at("inertial_number").is_number()) {
    // The difference of the two R^2 with its own error (it keeps their correlation),
    // statistical and systematic together.
    const double diff = number_at(ex, "interior_theta_minus_inertial").value_or(0.0);
    const double e = combined_error(ex, "interior_theta_minus_inertial");
    const double gap = e > 0 ? diff / e : 0.0;
    std::string what = gap > 2.0    ? "μ_eff follows the sheet angle θ more closely than the inertial number, as in the paper's quasi-static flows"
                       : gap < -2.0 ? "μ_eff follows the inertial number more closely than θ: a rate-dependent, μ(I)-like flow, unlike the paper's"
                                    : "neither θ nor the inertial number explains μ_eff decisively better than the other";
    notes.push_back("Over the zone's interior (" + std::to_string(in.at("cells").get<int>()) + " cells), the R² of quadratic fits of μ_eff is " +
                    format_stat_sys(in, "theta") + " against θ and " + format_stat_sys(in, "inertial_number") +
                    " against log I: " + what + ". Whether the flow is quasi-static is the paper's own test, rate "
                    "independence: the same cell at another driving rate gives the same W(z) (sfsreport report --compare).");
  }
  if (const std::string d = height_drift_note(s); !d.empty()) notes.push_back(d);
  if (s.at("geometry") == "cylindrical")
    notes.push_back("In the cylindrical cell the paper expects the SFS form (σ12, σ13 ≈ 0, σ22 ≈ σ33) but no law of "
                    "μ_eff in θ alone and no relation between μ_eff(θ) and the width: the α checks read 'not applicable'.");
  if (const std::string f = sfs_form_findings(s); !f.empty()) notes.push_back(f);
  for (const auto& w : s.at("time_axis").at("warnings")) notes.push_back(w);
  return notes;
}

}  // namespace

CheckTally tally_checks(const json& checks) {
  CheckTally t;
  for (const auto& c : checks)
    if (c.at("status") != "not applicable") ++t.applicable, t.passed += c.at("status") == "pass";
  return t;
}

std::string changes_from_bundled_note(const Preset& p) {
  // The bundled file itself, never a file of that name in the working folder.
  const fs::path bundled_file = fs::path(presets_dir()) / (p.name + ".json");
  std::error_code ec;
  if (p.name.empty() || p.name.find('/') != std::string::npos || !fs::is_regular_file(bundled_file, ec)) return "";
  json bundled;
  try {
    bundled = parse_preset(load_preset_json(bundled_file.string(), {})).to_json();
  } catch (const std::exception&) {
    return "";  // a bundled file that no longer parses says nothing about this run
  }
  json mine = p.to_json();
  // Prose, and the seed (realisations differ by it; no prose quotes it).
  for (json* j : {&mine, &bundled})
    for (const char* k : {"name", "description", "notes", "seed"}) j->erase(k);
  const auto keys = differing_keys(mine, bundled);
  if (keys.empty()) return "";
  std::string list;
  for (const auto& k : keys) {
    std::string pointer = "/" + k;
    std::replace(pointer.begin(), pointer.end(), '.', '/');
    const json::json_pointer at(pointer);  // both sides are effective presets: every key is present
    list += (list.empty() ? "" : ", ") + k + " = " + mine.at(at).dump() + " (bundled: " + bundled.at(at).dump() + ")";
  }
  return "This run's preset differs from the bundled preset '" + p.name + "' of this build: " + list +
         ". The preset's description was written for the bundled settings and may quote a value that differs "
         "here; its notes quote this run's values, or are left out where they were written for another.";
}

namespace {

json report_of(const Preset& p, const RunFolder& run);

}  // namespace

json build_report(const Preset& p, const RunFolder& run) {
  // Every JSON the report reads but one is checked for its shape where it is read (the
  // manifest, fields.h5's provenance): what is left to throw is analysis.h5's summary.
  try {
    return report_of(p, run);
  } catch (const json::exception& e) {
    throw RuntimeError("report: the summary in " + run.analysis().string() + " is not one this sfsreport reads (" +
                       json_error_text(e) + "); re-run `sfsreport analyze --force " + run.dir().string() + "`");
  }
}

namespace {

json report_of(const Preset& p, const RunFolder& run) {
  if (!fs::exists(run.fields()))
    throw RuntimeError("report: " + run.fields().string() + " is missing; run `sfsreport simulate` (or `lammps import`) first");
  if (!fs::exists(run.analysis()))
    throw RuntimeError("report: " + run.analysis().string() + " is missing; run `sfsreport analyze " + run.dir().string() + "` first");
  const Fields f = analysis::analysed_window(read_fields(run.fields()), p);
  const analysis::AnalysisFile a = analysis::read_analysis(run.analysis());
  // The figures as render drew them: a manifest or figure edited since (a hand-emptied list
  // of figures would make a page without them) is refused, named.
  const auto edited = changed_outputs(run, "render", {run.figures()});
  if (!edited.empty())
    throw RuntimeError("report: " + (run.dir() / edited.front()).string() + " is not as render made it" +
                       (edited.size() > 1 ? " (and " + std::to_string(edited.size() - 1) + " more)" : std::string()) +
                       "; re-run `sfsreport render " + run.dir().string() + " --force`");
  const json manifest = read_manifest(run);
  check_inputs_belong(run, p, a, manifest);
  const json& s = a.summary;

  json checks = json::array();
  for (auto c : s.at("checks")) {
    c["source"] = "analysis";
    checks.push_back(c);
  }
  json zone_shape = s.at("shear_zone");
  zone_shape["heights_fitted"] = a.width.z.size();
  checks.push_back(shear_zone_check(zone_shape, p));

  json comparison = json::array();
  for (const auto& r : compare_with_paper(s, p.analysis.tolerances.alpha_sigmas)) comparison.push_back(to_json(r));

  json departures = json::array();
  for (const auto& d : departures_from_paper(p))
    departures.push_back({{"key", d.key}, {"ours", d.ours}, {"paper", d.paper}, {"effect", d.effect}});

  json figures = json::array();
  for (const auto& e : manifest.at("figures")) {
    auto entry = file_entry(run, e);
    const auto [w, h] = png_size(run.figures() / e.at("file").get<std::string>());
    entry["caption"] = string_value(e, "caption");
    entry["width"] = w, entry["height"] = h;
    figures.push_back(entry);
  }
  json data_files = json::array();
  for (const auto& d : manifest.value("data_files", json::array())) data_files.push_back(file_entry(run, d));

  const json& render_prov = manifest.value("provenance", json::object());
  json prov = provenance();
  prov["vtk_version"] = text_at(render_prov, "vtk_version", "unknown");
  prov["gl_backend"] = text_at(render_prov, "gl_backend", "unknown");
  prov["started"] = text_at(f.provenance, "started", text_at(f.provenance, "time", "unknown"));
  prov["finished"] = prov.at("time");
  prov["seeds"] = {{"preset", p.seed}};
  if (f.provenance.contains("seed")) prov["seeds"]["simulation"] = f.provenance.at("seed");
  prov["stages"] = {{"simulate", f.provenance}, {"analyze", a.provenance}, {"render", render_prov}};

  json we = s.at("width_exponent");
  we.erase("paper");
  json colin = s.at("colinearity_rms_rad");
  for (auto& [k, v] : colin.items())
    if (v.is_number()) v = v.get<double>() * 180.0 / std::numbers::pi;

  return {{"format", "sfsreport-report"},
          {"schema_version", report_schema_version},
          {"title", "sfsreport: " + p.name},
          {"preset_name", p.name},
          {"description", p.description},
          {"geometry", s.at("geometry")},
          {"notes", flow_notes(p, s)},
          {"departures", departures},
          {"errors", s.at("errors")},
          {"paper_comparison", comparison},
          {"width_exponent", we},
          {"mu_eff", s.at("mu_eff")},
          {"p_prime_over_p", s.at("p_prime_over_p")},
          {"shear_zone", zone_shape},
          {"width_profile", width_profile(s)},
          {"zone",
           {{"I_cut", p.analysis.I_cut},
            {"cells", s.at("cells")},
            {"I_cut_scan", s.at("I_cut_scan")},
            {"colinearity_rms_deg", colin},
            {"mu_eff_explained_by", s.at("mu_eff_explained_by")}}},
          {"noise", s.at("noise")},
          {"zone_mean", s.at("zone_mean")},
          {"systematics", s.at("systematics").at("sources")},
          {"time_axis", s.at("time_axis")},
          {"fits", fit_table(s.at("fits"))},
          {"checks", checks},
          {"run", run_statistics(f, p)},
          {"provenance", prov},
          {"figures", figures},
          {"data_files", data_files},
          {"preset", p.to_json()}};
}

}  // namespace

void report_stage(const Preset& p, const RunFolder& run, const fs::path& out) {
  const json report = build_report(p, run);
  const std::string html = render_report_html(report);
  write_text_atomic(out / "report.json", report.dump(2) + "\n");
  write_text_atomic(out / "index.html", html);
  const CheckTally checks = tally_checks(report.at("checks"));
  log::info("report: " + std::to_string(report.at("figures").size()) + " figures, " + std::to_string(checks.passed) + "/" +
            std::to_string(checks.applicable) + " checks pass -> " + run.index_html().string());
}

}  // namespace sfs::report
