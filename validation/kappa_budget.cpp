// Why the systematic sources move kappa (the kappa-precision issue, item 1): for a run folder,
// the analysis's own passes (analysis/estimate.hpp) re-run with each systematic variant, and
// the change of kappa split by the cells that cause it.
//
//   kappa_budget RUN [SOURCE ...]
//
// For each variant of the named sources (all by default), with A the nominal pass's fitted
// cells and B the variant's:
//   delta kappa = [kappa_B - kappa_B(A and B)]       the cells the variant adds
//               + [kappa_B(A and B) - kappa_A(A and B)] the same cells' theta and mu changed
//               + [kappa_A(A and B) - kappa_A]       the cells the variant drops
// each a refit of the headline quadratic over that cell set with the analysis's own weights.
// Beside it, where the cells went (height, |x|, |theta|), and the noise scale: the spread of
// kappa when as many fitted cells as the variant drops are left out at random. Then the model
// itself: the quadratic's residuals by |theta|, kappa of a fit with a theta^4 term, and kappa
// over central windows of |theta|. Prints Markdown tables (docs/validation.md keeps them).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "analysis/analyze.hpp"
#include "analysis/estimate.hpp"
#include "analysis/fits.hpp"
#include "analysis/resampling.hpp"
#include "analysis/systematics.hpp"
#include "core/errors.hpp"
#include "core/fields.hpp"
#include "core/run_folder.hpp"
#include "sim/preset_checks.hpp"

