#include "analysis/analyze.hpp"

#include <H5Cpp.h>
#include <algorithm>
#include <cmath>

#include "analysis/block_memory.hpp"
#include "analysis/checks.hpp"
#include "analysis/resampling.hpp"
#include "analysis/systematics.hpp"
#include "analysis/time_axis.hpp"
#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/h5_util.hpp"
#include "core/json_text.hpp"
#include "core/log.hpp"
#include "core/paper.hpp"
#include "core/prose_numbers.hpp"
#include "core/provenance.hpp"
#include "core/sha256.hpp"
#include "core/units.hpp"

namespace sfs::analysis {

using nlohmann::json;

const std::vector<std::string>& map_names() {
  static const std::vector<std::string> names = {"theta",       "gamma_dot",   "pressure",    "inertial_number",
                                                 "sigma33",     "colinearity", "ratio_s11",   "ratio_s12",
                                                 "ratio_s13",   "ratio_s22",   "ratio_s23"};
  return names;
}

const std::vector<double>& map_of(const CellMaps& c, const std::string& name) {
  if (name == "theta") return c.theta;
  if (name == "gamma_dot") return c.gamma_dot;
  if (name == "pressure") return c.pressure;
  if (name == "inertial_number") return c.inertial;
  if (name == "sigma33") return c.sigma33;
  if (name == "colinearity") return c.colinearity;
  for (int r = 0; r < 5; ++r)
    if (name == std::string("ratio_") + ratio_names[r]) return c.ratio[r];
  throw RuntimeError("no cell map named '" + name + "'");
}

namespace {

double median_of(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

/// Per-cell errors of every map from replicate passes.
std::map<std::string, std::vector<double>> map_errors(const std::vector<Estimate>& reps) {
  std::map<std::string, std::vector<double>> out;
  for (const auto& name : map_names()) {
    std::vector<const std::vector<double>*> r;
    for (const auto& e : reps) r.push_back(&map_of(e.cells, name));
    out[name] = jackknife_map(r);
  }
  return out;
}

/// Per-cell errors of each ratio for the fits' weights (cells without one get the median)
/// and the cells whose basis is undetermined.
PassInputs pass_inputs(const Estimate& first, const std::map<std::string, std::vector<double>>& err, const Preset& p) {
  PassInputs in;
  const std::size_t n = first.cells.valid.size();
  for (int r = 0; r < 5; ++r) {
    std::vector<double> e = err.at(std::string("ratio_") + ratio_names[r]);
    const double fallback = median_of(e);
    for (auto& x : e)
      if (!std::isfinite(x)) x = std::isfinite(fallback) ? fallback : 0.0;
    in.errors[static_cast<std::size_t>(r)] = std::move(e);
  }
  in.undetermined.assign(n, 0);
  const auto& ge = err.at("gamma_dot");
  for (std::size_t k = 0; k < n; ++k)
    if (first.cells.valid[k] == 1.0 && std::isfinite(ge[k]))
      in.undetermined[k] = first.cells.gamma_dot[k] < p.analysis.gradient_snr * ge[k];
  return in;
}

/// Per-cell standard errors of the fields from the block means (sample-weighted).
std::map<std::string, CellArray> field_errors(const Fields& f) {
  std::map<std::string, CellArray> out;
  const std::size_t K = f.blocks.size();
  if (K < 2) return out;
  for (const auto& [name, whole] : f.arrays) {
    if (name == "grain_samples" || name == "contacts") continue;
    CellArray e(whole.nz(), whole.nx(), whole.ncomp());
    for (std::size_t i = 0; i < e.values().size(); ++i) {
      double m = 0;
      for (const auto& b : f.blocks) m += b.at(name).values()[i];
      m /= static_cast<double>(K);
      double s2 = 0;
      for (const auto& b : f.blocks) s2 += (b.at(name).values()[i] - m) * (b.at(name).values()[i] - m);
      e.values()[i] = std::sqrt(s2 / (static_cast<double>(K) * static_cast<double>(K - 1)));
    }
    out.emplace(name, std::move(e));
  }
  return out;
}

/// Beside every value without a statistical error from blocks, its fit error (cells independent).
void errors_from_fits(json& j) {
  if (j.is_array()) {
    for (auto& x : j) errors_from_fits(x);
    return;
  }
  if (!j.is_object()) return;
  json add = json::object();
  for (auto& [k, v] : j.items()) {
    if (v.is_structured()) {
      errors_from_fits(v);
    } else if ((v.is_number() || v.is_null()) && !not_an_estimate(k)) {
      const auto fe = j.find(k + "_fit_err");
      add[k + "_err"] = fe != j.end() && v.is_number() ? *fe : json(nullptr);
    }
  }
  for (auto& [k, v] : add.items()) j[k] = v;
}

/// The fits' weights and undetermined cells of a window from its leave-one-block-out
/// resamples `loo` (none: unweighted, every basis determined).
PassInputs fit_inputs(const Fields& f, const std::vector<Fields>& loo, const Preset& p) {
  if (loo.empty()) return {};
  const Estimate first = estimate(f, p);
  std::vector<Estimate> reps;
  for (const auto& g : loo) reps.push_back(estimate(g, p));
  return pass_inputs(first, map_errors(reps), p);
}

/// The numbers of the flow's profile, by JSON pointer in the summary: W(z) and the zone's
/// centre at every height, the zone at mid-height, alpha_W and its prefactor.
bool flow_profile_number(const std::string& k) {
  return k.starts_with("/width_profile/") || k.starts_with("/shear_zone/") || k == "/width_exponent/alpha_W" ||
         k == "/width_exponent/alpha_W_prefactor";
}

/// Which error dominates each headline number (the budget's headlines and W at mid-height):
/// its statistical error and the estimate that gave it, its systematic error and the source
/// with the largest half-range, and the larger of the two.
json dominant_errors(const json& values, const std::map<std::string, std::string>& stat_source, const json& sources, bool blocks) {
  std::vector<std::string> numbers = budget_headlines();
  numbers.emplace_back("/shear_zone/width_mid");
  json out = json::array();
  for (const auto& k : numbers) {
    const auto ptr = json::json_pointer(k);
    const auto parent = ptr.parent_pointer();
    const std::string leaf = k.substr(k.rfind('/') + 1);
    if (!values.contains(parent)) continue;
    const json& o = values.at(parent);
    const auto num = [&](const std::string& key) { return o.contains(key) && o.at(key).is_number() ? o.at(key).get<double>() : NAN; };
    const double stat = num(leaf + "_err"), sys = num(leaf + "_sys");
    std::string largest;
    double largest_half = 0;
    for (const auto& [name, src] : sources.items())
      if (src.contains("half_range") && src.at("half_range").contains(leaf) && src.at("half_range").at(leaf).is_number() &&
          src.at("half_range").at(leaf).get<double>() > largest_half)
        largest_half = src.at("half_range").at(leaf).get<double>(), largest = name;
    const auto it = stat_source.find(k);
    json e = {{"quantity", k},
              {"statistical", std::isfinite(stat) ? json(stat) : json(nullptr)},
              {"statistical_source", !blocks ? json("the fits (cells as independent)")
                                             : it != stat_source.end() ? json(it->second) : json(nullptr)},
              {"systematic", std::isfinite(sys) ? json(sys) : json(nullptr)},
              {"systematic_source", largest.empty() ? json(nullptr) : json(largest)},
              {"systematic_source_half_range", largest.empty() ? json(nullptr) : json(largest_half)}};
    e["dominant"] = !std::isfinite(stat) && !std::isfinite(sys) ? json(nullptr)
                    : !std::isfinite(sys) || stat >= sys         ? json("statistical")
                                                                 : json("systematic");
    out.push_back(e);
  }
  return out;
}

}  // namespace

PassInputs fit_inputs(const Fields& window, const Preset& p) {
  std::vector<Fields> loo;
  if (window.blocks.size() >= 2)
    for (std::size_t b = 0; b < window.blocks.size(); ++b) loo.push_back(leave_one_out(window, b));
  return fit_inputs(window, loo, p);
}

Fields analysed_window(const Fields& f, const Preset& p) {
  if (!(p.analysis.window_start > f.t_start)) return f;
  return window_from(f, p.analysis.window_start, "analysis.window_start");
}

AnalysisResult analyze_fields(const Fields& whole, const Preset& p) {
  const Fields f = analysed_window(whole, p);
  AnalysisResult R;
  const std::size_t K = f.blocks.size();
  const bool blocks = K >= 2;
  std::vector<Fields> loo;
  if (blocks)
    for (std::size_t b = 0; b < K; ++b) loo.push_back(leave_one_out(f, b));
  PassInputs in = fit_inputs(f, loo, p);
  R.nominal = estimate(f, p, in);
  // Every later pass gives kappa at fixed height at the nominal pass's reference height.
  if (R.nominal.mu_height.quadratic.ok) in.height_reference = R.nominal.mu_height.z_ref;
  json values = R.nominal.values;
  std::map<std::string, double> stat;
  json blocking = nullptr, spatial_info = nullptr;
  BlockMemory memory;
  double widen = 1.0;
  std::map<std::string, std::string> stat_source;  // by JSON pointer: which estimate gave the statistical error
  std::vector<json> nominal_replicates;            // the nominal pass on each leave-one-block-out window
  if (blocks) {
    std::vector<Estimate> reps;
    std::vector<json>& rv = nominal_replicates;
    for (const auto& g : loo) reps.push_back(estimate(g, p, in)), rv.push_back(reps.back().values);
    stat = jackknife_errors(rv);
    for (const auto& [k, e] : stat) stat_source[k] = "time blocks";
    // The spatial jackknife: tiles of cells left out of the whole window's pass in turn; its
    // error stands where it exceeds the time blocks' (frozen heterogeneity, resampling.hpp).
    // Counts are left to the blocks: leaving cells out changes them by construction.
    // Only tiles that hold analysed cells are resamples: an empty one would repeat the
    // nominal pass and shrink the error. The tiles barely move the velocity fits (the sheets
    // and W(z) use every bin of a height), so alpha_W and the zone's shape keep the blocks'.
    constexpr int patch = 4, tiles = 16;
    const auto tile = spatial_tiles(f.grid.nz(), f.grid.nx(), patch, tiles);
    std::vector<char> holds(tiles, 0);
    for (std::size_t k = 0; k < tile.size(); ++k)
      if (R.nominal.cells.valid[k] > 0) holds[static_cast<std::size_t>(tile[k])] = 1;
    std::vector<json> sv;
    for (int g = 0; g < tiles; ++g) {
      if (!holds[static_cast<std::size_t>(g)]) continue;
      PassInputs out = in;
      out.excluded.assign(tile.size(), 0);
      for (std::size_t k = 0; k < tile.size(); ++k) out.excluded[k] = tile[k] == g;
      sv.push_back(estimate(f, p, out).values);
    }
    const auto spatial = jackknife_errors(sv);
    const auto fine = stat;
    // The blocks' memory (block_memory.hpp). The flow's profile (W(z), the zone's centre and
    // span, alpha_W: the erf fits use every bin of a height, so the tiles barely move them)
    // has the time blocks as its only real error source, so its errors must carry the
    // blocks' memory: it is pooled over the profile's numbers and widens their block errors.
    // The other numbers keep the larger of the blocks' and the tiles' errors: on the slow
    // soft cell that already covers the realisations' scatter, and widening it as well
    // overstated kappa's error 1.6-fold (docs/validation.md, "The slow soft cell"). The
    // per-cell errors are not widened: they weight the fits and mark undetermined cells.
    memory = memory_of_replicates(rv, flow_profile_number);
    widen = memory_factor(memory);
    for (auto& [k, e] : stat)
      if (flow_profile_number(k) && widen > 1.0) e *= widen, stat_source[k] = "time blocks, widened for their memory";
    R.cell_errors = map_errors(reps);
    // The blocking test: merged pairs of blocks; the larger error stands.
    if (K >= 8) {
      const Fields pairs = merged_blocks(f, 2);
      std::vector<json> pv;
      for (std::size_t b = 0; b < pairs.blocks.size(); ++b) pv.push_back(estimate(leave_one_out(pairs, b), p, in).values);
      const auto coarse = jackknife_errors(pv);
      int larger = 0, compared = 0;
      for (auto& [k, e] : stat) {
        const auto it = coarse.find(k);
        if (it == coarse.end()) continue;
        ++compared;
        if (it->second > e) e = it->second, ++larger, stat_source[k] = "merged pairs of blocks";
      }
      const auto ratio_at = [&](const char* ptr) {
        const auto a = fine.find(ptr), b = coarse.find(ptr);
        return a != fine.end() && b != coarse.end() && a->second > 0 ? json(b->second / a->second) : json(nullptr);
      };
      blocking = {{"pairs", pairs.blocks.size()}, {"larger_with_pairs", larger}, {"compared", compared},
                  {"kappa_ratio", ratio_at("/width_exponent/kappa")}, {"alpha_W_ratio", ratio_at("/width_exponent/alpha_W")}};
    }
    int spatial_larger = 0, spatial_compared = 0;
    for (auto& [k, e] : stat) {
      const auto it = spatial.find(k);
      const auto leaf = k.substr(k.rfind('/') + 1);
      if (it == spatial.end() || not_an_estimate(leaf) || leaf == "cells" || leaf == "n" || leaf == "valid" || leaf == "zone" ||
          leaf == "fitted" || leaf == "undetermined")
        continue;
      ++spatial_compared;
      if (it->second > e) e = it->second, ++spatial_larger, stat_source[k] = "tiles of cells";
    }
    const auto spatial_ratio = [&](const char* ptr) {
      const auto a = fine.find(ptr), b = spatial.find(ptr);
      return a != fine.end() && b != spatial.end() && a->second > 0 ? json(b->second / a->second) : json(nullptr);
    };
    spatial_info = {{"tiles", sv.size()}, {"patch_bins", patch}, {"larger_than_blocks", spatial_larger}, {"compared", spatial_compared},
                    {"kappa_ratio", spatial_ratio("/width_exponent/kappa")}};
    attach(values, stat, "_err");
  } else {
    errors_from_fits(values);
  }
  // Systematics: each variant on the whole window, and on the same leave-one-block-out
  // windows as the nominal pass, for its shift's paired noise (systematics.hpp).
  const auto variants = systematic_variants(p);
  std::vector<json> vv;
  std::vector<std::map<std::string, double>> shift_errors;
  for (const auto& v : variants) {
    vv.push_back(estimate(f, v.preset, in).values);
    if (!blocks) continue;
    std::vector<json> vr;
    for (const auto& g : loo) vr.push_back(estimate(g, v.preset, in).values);
    shift_errors.push_back(paired_shift_errors(nominal_replicates, vr));
  }
  const auto budget = systematic_budget(R.nominal.values, variants, vv, shift_errors);
  attach(values, budget.total, "_sys");
  // The time axis.
  json time = {{"blocks", K}, {"series", json::array()}, {"warnings", json::array()}};
  if (blocks) {
    // Over all of fields.h5's blocks (time_axis.hpp), the analysed window's start beside.
    std::vector<Estimate> per_block;
    for (std::size_t b = 0; b < whole.blocks.size(); ++b) per_block.push_back(estimate(block_fields(whole, b), p, in));
    time = time_axis(per_block, whole.blocks, R.nominal, p, f.t_start);
  }
  R.field_errors = field_errors(f);

  json& s = R.summary;
  s = values;
  s["geometry"] = to_string(f.grid.geometry);
  s["settings"] = p.to_json()["analysis"];
  s["settings"]["gradient_scheme"] =
      "theta and the SFS basis from the fitted sheets (erf fits per height; W(z) a power law, or free; x0(z) a "
      "polynomial of the degree its errors select); "
      "gamma_dot from the flow smoothed by `smoothing` [d] and second-order central differences";
  s["headline_fit"] = headline_fit(f.grid.geometry);
  s["theta_source"] = R.nominal.theta_source;
  s["errors"] = blocks
                    ? json{{"source", "time blocks"}, {"blocks", K},
                           {"method", "jackknife over leave-one-block-out windows (the flow's profile's widened by the blocks' "
                                      "memory); the larger of that, the error from merged pairs of blocks (blocking test) and "
                                      "the error from tiles of cells (spatial jackknife)"},
                           {"memory", memory_json(memory, widen)}, {"blocking", blocking}, {"spatial", spatial_info}}
                    : json{{"source", "cells"}, {"blocks", K},
                           {"method", "least-squares errors treating neighbouring cells as independent: understated "
                                      "(no time blocks in fields.h5; re-run simulate or lammps import to get them)"}};
  s["errors"]["dominant"] = dominant_errors(values, stat_source, budget.sources, blocks);
  s["systematics"] = {{"sources", budget.sources}, {"headlines", budget_headlines()}};
  s["time_axis"] = time;
  auto& we = s["width_exponent"];
  we["paper"] = {{"d2mu_dtheta2", paper::d2mu_dtheta2}, {"d2mu_dtheta2_err", paper::d2mu_dtheta2_err},
                 {"alpha", paper::alpha}, {"alpha_err", paper::alpha_err}};
  const auto& law = R.nominal.sheets.width;
  we["alpha_W_fit_range"] = {law.z_min, law.z_max};
  we["alpha_W_points"] = law.n;
  s["sheets"] = {{"origin", R.nominal.sheets.origin}, {"ok", R.nominal.sheets.ok},
                 {"width", p.analysis.sheet_width}, {"width_degree", R.nominal.sheets.log_width.degree},
                 {"centre_degree", R.nominal.sheets.centre.degree}, {"centre_polynomial", R.nominal.sheets.centre.c}};
  s["checks"] = summary_checks(s, p);
  return R;
}

void write_analysis(const std::filesystem::path& path, const AnalysisResult& r, const json& provenance) {
  H5::Exception::dontPrint();
  AtomicFile out(path);
  try {
    H5::H5File file = h5::memory_file(out.temp_path().string());
    h5::put_string(file, "format", "sfsreport-analysis");
    h5::put_int(file, "schema_version", analysis_schema_version);
    h5::put_string(file, "summary", r.summary.dump());
    h5::put_string(file, "provenance", provenance.dump());
    const auto& g = r.nominal.grid;
    auto grid = file.createGroup("grid");
    h5::write_array(grid, "x", g.x, {g.x.size()}, units::length);
    h5::write_array(grid, "z", g.z, {g.z.size()}, units::length);
    const auto& C = r.nominal.cells;
    const std::vector<hsize_t> dims = {C.nz, C.nx};
    auto cells = file.createGroup("cells");
    auto errs = file.createGroup("cells_err");
    const std::map<std::string, std::string> unit_of = {{"theta", "rad"}, {"gamma_dot", "1/t0"},
                                                        {"pressure", std::string(units::stress)},
                                                        {"sigma33", std::string(units::stress)}, {"colinearity", "rad"}};
    for (const auto& name : map_names()) {
      const auto it = unit_of.find(name);
      const std::string u = it != unit_of.end() ? it->second : std::string(units::dimensionless);
      h5::write_array(cells, name, map_of(C, name), dims, u);
      const auto e = r.cell_errors.find(name);
      h5::write_array(errs, name, e != r.cell_errors.end() ? e->second : std::vector<double>(C.nz * C.nx, std::nan("")), dims, u);
    }
    h5::write_array(cells, "valid", C.valid, dims, units::dimensionless);
    h5::write_array(cells, "zone", C.zone, dims, units::dimensionless);
    h5::write_array(cells, "fitted", C.fitted, dims, units::dimensionless);
    if (!r.field_errors.empty()) {
      auto fe = file.createGroup("fields_err");
      for (const auto& [name, a] : r.field_errors) {
        std::vector<hsize_t> d = {a.nz(), a.nx()};
        if (a.ncomp() > 1) d.push_back(a.ncomp());
        h5::write_array(fe, name, a.values(), d, field_spec(name).units);
      }
    }
    WidthProfile w;
    for (const auto& h : r.nominal.sheets.heights)
      if (h.used)
        w.z.push_back(h.z), w.width.push_back(h.fit.width), w.width_err.push_back(h.fit.width_err),
            w.centre.push_back(h.fit.centre), w.centre_err.push_back(h.fit.centre_err);
    // Per-height errors from the blocks where they exist.
    const auto& rows = r.summary.at("width_profile");
    std::size_t j = 0;
    for (const auto& row : rows)
      if (row.at("W").is_number() && j < w.z.size()) {
        if (row.contains("W_err") && row.at("W_err").is_number()) w.width_err[j] = row.at("W_err");
        if (row.contains("centre_err") && row.at("centre_err").is_number()) w.centre_err[j] = row.at("centre_err");
        ++j;
      }
    auto width = file.createGroup("width");
    const std::vector<hsize_t> wd = {w.z.size()};
    h5::write_array(width, "z", w.z, wd, units::length);
    h5::write_array(width, "W", w.width, wd, units::length);
    h5::write_array(width, "W_err", w.width_err, wd, units::length);
    h5::write_array(width, "centre", w.centre, wd, units::length);
    h5::write_array(width, "centre_err", w.centre_err, wd, units::length);
    width.close(), errs.close(), cells.close(), grid.close();
    h5::write_image(file, out.temp_path().string());
    // Read back before it replaces the last good file.
    const AnalysisFile back = read_analysis(out.temp_path());
    const auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
      return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](double x, double y) {
               return x == y || (std::isnan(x) && std::isnan(y));
             });
    };
    bool ok = back.summary == r.summary && same(back.cells.theta, C.theta) && same(back.width.width, w.width);
    for (int q = 0; q < 5; ++q) ok = ok && same(back.cells.ratio[q], C.ratio[q]);
    if (!ok) throw RuntimeError("the file read back differs from what was written (disk full, or a failing disk?)");
  } catch (const H5::Exception& e) {
    throw RuntimeError("cannot write analysis file '" + path.string() + "': " + e.getDetailMsg() + "; the earlier file is kept");
  } catch (const RuntimeError& e) {
    throw RuntimeError("cannot write analysis file '" + path.string() + "': " + e.what() + "; the earlier file is kept");
  }
  out.commit();
}

