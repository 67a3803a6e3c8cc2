#include "analysis/block_memory.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace sfs::analysis {

std::vector<double> pseudo_values(const std::vector<double>& loo) {
  const auto K = static_cast<double>(loo.size());
  double mean = 0;
  for (double q : loo) mean += q;
  mean /= K;
  std::vector<double> out;
  out.reserve(loo.size());
  for (double q : loo) out.push_back(K * mean - (K - 1.0) * q);
  return out;
}

namespace {

/// One series' autocorrelation at lags 1..out.size(), added to `out`: its own mean
/// subtracted, each lag's mean product over the series' variance. Returns false (and adds
/// nothing) for a series with no variance.
bool add_autocorrelation(const std::vector<double>& s, std::vector<double>& out) {
  const std::size_t K = s.size();
  double mean = 0;
  for (double x : s) mean += x;
  mean /= static_cast<double>(K);
  double g0 = 0;
  for (double x : s) g0 += (x - mean) * (x - mean);
  g0 /= static_cast<double>(K);
  if (!(g0 > 0)) return false;
  for (std::size_t k = 1; k <= out.size() && k < K; ++k) {
    double g = 0;
    for (std::size_t i = 0; i + k < K; ++i) g += (s[i] - mean) * (s[i + k] - mean);
    out[k - 1] += g / static_cast<double>(K - k) / g0;
  }
  return true;
}

/// The simulated series' innovations, drawn once so that every phi is compared on the same
/// noise (the misfit is then smooth in phi).
struct Ar1Simulation {
  static constexpr int series = 4000;
  std::size_t K;
  std::vector<double> innovations;
  explicit Ar1Simulation(std::size_t blocks) : K(blocks), innovations(series * blocks) {
    std::mt19937_64 rng(20040301);  // any fixed seed: the expectation does not depend on it
    std::normal_distribution<double> eps(0.0, 1.0);
    for (double& x : innovations) x = eps(rng);
  }
  [[nodiscard]] std::vector<double> expected(double phi, int lags) const {
    std::vector<double> out(static_cast<std::size_t>(lags), 0.0), s(K);
    const double fresh = std::sqrt(1.0 - phi * phi);
    int n = 0;
    for (int j = 0; j < series; ++j) {
      const double* e = &innovations[static_cast<std::size_t>(j) * K];
      s[0] = e[0];
      for (std::size_t i = 1; i < K; ++i) s[i] = phi * s[i - 1] + fresh * e[i];
      n += add_autocorrelation(s, out);
    }
    for (double& r : out) r /= n;
    return out;
  }
};

}  // namespace

std::vector<double> expected_autocorrelation(double phi, std::size_t K, int lags) {
  return Ar1Simulation(K).expected(phi, lags);
}

double variance_factor(double phi, std::size_t K) {
  const auto n = static_cast<double>(K);
  double v = 1.0;  // K Var(mean) / sigma^2
  for (std::size_t k = 1; k < K; ++k) v += 2.0 * (1.0 - static_cast<double>(k) / n) * std::pow(phi, static_cast<double>(k));
  const double sample_variance = n / (n - 1.0) * (1.0 - v / n);  // E[s^2] / sigma^2
  return v / sample_variance;
}

BlockMemory block_memory(const std::vector<std::vector<double>>& series) {
  BlockMemory m;
  std::size_t K = 0;
  for (const auto& s : series) K = std::max(K, s.size());
  m.blocks = K;
  if (K < 4) return m;
  const int lags = std::max(1, static_cast<int>(K / 4));
  // Each series' autocorrelation, standardised by its own variance, averaged over the family.
  std::vector<double> rho(static_cast<std::size_t>(lags), 0.0);
  for (const auto& s : series)
    if (s.size() == K && std::all_of(s.begin(), s.end(), [](double x) { return std::isfinite(x); }))
      m.series += add_autocorrelation(s, rho);
  if (m.series == 0) return m;
  for (double& r : rho) r /= static_cast<double>(m.series);
  m.lags = lags;
  m.rho = rho;
  // phi by least squares over [0, 0.99] on a grid of 0.01, refined to 0.001 about the best
  // point (the misfit is smooth in phi on common noise; a grid cannot stop in a local
  // minimum as a descent could).
  const Ar1Simulation sim(K);
  const auto misfit = [&](double phi) {
    const auto e = sim.expected(phi, lags);
    double ss = 0;
    for (std::size_t k = 0; k < e.size(); ++k) ss += (rho[k] - e[k]) * (rho[k] - e[k]);
    return ss;
  };
  double best = INFINITY;
  for (int n = 0; n <= 99; ++n)
    if (const double ss = misfit(n * 1e-2); ss < best) best = ss, m.phi = n * 1e-2;
  const double coarse = m.phi;
  for (int n = -9; n <= 9; ++n)
    if (const double phi = coarse + n * 1e-3; phi >= 0 && phi <= 0.99)
      if (const double ss = misfit(phi); ss < best) best = ss, m.phi = phi;
  m.tau = variance_factor(m.phi, K);
  return m;
}

double memory_factor(const BlockMemory& m) { return m.tau > 1.0 ? std::sqrt(m.tau) : 1.0; }

}  // namespace sfs::analysis
