// The engine against LAMMPS over realisations, in the small-cell form of the fidelity issue's
// comparison (slow: about 10 minutes on 2 cores). validation/engine_vs_lammps_small.sh builds
// five seeds of a small slow soft linear cell with the engine, gives each settled packing to
// Debian's lmp, and shears it there with the same settings; validation/engine_pair compares the
// time-averaged W(z) and granular temperature T(z) of each pair. Trajectories from one packing
// part by round-off within a few t0, so each pair's difference is one draw of the run-to-run
// scatter: the engines agree when the mean difference over the seeds is within what that
// scatter allows.
//
// The decision, for W and for T: the difference averaged over the heights, one number per
// seed, is Student-t distributed with N − 1 degrees of freedom about the engines' true mean
// difference; at each height too, with the family of heights held to the same false-alarm
// rate (Bonferroni). A mean beyond the two-sided 99 % point of either is a difference of the
// engines the scatter cannot explain, and the test fails with the table. The record of the
// full comparison (tens of seeds, both regimes) is docs/validation.md's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"
#include "test_util.hpp"

namespace {

using nlohmann::json;

/// Student's t density with nu degrees of freedom.
double t_density(double t, double nu) {
  const double c = std::exp(std::lgamma(0.5 * (nu + 1)) - std::lgamma(0.5 * nu)) / std::sqrt(nu * std::numbers::pi);
  return c * std::pow(1 + t * t / nu, -0.5 * (nu + 1));
}

/// P(|T| > t) for Student's t with nu degrees of freedom (Simpson's rule on [0, t]).
double t_two_sided_tail(double t, double nu) {
  const int n = 20000;
  const double h = t / n;
  double s = t_density(0, nu) + t_density(t, nu);
  for (int k = 1; k < n; ++k) s += (k % 2 ? 4 : 2) * t_density(k * h, nu);
  return 1 - 2 * s * h / 3;
}

/// The t beyond which |T| lies with probability alpha (bisection).
double t_critical(double alpha, double nu) {
  double lo = 0, hi = 1000;
  for (int k = 0; k < 100; ++k) {
    const double mid = 0.5 * (lo + hi);
    (t_two_sided_tail(mid, nu) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct Mean {
  double mean = 0, sem = 0;
  std::size_t n = 0;
};

Mean mean_of(const std::vector<double>& v) {
  Mean m;
  m.n = v.size();
  for (const double x : v) m.mean += x / static_cast<double>(v.size());
  double ss = 0;
  for (const double x : v) ss += (x - m.mean) * (x - m.mean);
  m.sem = std::sqrt(ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
  return m;
}

/// Checks one profile (engine_pair.json's "width" or "temperature"): every height the seeds
/// all have, then their average over the heights.
void expect_engines_agree(const json& profile, std::size_t seeds, const char* what) {
  std::vector<const json*> heights;
  for (const auto& h : profile)
    if (h.at("each").size() == seeds) heights.push_back(&h);
  ASSERT_GE(heights.size(), 6u) << what << ": too few heights with every seed: " << profile.dump();
  const double nu = static_cast<double>(seeds - 1), alpha = 0.01;
  const double t_average = t_critical(alpha, nu), t_height = t_critical(alpha / static_cast<double>(heights.size()), nu);
  std::vector<double> averaged(seeds, 0.0);
  for (const json* h : heights) {
    std::vector<double> each;
    for (const auto& x : h->at("each")) each.push_back(x.get<double>());
    for (std::size_t s = 0; s < seeds; ++s) averaged[s] += each[s] / static_cast<double>(heights.size());
    const Mean m = mean_of(each);
    std::printf("%s at z = %5.2f: LAMMPS / engine - 1 = %+6.1f %% +- %4.1f %% (t = %+5.2f; limit %.2f)\n", what, h->at("z").get<double>(),
                100 * m.mean, 100 * m.sem, m.mean / m.sem, t_height);
    EXPECT_LE(std::fabs(m.mean), t_height * m.sem) << what << " at z = " << h->at("z") << ": the engines differ by " << 100 * m.mean
                                                   << " % +- " << 100 * m.sem << " % over " << seeds << " seeds";
  }
  const Mean all = mean_of(averaged);
  std::printf("%s over the heights: %+6.1f %% +- %4.1f %% (t = %+5.2f; limit %.2f)\n", what, 100 * all.mean, 100 * all.sem,
              all.mean / all.sem, t_average);
  EXPECT_LE(std::fabs(all.mean), t_average * all.sem) << what << " averaged over the heights: the engines differ by " << 100 * all.mean
                                                      << " % +- " << 100 * all.sem << " % over " << seeds << " seeds";
}

}  // namespace

TEST(EngineVsLammps, TheCriticalPointsAreStudentsT) {
  // The decision's own arithmetic, against tabulated values (two-sided 99 %: 4.604 at 4
  // degrees of freedom, 2.576 in the normal limit; 99.9 %: 8.610 at 4).
  EXPECT_NEAR(t_critical(0.01, 4), 4.604, 2e-3);
  EXPECT_NEAR(t_critical(0.001, 4), 8.610, 2e-3);
  EXPECT_NEAR(t_critical(0.01, 1000), 2.581, 2e-3);
}

TEST(EngineVsLammps, SameSettledPackingsGiveTheSameFlowWithinTheScatter) {
#ifndef SFS_ENGINE_PAIR
  GTEST_SKIP() << "validation/engine_pair is not built (SFS_BUILD_BENCH=OFF)";
#else
  if (std::system("command -v lmp > /dev/null 2>&1") != 0) GTEST_SKIP() << "lmp (Debian package lammps) not installed";
  sfs::test::TempDir dir;
  const std::size_t seeds = 5;
  const std::string script = std::string(SFS_SOURCE_DIR) + "/validation/engine_vs_lammps_small.sh";
  // One LAMMPS rank and one engine thread: ctest runs another test beside this one.
  const auto r = sfs::test::run_command("LMP_RANKS=1 OMP_NUM_THREADS=1 SFSREPORT=" + std::string(SFS_BINARY) + " ENGINE_PAIR=" + SFS_ENGINE_PAIR +
                                        " SFS_PRESETS_DIR=" + SFS_SOURCE_DIR + "/presets CI=true " + script + " slow " +
                                        (dir / "pairs").string() + " 31,32,33,34,35");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json pair = json::parse(sfs::read_text(dir / "pairs" / "engine_pair.json"));
  ASSERT_EQ(pair.at("pairs").size(), seeds);
  expect_engines_agree(pair.at("width"), seeds, "W");
  expect_engines_agree(pair.at("temperature"), seeds, "T");
#endif
}
