// `analyze` on synthetic fields with a known answer (tests/sfs_flow_fixture.hpp): the sheet
// angle theta in every zone cell, kappa, alpha and alpha_W across a matrix of widths,
// exponents and curvatures on the bundled presets' grids, both cells; and the errors from
// time blocks against noise of known variance.
#include <gtest/gtest.h>

#include <regex>

#include <algorithm>

#include <random>

#include <cmath>
#include <numbers>
#include <set>

#include "analysis/analyze.hpp"
#include "analysis/time_axis.hpp"
#include "analysis/resampling.hpp"
#include "analysis/systematics.hpp"
#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/fields.hpp"
#include "core/preset.hpp"
#include "sfs_flow_fixture.hpp"
#include "test_util.hpp"

using namespace sfs;
using nlohmann::json;

namespace {

const json& check(const json& summary, const std::string& name) {
  for (const auto& c : summary.at("checks"))
    if (c.at("name") == name) return c;
  throw std::runtime_error("no check " + name);
}


/// The bundled grids the matrix runs on, with the cell type of each.
struct Grid {
  const char* preset;
  std::vector<std::string> overrides;
};
std::vector<Grid> grids() {
  // The ci cell is 12 d wide and ~6 d deep: margins of 1 d leave it rows to fit.
  return {{"ci", {"analysis.wall_margin=1", "analysis.surface_margin=1"}},
          {"quick", {}},
          {"linear-paper", {}},
          {"cylindrical-paper", {}}};
}

}  // namespace

TEST(Analyze, SheetAngleIsExactInEveryZoneCellOnEveryGrid) {
  // |theta| within 2 % of the exact value in every fitted cell (bins' differences
  // underestimated it by up to 30 % on the flanks and near the floor). In the linear cell
  // the sheets' model is exact; in the cylinder the centre r0(z) ~ z^(5/2) is met by a
  // polynomial to ~4e-4 rad, so where theta crosses zero the 2 % are of 0.02 rad (1 degree).
  for (const auto& g : grids()) {
    for (double W0 : {3.0, 8.0}) {
      const Preset p = test::sfs_flow_preset(g.preset, g.overrides);
      test::SfsFlow s;
      s.W0 = W0;
      const auto f = test::sfs_flow_fields(s, p);
      const auto e = analysis::estimate(f, p);
      ASSERT_EQ(e.theta_source, "sheets") << g.preset;
      const auto sh = test::synthetic_sheets(s, p);
      int cells = 0, bad = 0;
      double worst = 0;
      for (std::size_t iz = 0; iz < f.grid.nz(); ++iz)
        for (std::size_t ix = 0; ix < f.grid.nx(); ++ix) {
          const std::size_t k = iz * f.grid.nx() + ix;
          if (e.cells.fitted[k] != 1.0) continue;
          const double truth = sh.theta(f.grid.x[ix], f.grid.z[iz]);
          const double err = std::fabs(e.cells.theta[k] - truth);
          ++cells;
          worst = std::max(worst, err / std::fabs(truth));
          bad += err > 0.02 * std::max(std::fabs(truth), f.grid.geometry == GeometryType::linear ? 0.0 : 0.02);
        }
      EXPECT_GT(cells, 20) << g.preset;
      EXPECT_EQ(bad, 0) << g.preset << " W0 " << W0 << ": worst relative error " << worst << " over " << cells << " cells";
    }
  }
}

TEST(Analyze, RecoversKappaAlphaAndAlphaWAcrossTheMatrix) {
  // W0 from 2 to 10 d, alpha from 0.3 to 0.5, kappa from 0.5 to 3, both cells: within 3 %
  // without noise. The cases (kappa 1.5 at W0 = 3 d was reported as 6.28) are in it.
  for (const auto& g : grids())
    for (double W0 : {2.0, 5.0, 10.0})
      for (double alpha : {0.3, 0.5})
        for (double kappa : {0.5, 1.5, 3.0}) {
          const Preset p = test::sfs_flow_preset(g.preset, g.overrides);
          test::SfsFlow s;
          s.W0 = W0, s.alpha = alpha, s.kappa = kappa;
          const auto r = analysis::analyze_fields(test::sfs_flow_fields(s, p), p);
          const auto& w = r.summary.at("width_exponent");
          const std::string where = std::string(g.preset) + " W0 " + std::to_string(W0) + " alpha " +
                                    std::to_string(alpha) + " kappa " + std::to_string(kappa);
          ASSERT_TRUE(w.at("kappa").is_number()) << where;
          ASSERT_TRUE(w.at("alpha_W").is_number()) << where;
          EXPECT_NEAR(w.at("kappa").get<double>(), kappa, 0.03 * kappa) << where;
          EXPECT_NEAR(w.at("alpha").get<double>(), 1.0 / (1.0 + kappa), 0.03 / (1.0 + kappa)) << where;
          EXPECT_NEAR(w.at("alpha_W").get<double>(), alpha, 0.03 * alpha) << where;
          // No drift with height: the fit with a height term finds none, and the same kappa.
          EXPECT_NEAR(w.at("kappa_fixed_height").get<double>(), kappa, 0.03 * kappa) << where;
          EXPECT_NEAR(r.summary.at("mu_eff").at("height_slope").get<double>(), 0.0, 3e-4) << where;
        }
}