namespace {

namespace fs = std::filesystem;
using namespace sfs;
using namespace sfs::analysis;

/// One fitted cell of a pass: where it is, its sheet angle, mu_eff and the fit's weight error.
struct Cell {
  std::size_t k;
  double x, z, theta, mu, sigma;
};

std::vector<Cell> fitted_cells(const Estimate& e, const PassInputs& in) {
  std::vector<Cell> out;
  const auto& c = e.cells;
  const auto& err = in.errors[static_cast<std::size_t>(mu_eff_ratio)];
  for (std::size_t k = 0; k < c.fitted.size(); ++k)
    if (c.fitted[k] == 1.0)
      out.push_back({k, e.grid.x[k % c.nx], e.grid.z[k / c.nx], c.theta[k], c.ratio[mu_eff_ratio][k], err.empty() ? 0.0 : err[k]});
  return out;
}

/// The headline fit's width exponent over `cells` (the analysis's weights; even in the
/// linear cell); NaN when too few cells.
WidthExponent exponent_of(const std::vector<Cell>& cells, bool even) {
  std::vector<double> x, y, s;
  for (const auto& c : cells) x.push_back(c.theta), y.push_back(c.mu), s.push_back(c.sigma);
  const bool weighted = std::any_of(s.begin(), s.end(), [](double v) { return v > 0; });
  const PolyFit q = fit_quadratic(x, y, even, weighted ? s : std::vector<double>{});
  if (q.ok) return width_exponent(q);
  WidthExponent none;
  none.kappa = none.kappa_err = std::nan("");
  return none;
}

double kappa_of(const std::vector<Cell>& cells, bool even) { return exponent_of(cells, even).kappa; }

std::vector<Cell> restricted(const std::vector<Cell>& cells, const std::set<std::size_t>& keep) {
  std::vector<Cell> out;
  for (const auto& c : cells)
    if (keep.contains(c.k)) out.push_back(c);
  return out;
}

std::set<std::size_t> indices(const std::vector<Cell>& cells) {
  std::set<std::size_t> s;
  for (const auto& c : cells) s.insert(c.k);
  return s;
}

/// "n cells at z m..M, |x| mean, |theta| mean" of a cell set, for the tables.
std::string where(const std::vector<Cell>& cells) {
  if (cells.empty()) return "—";
  double zmin = 1e300, zmax = -1e300, ax = 0, at = 0;
  for (const auto& c : cells) zmin = std::min(zmin, c.z), zmax = std::max(zmax, c.z), ax += std::abs(c.x), at += std::abs(c.theta);
  const double n = static_cast<double>(cells.size());
  char buf[160];
  std::snprintf(buf, sizeof buf, "%zu; z %.2f–%.2f; ⟨|x|⟩ %.2f; ⟨|θ|⟩ %.3f", cells.size(), zmin, zmax, ax / n, at / n);
  return buf;
}

/// The standard deviation of kappa when m of the cells are left out at random (fixed seed: a
/// reproducible table).
double random_drop_spread(const std::vector<Cell>& cells, std::size_t m, bool even) {
  if (m == 0 || m >= cells.size()) return 0.0;
  std::mt19937_64 rng(20261224);
  std::vector<std::size_t> order(cells.size());
  double s = 0, s2 = 0;
  const int draws = 400;
  for (int d = 0; d < draws; ++d) {
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<Cell> kept;
    for (std::size_t i = m; i < order.size(); ++i) kept.push_back(cells[order[i]]);
    const double k = kappa_of(kept, even);
    s += k, s2 += k * k;
  }
  const double mean = s / draws;
  return std::sqrt(std::max(0.0, s2 / draws - mean * mean));
}

void variants_table(const Fields& f, const Preset& p, const PassInputs& in, const Estimate& nominal,
                    const std::vector<std::string>& sources, bool even) {
  const auto A = fitted_cells(nominal, in);
  const double kA = kappa_of(A, even);
  std::printf("\n## The variants, split by cells\n\nnominal: κ = %.3f over %zu fitted cells (the report's %.3f)\n\n", kA, A.size(),
              nominal.exponent.kappa);
  std::printf("| source | variant | κ | Δκ | added cells | changed values | dropped cells | random-drop sd | dropped | added |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& v : systematic_variants(p)) {
    if (!sources.empty() && std::find(sources.begin(), sources.end(), v.source) == sources.end()) continue;
    const Estimate e = estimate(f, v.preset, in);
    const auto B = fitted_cells(e, in);
    const auto sa = indices(A), sb = indices(B);
    std::set<std::size_t> common;
    std::set_intersection(sa.begin(), sa.end(), sb.begin(), sb.end(), std::inserter(common, common.begin()));
    std::vector<Cell> dropped, added;
    for (const auto& c : A)
      if (!sb.contains(c.k)) dropped.push_back(c);
    for (const auto& c : B)
      if (!sa.contains(c.k)) added.push_back(c);
    const double kB = kappa_of(B, even), kB_common = kappa_of(restricted(B, common), even),
                 kA_common = kappa_of(restricted(A, common), even);
    std::printf("| %s | %s | %.3f | %+.3f | %+.3f | %+.3f | %+.3f | %.3f | %s | %s |\n", v.source.c_str(), v.label.c_str(), kB, kB - kA,
                kB - kB_common, kB_common - kA_common, kA_common - kA, random_drop_spread(A, dropped.size(), even), where(dropped).c_str(),
                where(added).c_str());
  }
}

/// mu = a + g (z - zbar) + c theta^2, weighted by w: if the zone's mu drifted with height
/// alone, the quadratic would take the drift for curvature, because |theta| falls with height
/// (the zone widens upward).
struct HeightTermFit {
  double zbar = 0, g = 0, kappa = 0;
};
HeightTermFit height_term_fit(const std::vector<Cell>& A, const std::vector<double>& w) {
  HeightTermFit out;
  double wsum = 0;
  for (std::size_t i = 0; i < A.size(); ++i) out.zbar += w[i] * A[i].z, wsum += w[i];
  out.zbar /= wsum;
  double M[3][3] = {}, v[3] = {};
  for (std::size_t i = 0; i < A.size(); ++i) {
    const double row[3] = {1.0, A[i].z - out.zbar, A[i].theta * A[i].theta};
    for (int r = 0; r < 3; ++r) {
      v[r] += w[i] * row[r] * A[i].mu;
      for (int c = 0; c < 3; ++c) M[r][c] += w[i] * row[r] * row[c];
    }
  }
  // Cramer's rule on the 3 x 3 normal equations.
  const auto det = [](const double m[3][3]) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  };
  double beta[3];
  for (int k = 0; k < 3; ++k) {
    double Mk[3][3];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Mk[r][c] = c == k ? v[r] : M[r][c];
    beta[k] = det(Mk) / det(M);
  }
  out.g = beta[1], out.kappa = -2.0 * beta[2] / beta[0];
  return out;
}

/// The weights the quadratic's fit gives (1/(sigma^2 + s_int^2)) and kappa of a + c theta^2 +
/// e theta^4 with them (even: the linear cell).
struct AlternativeKappas {
  double quadratic = 0, quartic = 0, height_term = 0;
};
AlternativeKappas alternatives(const std::vector<Cell>& A, bool even) {
  std::vector<double> x, y, s, t2, w;
  for (const auto& c : A) x.push_back(c.theta), y.push_back(c.mu), s.push_back(c.sigma);
  const PolyFit q = fit_quadratic(x, y, even, s);
  for (std::size_t i = 0; i < x.size(); ++i) t2.push_back(x[i] * x[i]), w.push_back(1.0 / (s[i] * s[i] + q.scatter * q.scatter));
  const auto quartic = fit_polynomial(t2, y, w, 2);
  return {width_exponent(q).kappa, quartic.size() == 3 ? -2.0 * quartic[1] / quartic[0] : std::nan(""), height_term_fit(A, w).kappa};
}

