// The blocks' memory (analysis/block_memory.hpp) against series whose answer is known: the
// jackknife's pseudo-values of a mean are the blocks' own values, independent blocks have
// tau = 1, and for AR(1) blocks the corrected jackknife variance of the mean matches the
// variance the means actually have over many series.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/block_memory.hpp"

using namespace sfs::analysis;

namespace {

/// `n` independent stationary AR(1) series of `K` values, lag-1 correlation phi.
std::vector<std::vector<double>> ar1_series(int n, int K, double phi, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> eps(0.0, 1.0);
  std::vector<std::vector<double>> out(static_cast<std::size_t>(n));
  for (auto& s : out) {
    double x = eps(rng);
    for (int b = 0; b < K; ++b) {
      if (b > 0) x = phi * x + std::sqrt(1.0 - phi * phi) * eps(rng);
      s.push_back(x);
    }
  }
  return out;
}

/// What tau stands for in a family of series: the variance of their means over the mean of
/// the naive (independent-block) variance of the mean, s^2 / K.
double true_factor(const std::vector<std::vector<double>>& series) {
  double sum = 0, sum2 = 0, naive = 0;
  for (const auto& s : series) {
    const auto K = static_cast<double>(s.size());
    double m = 0;
    for (double x : s) m += x;
    m /= K;
    double s2 = 0;
    for (double x : s) s2 += (x - m) * (x - m);
    naive += s2 / (K - 1.0) / K;
    sum += m, sum2 += m * m;
  }
  const auto n = static_cast<double>(series.size());
  const double var_mean = (sum2 - sum * sum / n) / (n - 1.0);
  return var_mean / (naive / n);
}

}  // namespace

TEST(BlockMemory, PseudoValuesOfTheMeanAreTheBlocksOwnValues) {
  const std::vector<double> x = {1.0, 4.0, -2.0, 0.5, 3.0};
  std::vector<double> loo;
  for (std::size_t b = 0; b < x.size(); ++b) {
    double s = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
      if (i != b) s += x[i];
    loo.push_back(s / static_cast<double>(x.size() - 1));
  }
  const auto p = pseudo_values(loo);
  ASSERT_EQ(p.size(), x.size());
  for (std::size_t b = 0; b < x.size(); ++b) EXPECT_NEAR(p[b], x[b], 1e-12);
}

TEST(BlockMemory, IndependentBlocksHaveNoMemory) {
  // 200 numbers of 20 independent blocks: tau within its error of 1, and the factor at most
  // a few per cent above 1.
  const auto m = block_memory(ar1_series(200, 20, 0.0, 11));
  EXPECT_EQ(m.series, 200u);
  EXPECT_EQ(m.blocks, 20u);
  EXPECT_NEAR(m.tau, 1.0, 0.1) << "phi " << m.phi;
  EXPECT_LT(memory_factor(m), 1.05);
}

TEST(BlockMemory, CorrelatedBlocksWidenTheErrorByWhatTheMeansScatter) {
  // AR(1) blocks at lag-1 correlations from 0.3 to 0.7, 20 blocks as the analysis has: the
  // pooled tau against the variance the series' means really have (over 4000 series, whose
  // own estimate is good to about 2 %). A windowed sum of the measured autocorrelation
  // (Wolff's, with its first-order bias correction) gives 0.84, 0.74 and 0.54 of the truth
  // here: the mean subtraction's bias, which the model takes whole.
  for (const double phi : {0.3, 0.5, 0.7}) {
    const auto truth = true_factor(ar1_series(4000, 20, phi, 5));
    const auto m = block_memory(ar1_series(400, 20, phi, 7));
    std::printf("phi %.1f: tau %.3f (fitted phi %.3f), true factor %.3f\n", phi, m.tau, m.phi, truth);
    EXPECT_NEAR(m.tau / truth, 1.0, 0.1) << "phi " << phi << ": tau " << m.tau << ", fitted phi " << m.phi;
    EXPECT_NEAR(variance_factor(phi, 20), truth, 0.05 * truth);
    EXPECT_NEAR(memory_factor(m), std::sqrt(m.tau), 1e-12);
  }
}

TEST(BlockMemory, ExpectedAutocorrelationOfAnAr1SeriesMatchesItsSimulation) {
  // The model's expected measured autocorrelation against 20000 simulated series of K = 20.
  const auto s = ar1_series(20000, 20, 0.6, 9);
  const auto e = expected_autocorrelation(0.6, 20, 5);
  ASSERT_EQ(e.size(), 5u);
  for (std::size_t k = 1; k <= 5; ++k) {
    double sum = 0;
    for (const auto& x : s) {
      double m = 0, g0 = 0, g = 0;
      for (double v : x) m += v;
      m /= 20.0;
      for (double v : x) g0 += (v - m) * (v - m);
      for (std::size_t i = 0; i + k < 20; ++i) g += (x[i] - m) * (x[i + k] - m);
      sum += g / static_cast<double>(20 - k) / (g0 / 20.0);
    }
    EXPECT_NEAR(e[k - 1], sum / 20000.0, 0.02) << "lag " << k;
  }
  // White noise: the lag-1 sum over the lag-0 sum has expectation -1/K exactly, so -1/(K-1)
  // here; within three of the simulation's standard errors (0.004).
  EXPECT_NEAR(expected_autocorrelation(0.0, 20, 1)[0], -1.0 / 19.0, 0.012);
}

TEST(BlockMemory, SkipsWhatItCannotPoolAndNeedsFourBlocks) {
  auto s = ar1_series(50, 20, 0.5, 3);
  s.push_back(std::vector<double>(20, 2.0));      // no variance
  s.push_back(std::vector<double>(19, 1.0));      // another length
  s.push_back(s.front()), s.back()[3] = std::nan("");  // a value missing
  const auto m = block_memory(s);
  EXPECT_EQ(m.series, 50u);
  const auto few = block_memory(ar1_series(10, 3, 0.5, 3));
  EXPECT_EQ(few.lags, 0);
  EXPECT_EQ(few.tau, 1.0);
  EXPECT_EQ(memory_factor(few), 1.0);
  EXPECT_EQ(block_memory({}).series, 0u);
}