TEST(Analyze, ADriftOfMuWithHeightIsFoundAndNotTakenForCurvature) {
  // mu_eff = mu0 (1 - kappa theta^2 / 2) + g (z' - H/2): the whole-zone quadratic takes part of
  // the drift for curvature (|theta| falls with height); the fit with a height term recovers g
  // and the curvature at its reference height, mu0 kappa / mu(0, z_ref), within 3 %, on every grid.
  for (const auto& grid : grids())
    for (double slope : {-0.004, 0.004}) {
      const Preset p = test::sfs_flow_preset(grid.preset, grid.overrides);
      test::SfsFlow s;
      s.W0 = 5.0, s.alpha = 0.4, s.kappa = 1.5, s.mu_height_slope = slope;
      const auto r = analysis::analyze_fields(test::sfs_flow_fields(s, p), p);
      const std::string where = std::string(grid.preset) + " slope " + std::to_string(slope);
      ASSERT_TRUE(r.nominal.mu_height.quadratic.ok) << where;
      EXPECT_NEAR(r.summary.at("mu_eff").at("height_slope").get<double>(), slope, 0.03 * std::fabs(slope)) << where;
      // The reference height is the fitted cells' mean height, as the summary says.
      const auto& c = r.nominal.cells;
      double z_ref = 0;
      int fitted = 0;
      for (std::size_t k = 0; k < c.fitted.size(); ++k)
        if (c.fitted[k] == 1.0) z_ref += r.nominal.grid.z[k / c.nx], ++fitted;
      ASSERT_GT(fitted, 0) << where;
      z_ref /= fitted;
      EXPECT_NEAR(r.summary.at("mu_eff").at("z_ref").get<double>(), z_ref, 1e-9) << where;
      const double H = test::filling_height(p), origin = analysis::height_origin(p);
      const double kappa_at_ref = s.mu0 * s.kappa / (s.mu0 + slope * (z_ref - origin - 0.5 * H));
      const auto& w = r.summary.at("width_exponent");
      EXPECT_NEAR(w.at("kappa_fixed_height").get<double>(), kappa_at_ref, 0.03 * kappa_at_ref) << where;
      EXPECT_NEAR(w.at("alpha_fixed_height").get<double>(), 1.0 / (1.0 + w.at("kappa_fixed_height").get<double>()), 1e-12) << where;
      // Where the zone's |theta| falls with height, the quadratic alone is off by more than 3 %.
      if (grid.preset != std::string("cylindrical-paper")) {
        EXPECT_GT(std::fabs(w.at("kappa").get<double>() - s.kappa), 0.03 * s.kappa) << where;
      }
      // On the paper's linear grid the quadratic's kappa is off by more than the value itself
      // (docs/design.md 9.5 quotes -2.5 and 5.0 for the true 1.5).
      if (grid.preset == std::string("linear-paper")) {
        EXPECT_GT(std::fabs(w.at("kappa").get<double>() - s.kappa), s.kappa) << where;
      }
    }
}

TEST(Analyze, ChecksPassOnTheSfsFormAndFailWithoutIt) {
  const Preset p = test::sfs_flow_preset();
  test::SfsFlow s;
  auto f = test::sfs_flow_fields(s, p);
  const auto good = analysis::analyze_fields(f, p).summary;
  for (const char* name : {"sigma12_over_sigma33_zero", "sigma13_over_sigma33_zero", "sigma22_over_sigma33_one",
                           "stress_colinear_with_strain_rate", "mu_eff_maximal_near_theta_0"})
    EXPECT_EQ(check(good, name).at("status"), "pass") << name;
  // Add a large sigma_12 everywhere: the zero-ratio check must say so.
  for (std::size_t k = 0; k < f.grid.nz(); ++k)
    for (std::size_t i = 0; i < f.grid.nx(); ++i) f.at("stress_contact")(k, i, XY) += 0.3 * f.at("stress_contact")(k, i, ZZ);
  const auto bad = analysis::analyze_fields(f, p).summary;
  EXPECT_EQ(check(bad, "sigma12_over_sigma33_zero").at("status"), "fail");
  // The alpha = alpha_W check states the smallest difference it could detect: its tolerance
  // times the difference's combined error (the kappa-precision issue, item 5).
  const json& a = check(good, "alpha_matches_alpha_W");
  const auto part = [&](const char* k) { return a.at(k).is_number() ? a.at(k).get<double>() : 0.0; };
  const double combined = std::hypot(part("difference_err"), part("difference_sys"));
  ASSERT_GT(combined, 0.0) << a.dump();
  ASSERT_TRUE(a.at("smallest_detectable_difference").is_number()) << a.dump();
  EXPECT_NEAR(a.at("smallest_detectable_difference").get<double>(), a.at("tolerance").get<double>() * combined, 1e-12 * combined);
}

