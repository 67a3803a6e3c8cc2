#include "analysis/resampling.hpp"

#include <cmath>

#include "core/errors.hpp"
#include "core/prose_numbers.hpp"

namespace sfs::analysis {

using nlohmann::json;

namespace {

bool count_field(const std::string& name) { return name == "grain_samples" || name == "contacts"; }
bool flow_field(const std::string& name) { return name == "velocity" || name == "omega"; }

/// How combine() gives count fields (grain_samples, contacts): scaled to the whole window's
/// samples (a replicate of the whole window: masks stay as they are), or the kept blocks' own
/// sums (a window or block of its own).
enum class Counts { as_whole_window, own };

/// Sample-weighted combination of the blocks with weight w_b (0 drops a block).
Fields combine(const Fields& f, const std::vector<double>& weight, Counts counts = Counts::as_whole_window) {
  if (f.blocks.empty()) throw RuntimeError("the fields have no time blocks to resample");
  Fields out;
  out.grid = f.grid, out.kernel = f.kernel, out.kernel_width = f.kernel_width;
  out.preset = f.preset, out.provenance = f.provenance, out.schema_version = f.schema_version;
  double samples = 0, t0 = INFINITY, t1 = -INFINITY;
  for (std::size_t b = 0; b < f.blocks.size(); ++b)
    if (weight[b] > 0) {
      samples += static_cast<double>(f.blocks[b].samples);
      t0 = std::min(t0, f.blocks[b].t_start), t1 = std::max(t1, f.blocks[b].t_end);
    }
  out.samples = static_cast<std::int64_t>(samples);
  out.t_start = t0, out.t_end = t1;
  const double count_scale = counts == Counts::own ? 1.0 : samples > 0 ? static_cast<double>(f.samples) / samples : 0.0;
  const auto& gs_name = std::string("grain_samples");
  for (const auto& [name, whole] : f.arrays) {
    CellArray acc(whole.nz(), whole.nx(), whole.ncomp());
    auto& v = acc.values();
    const std::size_t cells = whole.nz() * whole.nx(), nc = whole.ncomp();
    if (flow_field(name)) {
      // Weighted by each block's grain samples per cell.
      std::vector<double> wsum(cells, 0.0);
      for (std::size_t b = 0; b < f.blocks.size(); ++b) {
        if (weight[b] <= 0) continue;
        const auto& g = f.blocks[b].at(gs_name).values();
        const auto& x = f.blocks[b].at(name).values();
        for (std::size_t k = 0; k < cells; ++k) {
          wsum[k] += g[k];
          for (std::size_t c = 0; c < nc; ++c) v[k * nc + c] += g[k] * x[k * nc + c];
        }
      }
      for (std::size_t k = 0; k < cells; ++k)
        for (std::size_t c = 0; c < nc; ++c) v[k * nc + c] = wsum[k] > 0 ? v[k * nc + c] / wsum[k] : 0.0;
    } else {
      for (std::size_t b = 0; b < f.blocks.size(); ++b) {
        if (weight[b] <= 0) continue;
        const auto& x = f.blocks[b].at(name).values();
        const double w = count_field(name) ? count_scale : static_cast<double>(f.blocks[b].samples) / samples;
        for (std::size_t k = 0; k < v.size(); ++k) v[k] += w * x[k];
      }
    }
    out.arrays.emplace(name, std::move(acc));
  }
  return out;
}

void collect(const json& j, const std::string& path, std::map<std::string, double>& out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) collect(v, path + "/" + k, out);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) collect(j[i], path + "/" + std::to_string(i), out);
  } else if (j.is_number()) {
    out[path] = j.get<double>();
  }
}

void attach_at(json& j, const std::string& path, const std::map<std::string, double>& errors, const std::string& suffix) {
  if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) attach_at(j[i], path + "/" + std::to_string(i), errors, suffix);
    return;
  }
  if (!j.is_object()) return;
  json add = json::object();
  for (auto& [k, v] : j.items()) {
    if (v.is_structured()) {
      attach_at(v, path + "/" + k, errors, suffix);
    } else if ((v.is_number() || v.is_null()) && !not_an_estimate(k)) {
      // A value that could not be computed still gets its (null) error keys: the layout
      // of the summary does not depend on the data.
      const auto it = errors.find(path + "/" + k);
      add[k + suffix] = it != errors.end() && std::isfinite(it->second) ? json(it->second) : json(nullptr);
    }
  }
  for (auto& [k, v] : add.items()) j[k] = v;
}

}  // namespace