void model_table(const std::vector<Cell>& A, bool even) {
  std::vector<double> x, y, s;
  for (const auto& c : A) x.push_back(c.theta), y.push_back(c.mu), s.push_back(c.sigma);
  const PolyFit q = fit_quadratic(x, y, even, s);
  std::printf("\n## The quadratic's residuals by |θ| (nominal cells; weights 1/(σ² + s_int²), s_int = %.4f)\n\n", q.scatter);
  std::printf("| |θ| from | to | cells | mean residual | its error | weighted mean residual / error |\n|---|---|---|---|---|---|\n");
  std::vector<double> at(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) at[i] = std::abs(x[i]);
  std::vector<double> sorted = at;
  std::sort(sorted.begin(), sorted.end());
  const int bins = 6;
  for (int b = 0; b < bins; ++b) {
    const double lo = sorted[sorted.size() * static_cast<std::size_t>(b) / bins];
    const double hi = b + 1 == bins ? sorted.back() + 1e-12 : sorted[sorted.size() * static_cast<std::size_t>(b + 1) / bins];
    double sum = 0, sum2 = 0, wsum = 0, wres = 0;
    int n = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (at[i] < lo || at[i] >= hi) continue;
      const double r = y[i] - q.at(x[i]);
      const double w = 1.0 / (s[i] * s[i] + q.scatter * q.scatter);
      sum += r, sum2 += r * r, wsum += w, wres += w * r, ++n;
    }
    if (n < 2) continue;
    const double mean = sum / n, sd = std::sqrt(std::max(0.0, (sum2 - n * mean * mean) / (n - 1)));
    std::printf("| %.3f | %.3f | %d | %+.4f | %.4f | %+.2f |\n", lo, hi, n, mean, sd / std::sqrt(n), (wres / wsum) * std::sqrt(wsum));
  }
  // A theta^4 term: a + c theta^2 + e theta^4 (even), weighted like the quadratic.
  std::vector<double> t2, w;
  for (std::size_t i = 0; i < x.size(); ++i) t2.push_back(x[i] * x[i]), w.push_back(1.0 / (s[i] * s[i] + q.scatter * q.scatter));
  const auto quartic = fit_polynomial(t2, y, w, 2);
  std::printf("\nκ of the quadratic: %.3f; with a θ⁴ term (a + cθ² + eθ⁴): κ = −2c/a = %.3f (e = %.3f)\n",
              width_exponent(q).kappa, quartic.size() == 3 ? -2.0 * quartic[1] / quartic[0] : std::nan(""),
              quartic.size() == 3 ? quartic[2] : std::nan(""));
  const auto h = height_term_fit(A, w);
  std::printf("with a height term (a + g (z − %.2f) + cθ²): κ = −2c/a = %.3f, g = %+.4f per d\n", h.zbar, h.kappa, h.g);
  std::printf("\n## κ over central windows of θ (± the fit's own error, cells independent)\n\n"
              "| cells kept (by |θ|) | |θ| up to | cells | κ |\n|---|---|---|---|\n");
  for (const double share : {0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0}) {
    const double cut = sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(share * static_cast<double>(sorted.size())))];
    std::vector<Cell> kept;
    for (const auto& c : A)
      if (std::abs(c.theta) <= cut) kept.push_back(c);
    const auto e = exponent_of(kept, even);
    std::printf("| %.0f %% | %.3f | %zu | %.3f ± %.3f |\n", share * 100, cut, kept.size(), e.kappa, e.kappa_err);
  }
  // By height: do some rows follow another law? Each row's mean residual from the nominal
  // quadratic, and kappa with that row left out.
  std::printf("\n## By height (nominal cells)\n\n| z [d] | cells | ⟨|θ|⟩ | mean residual | its error | κ without the row |\n"
              "|---|---|---|---|---|---|\n");
  std::set<double> rows;
  for (const auto& c : A) rows.insert(c.z);
  for (const double z : rows) {
    std::vector<Cell> others;
    double sum = 0, sum2 = 0, th = 0;
    int n = 0;
    for (const auto& c : A) {
      if (c.z != z) {
        others.push_back(c);
        continue;
      }
      const double r = c.mu - q.at(c.theta);
      sum += r, sum2 += r * r, th += std::abs(c.theta), ++n;
    }
    const double mean = sum / n, sd = n > 1 ? std::sqrt(std::max(0.0, (sum2 - n * mean * mean) / (n - 1))) : std::nan("");
    std::printf("| %.2f | %d | %.3f | %+.4f | %.4f | %.3f |\n", z, n, th / n, mean, sd / std::sqrt(n), kappa_of(others, even));
  }
}