TEST(Analyze, BlockErrorsRecoverTheNoiseAndCoverTheTruth) {
  // Independent noise of known variance per block: each cell's error of mu_eff must be
  // the noise over sqrt(K), and kappa and alpha_W must lie within one reported error of the
  // truth about 68 % of the time and within two about 95 % of the time.
  const Preset p = test::sfs_flow_preset();
  const int runs = 40, K = 20;
  int k1 = 0, k2 = 0, a1 = 0, a2 = 0;
  for (int seed = 1; seed <= runs; ++seed) {
    test::SfsFlow s;
    s.blocks = K, s.mu_noise = 0.03, s.v_noise = 0.02, s.seed = static_cast<unsigned>(seed);
    const auto f = test::sfs_flow_fields(s, p);
    const auto r = analysis::analyze_fields(f, p);
    const auto& w = r.summary.at("width_exponent");
    ASSERT_EQ(r.summary.at("errors").at("source"), "time blocks");
    const double dk = std::fabs(w.at("kappa").get<double>() - s.kappa) / w.at("kappa_err").get<double>();
    const double da = std::fabs(w.at("alpha_W").get<double>() - s.alpha) / w.at("alpha_W_err").get<double>();
    k1 += dk < 1.0, k2 += dk < 2.0, a1 += da < 1.0, a2 += da < 2.0;
    if (seed == 1) {
      // Per-cell errors of mu_eff in the bulk (where sigma_33 is large, mu's noise is the
      // added one): the median over the fitted cells, against 0.03 / sqrt(20).
      std::vector<double> e;
      const auto& em = r.cell_errors.at("ratio_s23");
      for (std::size_t k = 0; k < em.size(); ++k)
        if (r.nominal.cells.fitted[k] == 1.0) e.push_back(em[k]);
      std::sort(e.begin(), e.end());
      EXPECT_NEAR(e[e.size() / 2], 0.03 / std::sqrt(K), 0.15 * 0.03 / std::sqrt(K));
    }
  }
  std::printf("coverage: kappa %d %d, alpha_W %d %d of %d\n", k1, k2, a1, a2, runs);
  // Binomial spread over 40 runs: 68 % -> 27 +- 3, 95 % -> 38 +- 1.4.
  EXPECT_GE(k1, 20) << "kappa within 1 error in " << k1 << " of " << runs;
  EXPECT_LE(k1, 34) << "kappa within 1 error in " << k1 << " of " << runs;
  EXPECT_GE(k2, 34) << "kappa within 2 errors in " << k2 << " of " << runs;
  EXPECT_GE(a1, 20) << "alpha_W within 1 error in " << a1 << " of " << runs;
  EXPECT_LE(a1, 34) << "alpha_W within 1 error in " << a1 << " of " << runs;
  EXPECT_GE(a2, 34) << "alpha_W within 2 errors in " << a2 << " of " << runs;
}

TEST(Analyze, FlowErrorsCoverTheTruthWhenBlocksRemember) {
  // Noise with memory: each cell's noise an AR(1) series over the 20 blocks, lag-1
  // correlation 0.6 (the variance of a mean 3.7 times the independent blocks' estimate). The
  // flow's profile errors carry the blocks' memory (analysis/block_memory.hpp): alpha_W and W
  // at mid-height within one reported error of the truth about 68 % of the time, within two
  // about 95 %. Without the memory (the factor held at 1) alpha_W fell within one error in 17
  // and within two in 35 of the 40 runs, W in 19 and 32: the test fails.
  const Preset p = test::sfs_flow_preset();
  const int runs = 40, K = 20;
  int a1 = 0, a2 = 0, w1 = 0, w2 = 0;
  for (int seed = 1; seed <= runs; ++seed) {
    test::SfsFlow s;
    s.blocks = K, s.mu_noise = 0.03, s.v_noise = 0.02, s.memory = 0.6, s.seed = static_cast<unsigned>(seed);
    const auto r = analysis::analyze_fields(test::sfs_flow_fields(s, p), p);
    const auto& w = r.summary.at("width_exponent");
    const auto& zone = r.summary.at("shear_zone");
    const double z = zone.at("z_mid").get<double>();
    const double W_true = test::synthetic_sheets(s, p).W(z);
    const double da = std::fabs(w.at("alpha_W").get<double>() - s.alpha) / w.at("alpha_W_err").get<double>();
    const double dw = std::fabs(zone.at("width_mid").get<double>() - W_true) / zone.at("width_mid_err").get<double>();
    a1 += da < 1.0, a2 += da < 2.0, w1 += dw < 1.0, w2 += dw < 2.0;
    EXPECT_GT(r.summary.at("errors").at("memory").at("factor").get<double>(), 1.0);
  }
  std::printf("coverage with memory: alpha_W %d %d, W_mid %d %d of %d\n", a1, a2, w1, w2, runs);
  EXPECT_GE(a1, 20) << "alpha_W within 1 error in " << a1 << " of " << runs;
  EXPECT_LE(a1, 34) << "alpha_W within 1 error in " << a1 << " of " << runs;
  EXPECT_GE(a2, 34) << "alpha_W within 2 errors in " << a2 << " of " << runs;
  EXPECT_GE(w1, 20) << "W_mid within 1 error in " << w1 << " of " << runs;
  EXPECT_LE(w1, 34) << "W_mid within 1 error in " << w1 << " of " << runs;
  EXPECT_GE(w2, 34) << "W_mid within 2 errors in " << w2 << " of " << runs;
}

TEST(Analyze, EveryHeadlineNumberSaysWhichErrorDominatesIt) {
  // errors.dominant: for each headline number its errors as the summary gives them, the
  // estimate that gave the statistical one and the budget's largest source, and the larger.
  const Preset p = test::sfs_flow_preset();
  test::SfsFlow s;
  s.blocks = 20, s.mu_noise = 0.03, s.v_noise = 0.02, s.memory = 0.6, s.seed = 3;
  const auto r = analysis::analyze_fields(test::sfs_flow_fields(s, p), p);
  const auto& d = r.summary.at("errors").at("dominant");
  ASSERT_EQ(d.size(), analysis::budget_headlines().size() + 1);
  const std::set<std::string> sources = {"time blocks", "time blocks, widened for their memory", "merged pairs of blocks",
                                         "tiles of cells"};
  for (const auto& e : d) {
    const std::string q = e.at("quantity");
    const auto ptr = json::json_pointer(q);
    const std::string leaf = q.substr(q.rfind('/') + 1);
    const auto& o = r.summary.at(ptr.parent_pointer());
    EXPECT_EQ(e.at("statistical"), o.at(leaf + "_err")) << q;
    EXPECT_EQ(e.at("systematic"), o.at(leaf + "_sys")) << q;
    EXPECT_TRUE(sources.count(e.at("statistical_source").get<std::string>())) << e.dump();
    const bool stat_larger = e.at("statistical").get<double>() >= e.at("systematic").get<double>();
    EXPECT_EQ(e.at("dominant"), stat_larger ? "statistical" : "systematic") << e.dump();
    if (q != "/shear_zone/width_mid") {
      EXPECT_TRUE(e.at("systematic_source").is_string()) << e.dump();
      EXPECT_LE(e.at("systematic_source_half_range").get<double>(), e.at("systematic").get<double>() * (1 + 1e-12)) << e.dump();
    }
  }
  // The flow's profile remembers its blocks here, so its error is the widened blocks' or the
  // merged pairs', never the plain blocks'.
  for (const auto& e : d) {
    if (e.at("quantity") == "/width_exponent/alpha_W" || e.at("quantity") == "/shear_zone/width_mid") {
      EXPECT_NE(e.at("statistical_source"), "time blocks") << e.dump();
    }
  }
}