bool not_an_estimate(const std::string& k) {
  // settings and heights carried beside the estimates (grid rows; the reference height of the
  // mu_eff fit with a height term, fixed at the nominal pass's)
  if (k == "I_cut" || k == "z" || k == "z_ref") return true;
  for (const char* s : {"_fit_err", "_err", "_sys"})
    if (k.size() > std::string(s).size() && k.ends_with(s)) return true;
  return false;
}

Fields leave_one_out(const Fields& f, std::size_t b) {
  std::vector<double> w(f.blocks.size(), 1.0);
  w.at(b) = 0.0;
  return combine(f, w);
}

Fields window_from(const Fields& f, double t, const std::string& key) {
  if (f.blocks.empty())
    throw ConfigError(key + " = " + prose::format_setting(t) + ": these fields have no time blocks, so their window cannot be trimmed");
  std::vector<double> w(f.blocks.size(), 0.0);
  std::size_t kept = 0;
  for (std::size_t b = 0; b < f.blocks.size(); ++b)
    if (0.5 * (f.blocks[b].t_start + f.blocks[b].t_end) >= t) w[b] = 1.0, ++kept;
  if (kept < 2)
    throw ConfigError(key + " = " + prose::format_setting(t) + " leaves " + std::to_string(kept) + " of the " +
                      std::to_string(f.blocks.size()) + " time blocks (window " + prose::format_setting(f.t_start) + " to " +
                      prose::format_setting(f.t_end) + " t0); at least two are needed for errors");
  Fields out = combine(f, w, Counts::own);
  out.snapshot = f.snapshot;
  for (std::size_t b = 0; b < f.blocks.size(); ++b)
    if (w[b] > 0) out.blocks.push_back(f.blocks[b]);
  return out;
}

Fields block_fields(const Fields& f, std::size_t b) {
  std::vector<double> w(f.blocks.size(), 0.0);
  w.at(b) = 1.0;
  return combine(f, w);
}

Fields merged_blocks(const Fields& f, std::size_t factor) {
  const std::size_t K = f.blocks.size();
  Fields out = f;
  out.blocks.clear();
  if (factor < 1) factor = 1;
  for (std::size_t g = 0; g * factor < K; ++g) {
    const std::size_t first = g * factor;
    const std::size_t last = (first + 2 * factor > K) ? K : first + factor;  // the last group takes the rest
    std::vector<double> w(K, 0.0);
    for (std::size_t b = first; b < last; ++b) w[b] = 1.0;
    const Fields m = combine(f, w, Counts::own);  // a block's counts are its own
    FieldBlock fb;
    fb.t_start = m.t_start, fb.t_end = m.t_end, fb.samples = m.samples;
    fb.arrays = m.arrays;
    out.blocks.push_back(std::move(fb));
    if (last == K) break;
  }
  return out;
}

std::vector<int> spatial_tiles(std::size_t nz, std::size_t nx, int patch, int tiles) {
  const auto P = static_cast<std::size_t>(patch), T = static_cast<std::size_t>(tiles);
  // Patches dealt in reading order, so that every tile gets one before any gets two. Each
  // row of patches then starts `step` tiles on; a row of a multiple of T patches (step 0)
  // would give every tile a single column, half of one (step T/2) two: then step on by 5
  // more (coprime to 16), so that successive rows scatter a tile across the width.
  const std::size_t px = (nx + P - 1) / P;
  std::size_t step = px % T;
  if (step == 0 || 2 * step == T) step = (step + (T > 5 ? 5 : 1)) % T;
  std::vector<int> t(nz * nx, 0);
  for (std::size_t iz = 0; iz < nz; ++iz)
    for (std::size_t ix = 0; ix < nx; ++ix) t[iz * nx + ix] = static_cast<int>(((iz / P) * step + ix / P) % T);
  return t;
}

std::map<std::string, double> numeric_leaves(const json& j) {
  std::map<std::string, double> out;
  collect(j, "", out);
  return out;
}