/// How a variant that keeps the cells moves their sheet angles: per height, the ratio of
/// the mean |theta| of the variant to the nominal's.
void theta_change_table(const Fields& f, const Preset& p, const PassInputs& in, const Estimate& nominal, const std::string& source) {
  const auto A = fitted_cells(nominal, in);
  for (const auto& v : systematic_variants(p)) {
    if (v.source != source) continue;
    const auto B = fitted_cells(estimate(f, v.preset, in), in);
    std::printf("\n## %s = %s: the same cells' sheet angles\n\n| z [d] | cells | ⟨|θ|⟩ nominal | ⟨|θ|⟩ variant | ratio |\n"
                "|---|---|---|---|---|\n", v.source.c_str(), v.label.c_str());
    std::set<double> rows;
    for (const auto& c : A) rows.insert(c.z);
    for (const double z : rows) {
      double ta = 0, tb = 0;
      int n = 0;
      for (const auto& a : A)
        for (const auto& b : B)
          if (a.k == b.k && a.z == z) ta += std::abs(a.theta), tb += std::abs(b.theta), ++n;
      if (n > 0) std::printf("| %.2f | %d | %.3f | %.3f | %.3f |\n", z, n, ta / n, tb / n, tb / ta);
    }
  }
}

/// Is a variant's shift of kappa more than noise? The leave-one-block-out jackknife of each
/// kappa, and of its difference from the nominal one (the same blocks left out of both: the
/// shared noise cancels), for the variants of `sources` and the alternative models.
void jackknife_table(const Fields& f, const Preset& p, const PassInputs& in, const std::vector<std::string>& sources, bool even) {
  struct Quantity {
    std::string name;
    std::function<double(const Fields&)> of;
  };
  std::vector<Quantity> qs;
  const auto nominal_cells = [&](const Fields& g) { return fitted_cells(estimate(g, p, in), in); };
  qs.push_back({"nominal quadratic", [&](const Fields& g) { return kappa_of(nominal_cells(g), even); }});
  for (const auto& v : systematic_variants(p))
    if (std::find(sources.begin(), sources.end(), v.source) != sources.end())
      qs.push_back({v.source + " = " + v.label, [&, v](const Fields& g) { return kappa_of(fitted_cells(estimate(g, v.preset, in), in), even); }});
  qs.push_back({"with a θ⁴ term", [&](const Fields& g) { return alternatives(nominal_cells(g), even).quartic; }});
  qs.push_back({"with a height term", [&](const Fields& g) { return alternatives(nominal_cells(g), even).height_term; }});
  const std::size_t K = f.blocks.size();
  std::vector<double> whole;
  for (const auto& q : qs) whole.push_back(q.of(f));
  std::vector<std::vector<double>> reps(qs.size());
  for (std::size_t b = 0; b < K; ++b) {
    const Fields g = leave_one_out(f, b);
    for (std::size_t i = 0; i < qs.size(); ++i) reps[i].push_back(qs[i].of(g));
  }
  const auto jack = [&](const std::function<double(std::size_t)>& rep) {
    double m = 0;
    for (std::size_t b = 0; b < K; ++b) m += rep(b);
    m /= static_cast<double>(K);
    double s2 = 0;
    for (std::size_t b = 0; b < K; ++b) s2 += (rep(b) - m) * (rep(b) - m);
    return std::sqrt(s2 * static_cast<double>(K - 1) / static_cast<double>(K));
  };
  std::printf("\n## Shifts against noise: leave-one-block-out jackknife over the %zu time blocks\n\n"
              "| κ | value | its error | shift from nominal | the shift's error | shift / error |\n|---|---|---|---|---|---|\n", K);
  for (std::size_t i = 0; i < qs.size(); ++i) {
    const double err = jack([&](std::size_t b) { return reps[i][b]; });
    const double shift = whole[i] - whole[0], serr = jack([&](std::size_t b) { return reps[i][b] - reps[0][b]; });
    char ratio[32] = "—";
    if (i > 0) std::snprintf(ratio, sizeof ratio, "%+.1f", shift / serr);
    std::printf("| %s | %.3f | %.3f | %+.3f | %.3f | %s |\n", qs[i].name.c_str(), whole[i], err, shift, serr, ratio);
  }
}