TEST(Analyze, WithoutBlocksErrorsComeFromCellsAndSaySo) {
  const Preset p = test::sfs_flow_preset();
  test::SfsFlow s;
  s.mu_noise = 0.01;
  const auto r = analysis::analyze_fields(test::sfs_flow_fields(s, p), p);
  EXPECT_EQ(r.summary.at("errors").at("source"), "cells");
  EXPECT_TRUE(r.summary.at("width_exponent").at("kappa_err").is_number());
  EXPECT_TRUE(r.summary.at("time_axis").at("series").empty());
}

TEST(Analyze, SystematicBudgetListsEverySource) {
  const Preset p = test::sfs_flow_preset();
  test::SfsFlow s;
  s.blocks = 10, s.mu_noise = 0.02;
  const auto r = analysis::analyze_fields(test::sfs_flow_fields(s, p), p);
  const auto& src = r.summary.at("systematics").at("sources");
  for (const char* name : {"I_cut", "wall_margin", "surface_margin", "smoothing", "height_origin", "sheet_width", "sheet_centre"}) {
    ASSERT_TRUE(src.contains(name)) << name;
    EXPECT_TRUE(src.at(name).at("half_range").contains("kappa")) << name;
  }
  EXPECT_TRUE(r.summary.at("width_exponent").at("kappa_sys").is_number());
}

TEST(Analyze, SystematicShiftsCountBeyondTheirPairedNoise) {
  // A shift Delta with paired error sigma counts as sign(Delta) sqrt(max(0, Delta^2 - sigma^2)).
  EXPECT_DOUBLE_EQ(analysis::shift_beyond_noise(-5.0, 3.0), -4.0);
  EXPECT_DOUBLE_EQ(analysis::shift_beyond_noise(2.0, 3.0), 0.0);
  EXPECT_DOUBLE_EQ(analysis::shift_beyond_noise(2.0, std::nan("")), 2.0);
  EXPECT_DOUBLE_EQ(analysis::shift_beyond_noise(2.0, 0.0), 2.0);
  const Preset p = test::sfs_flow_preset();
  const json nominal = {{"width_exponent", {{"kappa", 2.0}}}};
  const std::vector<analysis::Variant> variants = {{"wall_margin", "1", p}, {"wall_margin", "3", p}, {"smoothing", "0", p}};
  const std::vector<json> values = {{{"width_exponent", {{"kappa", 3.0}}}},
                                    {{"width_exponent", {{"kappa", 1.5}}}},
                                    {{"width_exponent", {{"kappa", 2.4}}}}};
  const std::string k = "/width_exponent/kappa";
  const auto b = analysis::systematic_budget(nominal, variants, values, {{{k, 0.6}}, {{k, 0.5}}, {}});
  // wall_margin: +1 beyond 0.6 is +0.8, -0.5 within 0.5 is 0: half-range 0.4 (raw 0.75).
  EXPECT_DOUBLE_EQ(b.sources.at("wall_margin").at("half_range").at("kappa").get<double>(), 0.4);
  EXPECT_DOUBLE_EQ(b.sources.at("wall_margin").at("raw_half_range").at("kappa").get<double>(), 0.75);
  EXPECT_DOUBLE_EQ(b.sources.at("wall_margin").at("variants").at(0).at("kappa_shift_err").get<double>(), 0.6);
  // smoothing: no paired error known, so its shift counts whole.
  EXPECT_DOUBLE_EQ(b.sources.at("smoothing").at("half_range").at("kappa").get<double>(), 0.2);
  EXPECT_TRUE(b.sources.at("smoothing").at("variants").at(0).at("kappa_shift_err").is_null());
  EXPECT_NEAR(b.total.at(k), std::hypot(0.4, 0.2), 1e-15);
}

TEST(Analyze, PairedShiftErrorsCancelTheNoiseBothPassesShare) {
  // Two passes over the same resamples that differ by a constant have no shift noise; one
  // that adds its own independent noise has that noise's jackknife error.
  std::vector<json> base, same, noisy;
  std::mt19937 rng(5);
  std::normal_distribution<double> shared(0.0, 1.0), own(0.0, 0.1);
  for (int i = 0; i < 20; ++i) {
    const double q = shared(rng);
    base.push_back({{"q", q}});
    same.push_back({{"q", q + 0.3}});
    noisy.push_back({{"q", q + own(rng)}});
  }
  EXPECT_NEAR(analysis::paired_shift_errors(base, same).at("/q"), 0.0, 1e-12);
  const double e = analysis::paired_shift_errors(base, noisy).at("/q");
  EXPECT_GT(e, 0.1 * std::sqrt(19.0) * 0.6);  // the jackknife of 20 values of sd 0.1 is about 0.1 sqrt(19)
  EXPECT_LT(e, 0.1 * std::sqrt(19.0) * 1.4);
  EXPECT_LT(e, analysis::jackknife_errors(base).at("/q") / 3.0);
  EXPECT_THROW((void)analysis::paired_shift_errors(base, std::vector<json>(3)), RuntimeError);
  // A number missing from one pair has no paired error (its shift then counts whole).
  auto gap = same;
  gap[4] = json{{"other", 1.0}};
  EXPECT_FALSE(analysis::paired_shift_errors(base, gap).contains("/q"));
}