namespace {
/// The jackknife standard error of each series of replicate values.
std::map<std::string, double> jackknife_of_series(const std::map<std::string, std::vector<double>>& series) {
  std::map<std::string, double> out;
  for (const auto& [k, v] : series) {
    if (v.size() < 2) continue;
    const auto m = static_cast<double>(v.size());
    double mean = 0;
    for (double x : v) mean += x;
    mean /= m;
    double s2 = 0;
    for (double x : v) s2 += (x - mean) * (x - mean);
    out[k] = std::sqrt((m - 1.0) / m * s2);
  }
  return out;
}
}  // namespace

std::map<std::string, double> jackknife_errors(const std::vector<json>& replicates) {
  std::map<std::string, std::vector<double>> series;
  for (const auto& r : replicates)
    for (const auto& [k, v] : numeric_leaves(r))
      if (std::isfinite(v)) series[k].push_back(v);
  return jackknife_of_series(series);
}

std::map<std::string, double> paired_shift_errors(const std::vector<json>& base, const std::vector<json>& other) {
  if (base.size() != other.size()) throw RuntimeError("paired_shift_errors: the two passes have different resamples");
  std::map<std::string, std::vector<double>> shifts;
  for (std::size_t i = 0; i < base.size(); ++i) {
    const auto b = numeric_leaves(base[i]);
    for (const auto& [k, v] : numeric_leaves(other[i])) {
      const auto it = b.find(k);
      if (it != b.end() && std::isfinite(v) && std::isfinite(it->second)) shifts[k].push_back(v - it->second);
    }
  }
  // Only numbers with a shift in every pair: a jackknife over the resamples that happen to
  // have one is not the jackknife of the whole window's shift.
  std::erase_if(shifts, [&](const auto& s) { return s.second.size() != base.size(); });
  return jackknife_of_series(shifts);
}

BlockMemory memory_of_replicates(const std::vector<json>& replicates, const std::function<bool(const std::string&)>& pooled) {
  std::map<std::string, std::vector<double>> series;
  for (const auto& r : replicates)
    for (const auto& [k, v] : numeric_leaves(r))
      if (!not_an_estimate(k.substr(k.rfind('/') + 1)) && pooled(k)) series[k].push_back(v);
  std::vector<std::vector<double>> pseudo;
  for (const auto& [k, v] : series)
    if (v.size() == replicates.size()) pseudo.push_back(pseudo_values(v));
  return block_memory(pseudo);
}

json memory_json(const BlockMemory& m, double factor) {
  return {{"tau", m.tau},
          {"phi", m.phi},
          {"lags_fitted", m.lags},
          {"rho", m.rho},
          {"numbers_pooled", m.series},
          {"blocks", m.blocks},
          {"factor", factor},
          {"rule", "the autocorrelation across blocks of the jackknife's pseudo-values, pooled over the flow's "
                   "profile (W(z) and the zone's centre at every height, the zone at mid-height, alpha_W; each standardised), fitted at lags 1..K/4 as an AR(1) series of lag-1 correlation phi shows it "
                   "once its mean is subtracted; tau, that series' variance of the mean over the naive jackknife's; "
                   "those numbers' time-block errors are multiplied by sqrt(tau)"}};
}

std::vector<double> jackknife_map(const std::vector<const std::vector<double>*>& reps) {
  if (reps.empty()) return {};
  const std::size_t n = reps.front()->size();
  std::vector<double> out(n, std::nan(""));
  for (std::size_t k = 0; k < n; ++k) {
    double s = 0;
    int m = 0;
    for (const auto* r : reps)
      if (std::isfinite((*r)[k])) s += (*r)[k], ++m;
    if (m < 2) continue;
    const double mean = s / m;
    double ss = 0;  // two passes: the spread can be tiny against the values
    for (const auto* r : reps)
      if (std::isfinite((*r)[k])) ss += ((*r)[k] - mean) * ((*r)[k] - mean);
    out[k] = std::sqrt((m - 1.0) / m * ss);
  }
  return out;
}

void attach(json& values, const std::map<std::string, double>& errors, const std::string& suffix) {
  attach_at(values, "", errors, suffix);
}

}  // namespace sfs::analysis
