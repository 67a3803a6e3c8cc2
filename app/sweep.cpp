#include "app/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "analysis/analyze.hpp"
#include "analysis/mu_of_i.hpp"
#include "core/errors.hpp"
#include "core/json_text.hpp"
#include "core/log.hpp"
#include "core/folder_links.hpp"
#include "core/output_set.hpp"
#include "render/sweep_figures.hpp"
#include "report/report_currency.hpp"
#include "report/sweep_report.hpp"
#include "sim/preset_checks.hpp"

namespace sfs::app {

namespace fs = std::filesystem;
using nlohmann::json;

Variation parse_variation(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
    throw ConfigError("--vary '" + spec + "' must have the form key.path=value1,value2,...");
  Variation v;
  v.key = spec.substr(0, eq);
  std::string item;
  int depth = 0;
  const auto flush = [&] {
    if (item.empty()) throw ConfigError("--vary '" + spec + "' has an empty value");
    v.values.push_back(parse_override_value(item, "--vary '" + spec + "'"));
    item.clear();
  };
  for (const char c : spec.substr(eq + 1)) {
    if (c == '[' || c == '{') ++depth;
    if (c == ']' || c == '}') --depth;
    if (c == ',' && depth == 0) {
      flush();
      continue;
    }
    item += c;
  }
  flush();
  // A value given twice would build two identical members (the fourteenth review's case 92).
  for (std::size_t a = 0; a < v.values.size(); ++a)
    for (std::size_t b = a + 1; b < v.values.size(); ++b)
      if (v.values[a] == v.values[b]) throw ConfigError("--vary '" + spec + "' gives the value " + v.values[a].dump() + " twice");
  return v;
}

namespace {

/// The keys --same-strain scales with the driving rate.
constexpr const char* same_strain_keys[] = {"run.duration", "sampling.t_start", "sampling.t_end", "sampling.every",
                                            "analysis.window_start", "analysis.I_cut", "analysis.I_cut_scan"};

std::string pointer_of(const std::string& dotted) {
  std::string p = "/" + dotted;
  std::replace(p.begin(), p.end(), '.', '/');
  return p;
}

double round_significant(double v) {
  if (v == 0.0 || !std::isfinite(v)) return v;
  std::ostringstream t;
  t << std::setprecision(12) << v;
  return std::stod(t.str());
}

}  // namespace

json at_equal_strain(const json& base, const json& member) {
  const bool linear = base.at("geometry").at("type") == "linear";
  const char* rate_name = linear ? "driving.velocity" : "driving.omega";
  const char* idle_name = linear ? "driving.omega" : "driving.velocity";
  const json::json_pointer rate_key(linear ? "/driving/velocity" : "/driving/omega");
  const json::json_pointer idle_key(linear ? "/driving/omega" : "/driving/velocity");
  if (member.at(idle_key) != base.at(idle_key))
    throw ConfigError(std::string("--same-strain: ") + idle_name + " does not drive a " +
                      (linear ? "linear" : "cylindrical") + " cell; vary " + rate_name);
  // Magnitudes: a reversed drive shears the same way, mirrored.
  const double rate = std::fabs(member.at(rate_key).get<double>());
  const double base_rate = std::fabs(base.at(rate_key).get<double>());
  if (!(rate > 0.0) || !(base_rate > 0.0))
    throw ConfigError(std::string("--same-strain: ") + rate_name + " must be nonzero in the base preset and every member");
  json out = member;
  for (const char* k : same_strain_keys) {
    const json::json_pointer at(pointer_of(k));
    if (member.at(at) != base.at(at))
      throw ConfigError(std::string("--same-strain scales ") + k + " with the driving rate: do not vary or set it per member");
  }
  if (rate == base_rate) return out;
  const double slower = base_rate / rate;  // > 1 for a slower member
  for (const char* k : {"/run/duration", "/sampling/t_start", "/sampling/t_end", "/analysis/window_start"}) {
    const json::json_pointer at(k);
    out[at] = round_significant(base.at(at).get<double>() * base_rate / rate);
  }
  const json::json_pointer every("/sampling/every");
  const double steps = base.at(every).get<double>() * slower;
  if (!(steps < 1e15))
    throw ConfigError(std::string("--same-strain: ") + rate_name + " is so much slower than the base preset's that " +
                      "sampling.every would be " + std::to_string(steps) + " steps");
  // Below one step a faster member samples every step, more often per unit strain.
  out[every] = std::max<std::int64_t>(1, std::llround(steps));
  const json::json_pointer cut("/analysis/I_cut"), scan("/analysis/I_cut_scan");
  out[cut] = round_significant(base.at(cut).get<double>() * rate / base_rate);
  json scaled = json::array();
  for (const auto& v : base.at(scan)) scaled.push_back(round_significant(v.get<double>() * rate / base_rate));
  out[scan] = scaled;
  return out;
}

void run_sweep(const fs::path& dir, const json& base, const std::vector<Variation>& vary, const StageOptions& stage,
               const MemberOptions& o, bool same_strain) {
  if (vary.empty()) throw ConfigError("sweep: give at least one --vary key=value1,value2,...");
  // The grid: the cartesian product, the first --vary varying slowest.
  std::vector<json> combos = {json::object()};
  for (const auto& v : vary) {
    std::vector<json> next;
    for (const auto& c : combos)
      for (const auto& value : v.values) {
        json d = c;
        d[v.key] = value;
        next.push_back(d);
      }
    combos = next;
  }
  std::vector<Member> members;
  std::vector<report::SweepEntry> entries;
  std::vector<render::SweepMember> figure_members;
  for (std::size_t i = 0; i < combos.size(); ++i) {
    json j = base;
    std::string label;
    for (const auto& [k, value] : combos[i].items()) {
      apply_override(j, k + "=" + value.dump());
      label += (label.empty() ? "" : ", ") + k + " = " + value.dump();
    }
    Preset p;
    try {
      p = sim::validated_preset(j);
      if (same_strain) p = sim::validated_preset(at_equal_strain(sim::validated_preset(base).to_json(), p.to_json()));
    } catch (const ConfigError& e) {
      throw ConfigError("sweep member " + std::to_string(i + 1) + " (" + label + "): " + e.what());
    }
    const fs::path folder = "member-" + std::to_string(i + 1);
    members.push_back({folder, p, label});
    json values = combos[i];
    if (same_strain)  // the sweep report lists what --same-strain changed with the rate
      for (const char* k : same_strain_keys) values[k] = p.to_json().at(json::json_pointer(pointer_of(k)));
    entries.push_back({folder, values});
    figure_members.push_back({dir / folder, label});
  }
  log::info("sweep: " + std::to_string(members.size()) + " members");
  // Held while the members' results are read.
  // The figures, sweep.json and index.html, with the presets the members were built from: one
  // set (core/output_set.hpp).
  // Before any member is built: the folders the sweep's set replaces whole (OutputSet::commit).
  // And a user's file in its figures/ (the sweep's stamp lists what it made): before the members
  // are built, and again before the commit.
  const auto refuse_foreign = [&] {
    for (const char* whole : {"figures", ".member-presets"}) refuse_nested_entries(dir / whole);
    refuse_files_not_made_by(RunFolder(dir), report::summary_stage("sweep.json"), dir / "figures");
    refuse_files_not_named(dir / ".member-presets", [](const std::string& n) { return is_member_preset_name(n, "member"); }, "the members' presets (member-K.json)");
  };
  refuse_foreign();
  OutputSet set(dir, "sweep");
  const auto member_locks = build_members(dir, sim::validated_preset(base), members, stage, o, set.staging());
  // The mu(I) law over every member's zone cells.
  std::vector<double> inertial, mu;
  for (const auto& m : members) {
    const auto a = analysis::read_analysis(dir / m.folder / "analysis.h5");
    for (std::size_t k = 0; k < a.cells.fitted.size(); ++k)
      if (a.cells.fitted[k] == 1.0) inertial.push_back(a.cells.inertial[k]), mu.push_back(a.cells.ratio[analysis::mu_eff_ratio][k]);
  }
  const auto law = analysis::fit_mu_of_i(inertial, mu);
  const auto figs = render::render_sweep_figures(set.staging(), figure_members, law, members.front().preset);
  std::vector<report::SweepFigure> figures;
  for (const auto& f : figs) figures.push_back({f.file, f.caption});
  std::vector<std::string> keys;
  for (const auto& v : vary) keys.push_back(v.key);
  if (same_strain)
    for (const char* k : same_strain_keys)
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  report::sweep_report_stage(dir, set.staging(), keys, entries, law, figures);
  refuse_foreign();
  set.commit();
  report::record_summary(dir, "sweep.json");  // what the index checks it against (report/report_currency.hpp)
  log::info("report: " + fs::absolute(dir / "index.html").lexically_normal().string());
}

}  // namespace sfs::app