TEST(Analyze, ARealSystematicShiftSurvivesItsNoise) {
  // The height origin moves alpha_W by a known amount in an exact flow. With noise on the
  // flow, that shift must still be counted, nearly whole, beyond its paired noise (which must
  // be smaller than the value's own error); and no source's half-range may exceed its raw one.
  const Preset p = test::sfs_flow_preset("quick");
  test::SfsFlow exact;
  exact.blocks = 10;
  const auto r0 = analysis::analyze_fields(test::sfs_flow_fields(exact, p), p);
  const auto& h0 = r0.summary.at("systematics").at("sources").at("height_origin");
  const double shift = h0.at("half_range").at("alpha_W").get<double>();
  ASSERT_GT(shift, 0.005);
  EXPECT_DOUBLE_EQ(shift, h0.at("raw_half_range").at("alpha_W").get<double>());  // identical blocks: no noise
  test::SfsFlow s = exact;
  s.blocks = 20, s.v_noise = 0.01, s.mu_noise = 0.02, s.seed = 7;
  const auto r = analysis::analyze_fields(test::sfs_flow_fields(s, p), p);
  const auto& sources = r.summary.at("systematics").at("sources");
  const auto& h = sources.at("height_origin");
  const double err = h.at("variants").at(0).at("alpha_W_shift_err").get<double>();
  EXPECT_GT(err, 0.0);
  EXPECT_LT(err, r.summary.at("width_exponent").at("alpha_W_err").get<double>());  // the noise both passes share cancels
  EXPECT_NEAR(h.at("half_range").at("alpha_W").get<double>(), shift, 0.3 * shift);
  for (const auto& [name, src] : sources.items())
    for (const auto& [q, half] : src.at("half_range").items())
      EXPECT_LE(half.get<double>(), src.at("raw_half_range").at(q).get<double>() * (1 + 1e-12)) << name << " " << q;
}

TEST(Analyze, HeightOriginMovesAlphaW) {
  // The origin of z is one convention for W(z) and the sheets alike: measured from the
  // floor grains' centres instead of their top, the same flow gives another alpha_W.
  const Preset top = test::sfs_flow_preset("quick");
  const Preset centres = test::sfs_flow_preset("quick", {"analysis.height_origin=floor_centres"});
  test::SfsFlow s;
  const auto f = test::sfs_flow_fields(s, top);
  const double a_top = analysis::analyze_fields(f, top).summary.at("width_exponent").at("alpha_W");
  const double a_cen = analysis::analyze_fields(f, centres).summary.at("width_exponent").at("alpha_W");
  EXPECT_NEAR(a_top, s.alpha, 1e-3);
  EXPECT_GT(std::fabs(a_cen - a_top), 0.01);
}

TEST(Analyze, CylinderChecksOfTheLinearCellAreNotApplicable) {
  const Preset p = test::sfs_flow_preset("cylindrical-paper");
  const auto r = analysis::analyze_fields(test::sfs_flow_fields(test::SfsFlow{}, p), p);
  EXPECT_EQ(check(r.summary, "alpha_matches_alpha_W").at("status"), "not applicable");
  EXPECT_TRUE(check(r.summary, "alpha_matches_alpha_W").at("pass").is_null());
  EXPECT_FALSE(check(r.summary, "alpha_matches_alpha_W").at("reason").get<std::string>().empty());
  EXPECT_EQ(check(r.summary, "sigma22_over_sigma33_one").at("status"), "pass");
}

TEST(Analyze, StageWritesAnalysisFilesThatReadBack) {
  const Preset p = test::sfs_flow_preset();
  test::TempDir dir;
  RunFolder run(dir.path());
  run.create();
  test::SfsFlow s;
  s.blocks = 5, s.mu_noise = 0.01;
  write_fields(run.fields(), test::sfs_flow_fields(s, p));
  analysis::analyze_stage(p, run, run.dir());
  ASSERT_TRUE(std::filesystem::exists(run.analysis()));
  const auto j = json::parse(read_text(run.dir() / "analysis.json"));
  for (const auto& c : j["summary"]["checks"])
    for (const char* k : {"value", "tolerance", "status", "rule", "decisive"}) EXPECT_TRUE(c.contains(k)) << k;
  EXPECT_NEAR(j["summary"]["width_exponent"]["alpha_W"].get<double>(), s.alpha, 0.02);
  const auto back = analysis::read_analysis(run.analysis());
  EXPECT_EQ(back.summary, j["summary"]);
  EXPECT_EQ(back.cells.theta.size(), back.cells.nx * back.cells.nz);
  EXPECT_EQ(back.cell_errors.at("ratio_s23").size(), back.cells.theta.size());
  EXPECT_FALSE(back.width.z.empty());
  write_text_atomic(run.dir() / "bad.h5", "not hdf5");
  EXPECT_THROW((void)analysis::read_analysis(run.dir() / "bad.h5"), RuntimeError);
}