/// Where do the stress ratios leave their interior values near the floor? The pass with no
/// wall margin, and for each row of its fitted cells the mean of sigma11/sigma33,
/// sigma12/sigma33, sigma13/sigma33, sigma22/sigma33 - 1 and of mu_eff's residual from the
/// nominal quadratic, each with the leave-one-block-out jackknife error of the row mean (the
/// whole window's cells kept in every replicate).
void rows_table(const Fields& f, const Preset& p, const PassInputs& in, const Estimate& nominal) {
  Preset q = p;
  q.analysis.wall_margin = 0.0;
  const Estimate e = estimate(f, q, in);
  const auto& c = e.cells;
  const PolyFit& mu_fit = nominal.headline(mu_eff_ratio);
  std::vector<Estimate> reps;
  for (std::size_t b = 0; b < f.blocks.size(); ++b) reps.push_back(estimate(leave_one_out(f, b), q, in));
  // The row means of one pass's maps over the whole window's fitted cells of row j.
  const auto row_means = [&](const CellMaps& m, std::size_t j) {
    std::array<double, 5> sum{};
    int n = 0;
    for (std::size_t i = 0; i < c.nx; ++i) {
      const std::size_t k = j * c.nx + i;
      if (c.fitted[k] != 1.0) continue;
      sum[0] += m.ratio[0][k], sum[1] += m.ratio[1][k], sum[2] += m.ratio[2][k], sum[3] += m.ratio[3][k] - 1.0;
      sum[4] += m.ratio[mu_eff_ratio][k] - mu_fit.at(m.theta[k]);
      ++n;
    }
    for (auto& x : sum) x /= std::max(n, 1);
    return std::pair{sum, n};
  };
  std::printf("\n## The rows, with no wall margin: row means over the fitted cells (± the blocks' jackknife)\n\n"
              "| z [d] | cells | σ11/σ33 | σ12/σ33 | σ13/σ33 | σ22/σ33 − 1 | μ_eff − quadratic |\n|---|---|---|---|---|---|---|\n");
  for (std::size_t j = 0; j < c.nz; ++j) {
    const auto [mean, n] = row_means(c, j);
    if (n == 0) continue;
    std::array<double, 5> err{};
    if (reps.size() >= 2) {
      std::array<double, 5> m{}, s2{};
      std::vector<std::array<double, 5>> r;
      for (const auto& rep : reps) r.push_back(row_means(rep.cells, j).first);
      for (const auto& x : r)
        for (int k = 0; k < 5; ++k) m[k] += x[k] / static_cast<double>(r.size());
      for (const auto& x : r)
        for (int k = 0; k < 5; ++k) s2[k] += (x[k] - m[k]) * (x[k] - m[k]);
      for (int k = 0; k < 5; ++k) err[k] = std::sqrt(s2[k] * static_cast<double>(r.size() - 1) / static_cast<double>(r.size()));
    }
    std::printf("| %.2f | %d", e.grid.z[j], n);
    for (int k = 0; k < 5; ++k) std::printf(" | %+.4f ± %.4f", mean[k], err[k]);
    std::printf(" |\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: kappa_budget RUN_FOLDER [SOURCE ...]\n");
    return 2;
  }
  try {
    const RunFolder run(argv[1]);
    const Preset p = sim::validated_preset(run.read_preset());
    const Fields f = analysed_window(read_fields(run.fields()), p);
    const PassInputs in = fit_inputs(f, p);
    const Estimate nominal = estimate(f, p, in);
    const bool even = std::string(headline_fit(f.grid.geometry)) == "inside_even";
    std::vector<std::string> sources(argv + 2, argv + argc);
    std::printf("# κ's systematic sources in %s\n", argv[1]);
    variants_table(f, p, in, nominal, sources, even);
    model_table(fitted_cells(nominal, in), even);
    theta_change_table(f, p, in, nominal, "sheet_width");
    rows_table(f, p, in, nominal);
    if (f.blocks.size() >= 2)
      jackknife_table(f, p, in, sources.empty() ? std::vector<std::string>{"wall_margin", "sheet_width", "height_origin"} : sources, even);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "kappa_budget: %s\n", e.what());
    return 1;
  }
  return 0;
}