namespace {
/// fields.h5 must come from the simulation the folder's preset describes: after a failed
/// `build --set ...`, or a fields.h5 copied in, the two can disagree.
void check_fields_belong(const Fields& f, const Preset& p, const RunFolder& run) {
  json made_with;
  try {
    made_with = simulation_part(parse_preset(f.preset).to_json());
  } catch (const std::exception& e) {
    throw RuntimeError("analyze: the preset recorded in " + run.fields().string() + " is not one this sfsreport reads (" +
                       e.what() + "); re-run simulate");
  }
  const auto diff = differing_keys(made_with, simulation_part(p.to_json()));
  if (!diff.empty()) {
    std::string keys;
    for (const auto& k : diff) keys += (keys.empty() ? "" : ", ") + k;
    throw RuntimeError("analyze: " + run.fields().string() + " was made with other settings than " + run.preset().string() +
                       " (" + keys + "); re-run `sfsreport simulate` (or `build`) for this preset");
  }
}
}  // namespace

void analyze_stage(const Preset& p, const RunFolder& run, const std::filesystem::path& out) {
  const Fields f = read_fields(run.fields());
  check_fields_belong(f, p, run);
  const auto r = analyze_fields(f, p);
  auto prov = provenance();
  prov["preset"] = p.name;
  prov["seed"] = p.seed;
  prov["fields_sha256"] = sha256_file(run.fields());
  prov["analysis_settings"] = p.to_json()["analysis"];
  prov["fields_provenance"] = f.provenance;
  const json doc = {{"preset", p.to_json()}, {"provenance", prov}, {"summary", r.summary}};
  write_text_atomic(out / "analysis.json", doc.dump(2) + "\n");
  write_analysis(out / "analysis.h5", r, prov);
  const auto& s = r.summary;
  const auto num = [](const json& o, const std::string& k) {
    return o.contains(k) && o.at(k).is_number() ? std::optional<double>(o.at(k).get<double>()) : std::nullopt;
  };
  const auto with_errors = [&](const json& o, const std::string& k) {
    return prose::format_stat_sys(num(o, k), num(o, k + "_err"), num(o, k + "_sys"));
  };
  const auto& we = s.at("width_exponent");
  log::info("analysis: " + std::to_string(s.at("cells").at("fitted").get<int>()) + " zone cells fitted of " +
            std::to_string(s.at("cells").at("valid").get<int>()) + " (errors from " + s.at("errors").at("source").get<std::string>() +
            "); kappa " + with_errors(we, "kappa") + ", alpha " + with_errors(we, "alpha") + ", alpha_W " + with_errors(we, "alpha_W"));
  for (const auto& c : s.at("checks")) {
    const auto tol = num(c, "tolerance");
    log::info("  check " + c.at("name").get<std::string>() + ": " + with_errors(c, "value") + " (tolerance " +
              (tol ? prose::format_setting(*tol) : std::string("n/a")) + ") " + c.at("status").get<std::string>());
  }
  for (const auto& w : s.at("time_axis").at("warnings")) log::warn("analysis: " + w.get<std::string>());
}