TEST(Analyze, TimeAxisSeesAGrowingZone) {
  // Blocks whose flow widens with time: W at mid-height follows, the steady-state time
  // is after the window's start, and the report is warned.
  const Preset p = test::sfs_flow_preset();
  test::SfsFlow s;
  s.blocks = 10;
  auto f = test::growing_zone_fields(s, p, 5);  // grows, then steady
  const auto r = analysis::analyze_fields(f, p);
  const auto& t = r.summary.at("time_axis");
  ASSERT_EQ(t.at("series").size(), 10u);
  EXPECT_LT(t.at("series")[0].at("W_mid").get<double>(), t.at("series")[9].at("W_mid").get<double>());
  ASSERT_TRUE(t.at("steady").at("since").is_number());
  EXPECT_EQ(t.at("steady").at("since").get<double>(), f.blocks[5].t_start);
  EXPECT_TRUE(t.at("steady").at("transient").get<bool>());
  // The growth fills half the window, as far as the steady-state rule looks: it says so.
  ASSERT_FALSE(t.at("warnings").empty());
  EXPECT_NE(t.at("warnings").dump().find("may not be steady"), std::string::npos) << t.at("warnings").dump();
}

TEST(Analyze, WarningsQuoteTheSteadyTimeToItsBlockSoThatItCanBeTypedBack) {
  // A zone that grows for 4 of 10 blocks, whose sample times have no short decimal form
  // (each a third of t0 late): the warning quotes the steady time to the blocks' length,
  // rounded down, and that value set as analysis.window_start drops just the unsteady blocks.
  Preset p = test::sfs_flow_preset();
  test::SfsFlow s;
  s.blocks = 10;
  auto f = test::growing_zone_fields(s, p, 4);
  for (auto& b : f.blocks) b.t_start += 1.0 / 3.0, b.t_end += 1.0 / 3.0;
  f = analysis::window_from(f, f.blocks.front().t_start, "test");
  const auto whole = analysis::analyze_fields(f, p);
  const auto& t = whole.summary.at("time_axis");
  const std::string text = t.at("warnings").dump();
  const std::smatch m = [&] {
    std::smatch found;
    static const std::regex settles("settles only from t = ([-0-9.e+]+) t0 \\(window from ([-0-9.e+]+) t0\\).*window_start = ([-0-9.e+]+) ");
    EXPECT_TRUE(std::regex_search(text, found, settles)) << text;
    return found;
  }();
  ASSERT_EQ(m.size(), 4u) << text;
  const double since = t.at("steady").at("since").get<double>(), quoted = std::stod(m[1].str());
  EXPECT_EQ(since, f.blocks[4].t_start);
  const double block = (f.blocks.back().t_end - f.blocks.front().t_start) / 10.0;
  EXPECT_LE(quoted, since);
  EXPECT_GT(quoted, since - block / 10.0);
  EXPECT_EQ(m[1].str(), m[3].str());
  // To the blocks' length (their two significant digits): no more decimals than that.
  const auto decimals = [](const std::string& x) { const auto dot = x.find('.'); return dot == std::string::npos ? 0 : static_cast<int>(x.size() - dot - 1); };
  EXPECT_LE(decimals(m[1].str()), std::max(0, 1 - static_cast<int>(std::floor(std::log10(block))))) << m[1].str();
  EXPECT_LE(decimals(m[2].str()), std::max(0, 1 - static_cast<int>(std::floor(std::log10(block))))) << m[2].str();
  // No number in any warning carries six or more significant digits (std::to_string's).
  static const std::regex number("[0-9]+\\.[0-9]+");
  for (std::sregex_iterator it(text.begin(), text.end(), number), end; it != end; ++it) {
    std::string digits = it->str();
    digits.erase(std::remove(digits.begin(), digits.end(), '.'), digits.end());
    digits.erase(0, digits.find_first_not_of('0'));
    EXPECT_LT(digits.size(), 6u) << it->str() << " in " << text;
  }
  // Typed back, the quoted time keeps the steady blocks and drops the others.
  p.analysis.window_start = std::stod(m[3].str());
  const auto late = analysis::analyze_fields(f, p);
  EXPECT_DOUBLE_EQ(late.summary.at("errors").at("blocks").get<double>(), 6.0);
  EXPECT_EQ(late.summary.at("time_axis").at("warnings").dump().find("settles"), std::string::npos);
}

TEST(Analyze, SteadyStartFindsTransientsNotNoise) {
  // Synthetic series of 20 blocks against what the rule must tell apart (2000 series each; a
  // rule that walks back from the end to the first block beyond 2 sd, as this one replaced,
  // flags 61 % of the white-noise series).
  std::mt19937_64 rng(1215);
  std::normal_distribution<double> noise(0.0, 1.0);
  const int series = 2000;
  int flagged = 0, found = 0;
  std::vector<std::size_t> cuts;
  for (int k = 0; k < series; ++k) {
    std::vector<double> white(20), decaying(20);
    for (std::size_t i = 0; i < 20; ++i) {
      white[i] = 10.0 + noise(rng);
      decaying[i] = 10.0 + 5.0 * std::exp(-static_cast<double>(i) / 2.0) + noise(rng);
    }
    const auto w = analysis::steady_start(white);
    flagged += w.transient;
    if (!w.transient) {
      EXPECT_EQ(w.first, 0u);
    }
    const auto d = analysis::steady_start(decaying);
    found += d.transient;
    if (d.transient) cuts.push_back(d.first);
  }
  // White noise: steady from the first block but in about 4 % of series.
  EXPECT_LT(flagged, series * 8 / 100);
  // A transient 5 sd high decaying over 2 blocks: found in about 95 %, cut where it has
  // fallen to about one sd (block 3 in the median).
  ASSERT_GT(found, series * 90 / 100);
  std::sort(cuts.begin(), cuts.end());
  const std::size_t median_cut = cuts[cuts.size() / 2];
  EXPECT_GE(median_cut, 2u);
  EXPECT_LE(median_cut, 5u);
  // Non-finite blocks are skipped; too few finite ones judge nothing.
  const double nan = std::nan("");
  const auto s = analysis::steady_start({nan, 20.0, 20.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, nan, 10.0});
  EXPECT_TRUE(s.transient);
  EXPECT_EQ(s.first, 3u);
  EXPECT_EQ(s.mean, 10.0);
  EXPECT_EQ(analysis::steady_start({nan, 1.0, 2.0}).first, 3u);
  // Without a transient the series is steady from its first block, finite or not.
  const auto flat = analysis::steady_start({nan, 10.0, 10.5, 9.5, 10.0, 10.5, 9.5});
  EXPECT_FALSE(flat.transient);
  EXPECT_EQ(flat.first, 0u);
}

