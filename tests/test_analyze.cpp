// `analyze` end to end on synthetic fields.h5 files written by the test: a flow
// v = V/2 erf(x / W(z)) with W = W0 (z/H)^alpha and a stress field in the SFS form with a
// chosen mu(theta). The analysis must recover alpha from W(z), kappa from the stresses,
// the zero ratios, and pass its own checks.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "analysis/analyze.hpp"
#include "analysis/sfs_basis.hpp"
#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/fields.hpp"
#include "core/units.hpp"
#include "core/preset.hpp"
#include "sfs_flow_fixture.hpp"
#include "test_util.hpp"

using namespace sfs;

namespace {

using Synthetic = test::SfsFlow;
Preset synthetic_preset() { return test::sfs_flow_preset(); }
Fields synthetic_fields(const Synthetic& s, const Preset& p) { return test::sfs_flow_fields(s, p); }

const analysis::Check& check(const analysis::AnalysisResult& r, const std::string& name) {
  for (const auto& c : r.checks)
    if (c.name == name) return c;
  throw std::runtime_error("no check " + name);
}

}  // namespace

TEST(Analyze, CurvatureConvergesWithTheGrid) {
  // theta is a finite difference: its error is O((h/z)^2) and largest in the bottom rows,
  // where |theta| is largest and weighs most in the curvature. Halving h shrinks the
  // bias of kappa about fourfold.
  const Preset p = synthetic_preset();
  Synthetic coarse, fine;
  fine.h = 0.45;
  const double k1 = analysis::analyze_fields(synthetic_fields(coarse, p), p).exponent.kappa;
  const double k2 = analysis::analyze_fields(synthetic_fields(fine, p), p).exponent.kappa;
  EXPECT_LT(std::fabs(k1 - coarse.kappa), 0.2 * coarse.kappa) << k1;
  EXPECT_LT(std::fabs(k2 - fine.kappa), 0.5 * std::fabs(k1 - coarse.kappa)) << k2;
}

TEST(Analyze, RecoversWidthExponentCurvatureAndZeroRatios) {
  Synthetic s;
  s.h = 0.45;
  const Preset p = synthetic_preset();
  const auto r = analysis::analyze_fields(synthetic_fields(s, p), p);
  // W(z): alpha_W from the erf fits.
  ASSERT_TRUE(r.width.law.ok);
  EXPECT_NEAR(r.width.law.exponent, s.alpha, 0.02);
  EXPECT_GE(r.width.law.n, 10);
  // mu(theta) curvature.
  EXPECT_NEAR(r.inside_even[4].a, s.mu0, 0.01);
  EXPECT_NEAR(r.exponent.kappa, s.kappa, 0.08 * s.kappa);
  EXPECT_NEAR(r.inside_even[3].a, 1.0, 0.01);  // sigma22 / sigma33
  EXPECT_NEAR(r.inside_even[0].a, 0.9, 0.01);  // sigma11 / sigma33
  EXPECT_TRUE(check(r, "sigma12_over_sigma33_zero").pass);
  EXPECT_TRUE(check(r, "sigma13_over_sigma33_zero").pass);
  EXPECT_TRUE(check(r, "sigma22_over_sigma33_one").pass);
  EXPECT_TRUE(check(r, "mu_eff_maximal_near_theta_0").pass);
  // mu follows theta here by construction.
  EXPECT_GT(r.r2_theta, 0.9);
  EXPECT_LT(r.colinearity_inside, 0.05);
}

TEST(Analyze, ChecksFailWhenTheStressIsNotOfTheSfsForm) {
  Synthetic s;
  const Preset p = synthetic_preset();
  auto f = synthetic_fields(s, p);
  // Add a large sigma_12 everywhere: the zero-ratio check must say so.
  for (std::size_t k = 0; k < f.grid.nz(); ++k)
    for (std::size_t i = 0; i < f.grid.nx(); ++i) f.at("stress_contact")(k, i, XY) += 0.3 * f.at("stress_contact")(k, i, ZZ);
  const auto r = analysis::analyze_fields(f, p);
  EXPECT_FALSE(check(r, "sigma12_over_sigma33_zero").pass);
}

TEST(Analyze, StageWritesAnalysisFilesThatNameTheirChecks) {
  const Preset p = synthetic_preset();
  test::TempDir dir;
  RunFolder run(dir.path());
  run.create();
  write_fields(run.fields(), synthetic_fields(Synthetic{}, p));
  analysis::analyze_stage(p, run);
  ASSERT_TRUE(std::filesystem::exists(run.analysis()));
  const auto j = nlohmann::json::parse(read_text(run.dir() / "analysis.json"));
  EXPECT_EQ(j["summary"]["checks"].size(), 5u);
  for (const auto& c : j["summary"]["checks"]) {
    EXPECT_TRUE(c.contains("value"));
    EXPECT_TRUE(c.contains("tolerance"));
    EXPECT_TRUE(c.contains("pass"));
  }
  const double alpha_w = j["summary"]["width_exponent"]["alpha_W"];
  EXPECT_NEAR(alpha_w, 0.4, 0.02);
  // analysis.h5 reads back with the same maps and summary.
  const auto back = analysis::read_analysis(run.analysis());
  EXPECT_EQ(back.summary, j["summary"]);
  EXPECT_EQ(back.cells.nx, 54u);
  EXPECT_EQ(back.cells.theta.size(), back.cells.nx * back.cells.nz);
  EXPECT_FALSE(back.width.z.empty());
  write_text_atomic(run.dir() / "bad.h5", "not hdf5");
  EXPECT_THROW((void)analysis::read_analysis(run.dir() / "bad.h5"), RuntimeError);
}

TEST(Analyze, NoisyStressesKeepKappaWithinItsError) {
  // With noise on mu, the fitted kappa lies within ~2 of its standard errors of the truth.
  const Preset p = synthetic_preset();
  int within = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    Synthetic s;
    s.noise = 0.01, s.seed = seed, s.h = 0.45;
    const auto r = analysis::analyze_fields(synthetic_fields(s, p), p);
    // The grid bias (~5 % at h = 0.45, previous test) adds to the statistical error.
    within += std::fabs(r.exponent.kappa - s.kappa) < 2.0 * r.exponent.kappa_err + 0.06 * s.kappa;
  }
  EXPECT_GE(within, 18);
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
  EXPECT_EQ(r.summary()["cells"]["zone"], 0);
  double gmax = 0;
  for (double g : r.cells.gamma_dot)
    if (!std::isnan(g)) gmax = std::max(gmax, g);
  EXPECT_LT(gmax, 1e-12 * Omega);  // round-off of the smoothing, against Omega
}