namespace {
std::vector<double> read_doubles(const H5::Group& g, const std::string& name) { return h5::read_array(g, name); }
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
    if (h5::get_int(file, "schema_version") != analysis_schema_version)
      throw RuntimeError("analysis file '" + name + "' has another schema version than " +
                         std::to_string(analysis_schema_version) + " (re-run `sfsreport analyze --force`)");
    a.summary = parse_tool_json(h5::get_string(file, "summary"), "analysis file '" + name + "' summary attribute");
    a.provenance = parse_tool_json(h5::get_string(file, "provenance"), "analysis file '" + name + "' provenance attribute");
    if (!a.summary.is_object() || !a.provenance.is_object())
      throw RuntimeError("analysis file '" + name + "' has a summary or provenance attribute that is not a JSON object");
    auto grid = file.openGroup("grid");
    a.x = read_doubles(grid, "x"), a.z = read_doubles(grid, "z");
    auto cells = file.openGroup("cells");
    auto errs = file.openGroup("cells_err");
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
    c.fitted = read_doubles(cells, "fitted");
    for (int q = 0; q < 5; ++q) c.ratio[q] = read_doubles(cells, std::string("ratio_") + ratio_names[q]);
    for (const auto& m : map_names()) a.cell_errors[m] = read_doubles(errs, m);
    auto width = file.openGroup("width");
    a.width.z = read_doubles(width, "z");
    a.width.width = read_doubles(width, "W");
    a.width.width_err = read_doubles(width, "W_err");
    a.width.centre = read_doubles(width, "centre");
    a.width.centre_err = read_doubles(width, "centre_err");
  } catch (const H5::Exception& e) {
    throw RuntimeError("analysis file '" + name + "' cannot be read: " + e.getDetailMsg());
  } catch (const json::exception& e) {
    throw RuntimeError("analysis file '" + name + "' has a corrupt summary: " + json_error_text(e));
  }
  return a;
}

}  // namespace sfs::analysis