TEST(Analyze, ASteadyFlowSampledAfterTheWindowOpensIsNotWarned) {
  // A run's first sample comes a little after sampling.t_start, and so does its first block:
  // a steady flow is steady from its first block, which is no later start.
  const Preset p = test::sfs_flow_preset();
  test::SfsFlow s;
  s.blocks = 10;
  auto f = test::sfs_flow_fields(s, p);
  for (auto& b : f.blocks) b.t_start += 0.02, b.t_end += 0.02;
  const auto r = analysis::analyze_fields(f, p);
  const auto& t = r.summary.at("time_axis");
  EXPECT_FALSE(t.at("steady").at("transient").get<bool>());
  EXPECT_EQ(t.at("steady").at("since").get<double>(), f.blocks[0].t_start);
  EXPECT_EQ(t.at("warnings").dump().find("steady"), std::string::npos) << t.at("warnings").dump();
}

TEST(Analyze, WindowStartDropsTheBlocksBeforeSteadyFlow) {
  // A growing zone as in TimeAxisSeesAGrowingZone, for 4 of 10 blocks, analysed from the time
  // W settles: the unsteady blocks are gone from the averages and the warning with them.
  Preset p = test::sfs_flow_preset();
  test::SfsFlow s;
  s.blocks = 10;
  auto f = test::growing_zone_fields(s, p, 4);
  // The whole window's fields as sfsreport writes them: the blocks' means.
  f = analysis::window_from(f, f.blocks.front().t_start, "test");
  const auto whole = analysis::analyze_fields(f, p);
  ASSERT_FALSE(whole.summary.at("time_axis").at("warnings").empty());
  const double since = whole.summary.at("time_axis").at("steady").at("since").get<double>();
  p.analysis.window_start = since;
  const auto late = analysis::analyze_fields(f, p);
  const auto& t = late.summary.at("time_axis");
  // The time axis still covers every block, so the steady time does not move with the trim.
  EXPECT_EQ(t.at("series").size(), 10u);
  EXPECT_EQ(t.at("steady").at("since").get<double>(), since);
  EXPECT_TRUE(t.at("warnings").empty()) << t.at("warnings").dump();
  EXPECT_DOUBLE_EQ(t.at("steady").at("analysed_from").get<double>(), since);
  EXPECT_EQ(since, f.blocks[4].t_start);
  EXPECT_DOUBLE_EQ(late.summary.at("errors").at("blocks").get<double>(), 6.0);
  // W at mid-height is the steady 8 d of the later blocks, not pulled down by the early ones.
  const double w_whole = whole.summary.at("shear_zone").at("width_mid").get<double>();
  const double w_late = late.summary.at("shear_zone").at("width_mid").get<double>();
  EXPECT_GT(w_late, w_whole);
  EXPECT_NEAR(w_late, t.at("steady").at("W_mid_steady").get<double>(), 0.05 * w_late);
}

TEST(Analyze, RigidRotationInTheCylinderHasNoStrainRate) {
  // omega = Omega everywhere (v_phi = Omega r): no cell shears and none is in the zone; an
  // implementation using d v_phi / dr would see gamma_dot = Omega everywhere.
  const Preset p = parse_preset(load_preset_json("cylindrical-paper", {"analysis.min_samples=1"}));
  Fields f;
  f.grid.geometry = GeometryType::cylindrical;
  for (int i = 0; i < 40; ++i) f.grid.x.push_back(0.9 * (i + 0.5));
  for (int k = 0; k < 20; ++k) f.grid.z.push_back(0.9 * (k + 0.5));
  f.grid.spacing = 0.9, f.grid.extent_y = 2 * std::numbers::pi, f.samples = 10;
  for (const auto* n : {"grain_samples", "packing_fraction", "velocity", "stress_contact", "stress_kinetic", "omega"})
    f.add(n);
  const double Omega = p.driving.omega;
  for (std::size_t k = 0; k < 20; ++k)
    for (std::size_t i = 0; i < 40; ++i) {
      f.at("grain_samples")(k, i) = 100, f.at("packing_fraction")(k, i) = 0.6;
      f.at("velocity")(k, i, 1) = Omega * f.grid.x[i];
      f.at("omega")(k, i) = Omega;
      for (int q = 0; q < 3; ++q) f.at("stress_contact")(k, i, q) = 10.0;
    }
  const auto r = analysis::analyze_fields(f, p);
  EXPECT_EQ(r.summary["cells"]["zone"], 0);
  double gmax = 0;
  for (double g : r.nominal.cells.gamma_dot)
    if (!std::isnan(g)) gmax = std::max(gmax, g);
  EXPECT_LT(gmax, 1e-12 * Omega);  // round-off of the smoothing, against Omega
}

TEST(Resampling, LeaveOneOutIsTheMeanOfTheOtherBlocks) {
  const Preset p = test::sfs_flow_preset();
  test::SfsFlow s;
  s.blocks = 4, s.mu_noise = 0.05;
  const auto f = test::sfs_flow_fields(s, p);
  const auto g = analysis::leave_one_out(f, 2);
  const auto& a = g.at("stress_contact").values();
  for (std::size_t n = 0; n < a.size(); n += 97) {
    const double m = (f.blocks[0].at("stress_contact").values()[n] + f.blocks[1].at("stress_contact").values()[n] +
                      f.blocks[3].at("stress_contact").values()[n]) / 3.0;
    EXPECT_NEAR(a[n], m, 1e-12 * (1 + std::fabs(m)));
  }
  // Counts are scaled to the whole window, so masks do not change.
  EXPECT_NEAR(g.at("grain_samples").values()[100], f.at("grain_samples").values()[100], 1e-9);
  // The jackknife of a mean is the standard error of the mean.
  std::vector<json> reps;
  const double xs[4] = {1.0, 2.0, 4.0, 7.0};
  for (int b = 0; b < 4; ++b) {
    double m = 0;
    for (int c = 0; c < 4; ++c)
      if (c != b) m += xs[c] / 3.0;
    reps.push_back({{"q", m}});
  }
  const double mean = 3.5;
  double s2 = 0;
  for (double x : xs) s2 += (x - mean) * (x - mean);
  EXPECT_NEAR(analysis::jackknife_errors(reps).at("/q"), std::sqrt(s2 / 3.0 / 4.0), 1e-12);
}

TEST(Resampling, WindowFromIsAWindowOfTheLaterBlocks) {
  const Preset p = test::sfs_flow_preset();
  test::SfsFlow s;
  s.blocks = 4, s.mu_noise = 0.05;
  const auto f = test::sfs_flow_fields(s, p);
  const auto g = analysis::window_from(f, f.blocks[1].t_start, "analysis.window_start");
  ASSERT_EQ(g.blocks.size(), 3u);
  EXPECT_EQ(g.t_start, f.blocks[1].t_start);
  EXPECT_EQ(g.t_end, f.blocks[3].t_end);
  EXPECT_EQ(g.samples, f.blocks[1].samples + f.blocks[2].samples + f.blocks[3].samples);
  const auto& a = g.at("stress_contact").values();
  for (std::size_t n = 0; n < a.size(); n += 97) {
    double m = 0;
    for (std::size_t b = 1; b < 4; ++b) m += f.blocks[b].at("stress_contact").values()[n] / 3.0;
    EXPECT_NEAR(a[n], m, 1e-12 * (1 + std::fabs(m)));
  }
  // Counts are the kept blocks' own: a shorter window has fewer grain samples.
  for (std::size_t n = 0; n < g.at("grain_samples").values().size(); n += 7) {
    double c = 0;
    for (std::size_t b = 1; b < 4; ++b) c += f.blocks[b].at("grain_samples").values()[n];
    EXPECT_NEAR(g.at("grain_samples").values()[n], c, 1e-9 * (1 + c));
  }
  // From the window's own start: the window itself.
  const auto all = analysis::window_from(f, f.t_start, "analysis.window_start");
  EXPECT_EQ(all.blocks.size(), 4u);
  for (std::size_t n = 0; n < a.size(); n += 97)
    EXPECT_NEAR(all.at("stress_contact").values()[n], f.at("stress_contact").values()[n], 1e-12 * (1 + std::fabs(a[n])));
  // A start off a block boundary keeps the blocks whose middle is at or after it: just past a
  // boundary, or up to half a block early, the window starts at that boundary.
  const double half = 0.5 * (f.blocks[1].t_end - f.blocks[1].t_start);
  for (const double t : {f.blocks[1].t_start + 1e-9, f.blocks[1].t_start - 0.99 * half, f.blocks[1].t_start + 0.99 * half})
    EXPECT_EQ(analysis::window_from(f, t, "analysis.window_start").t_start, f.blocks[1].t_start) << t;
  EXPECT_EQ(analysis::window_from(f, f.blocks[1].t_start + 1.01 * half, "analysis.window_start").t_start, f.blocks[2].t_start);
  // One block left cannot give errors: refused, naming the key.
  try {
    (void)analysis::window_from(f, f.blocks[3].t_start, "analysis.window_start");
    ADD_FAILURE() << "one block was accepted";
  } catch (const sfs::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("analysis.window_start"), std::string::npos) << e.what();
  }
}

TEST(Resampling, SpatialTilesSpreadOverTheCrossSectionForAnyWidth) {
  // A tile that held one column of patches would leave one range of theta out: the spatial
  // jackknife would then measure the fit's leverage, not the cells' shared noise.
  for (const std::size_t nx : {14u, 27u, 46u, 64u, 128u}) {
    const std::size_t nz = 24, patch = 4, tiles = 16;
    const auto t = sfs::analysis::spatial_tiles(nz, nx, patch, tiles);
    ASSERT_EQ(t.size(), nz * nx);
    const std::size_t px = (nx + patch - 1) / patch;
    for (int g = 0; g < static_cast<int>(tiles); ++g) {
      std::set<std::size_t> columns;
      std::set<std::pair<std::size_t, std::size_t>> patches;
      for (std::size_t iz = 0; iz < nz; ++iz)
        for (std::size_t ix = 0; ix < nx; ++ix)
          if (t[iz * nx + ix] == g) columns.insert(ix / patch), patches.insert({iz / patch, ix / patch});
      EXPECT_FALSE(patches.empty()) << "nx " << nx << " tile " << g;
      // A tile of three or more patches spans at least half the width (a plain row-major deal
      // of 16 columns of patches put all six of a tile's patches in one column).
      if (patches.size() >= 3) {
        EXPECT_GE(*columns.rbegin() - *columns.begin() + 1, (px + 1) / 2) << "nx " << nx << " tile " << g;
      }
    }
  }
}
