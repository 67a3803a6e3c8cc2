#pragma once
// The flow's memory across time blocks (design document, "Analysis: errors").
//
// The leave-one-block-out jackknife's error assumes independent blocks. Blocks of a slow flow
// are not: its shear zone wanders on a memory of tens of t0, longer than a block, so
// neighbouring blocks are alike and their spread understates the error of the window's mean.
// The jackknife's pseudo-values K q - (K-1) q_{-b} are, to first order in the block's weight,
// the blocks' own values of q; their autocorrelation across b measures how alike the blocks
// are, and the integrated autocorrelation time tau (in blocks; 1 for independent blocks) is
// the factor by which the variance of the mean of correlated blocks exceeds the independent
// blocks' (Madras and Sokal 1988).
//
// A single number's twenty pseudo-values cannot estimate tau (its error would be about its
// size), so the autocorrelations are pooled over a family of numbers that share one memory,
// each series standardised so that every number counts alike. Twenty blocks are too few for
// the usual windowed sum of the autocorrelation (Madras and Sokal; Wolff 2004): subtracting a
// series' own mean lowers every lag's estimate by about tau/K, which at tau of 2-6 blocks
// leaves the measured tail near zero or below, and the sum misses half the memory (the tests
// show it). So the memory is modelled instead: blocks of a flow whose memory decays
// exponentially are an AR(1) series, rho(k) = phi^k, and phi is fitted to the pooled
// autocorrelation at lags 1..K/4 as their expected values, mean subtraction included, are
// for such a series. tau is then the ratio the model gives between the variance of the mean
// and the naive jackknife's (whose sample variance the memory lowers too). A memory with a
// tail longer than the fitted exponential (a zone that wanders on the window's own time
// scale) is not seen: realisations are the check of that (docs/validation.md).
#include <cstddef>
#include <vector>

namespace sfs::analysis {

/// The pooled integrated autocorrelation time of a family of block series.
struct BlockMemory {
  double tau = 1.0;         ///< the variance of the mean over the naive jackknife's; 1: independent blocks
  double phi = 0.0;         ///< the fitted lag-1 correlation of the blocks (0: none, or anticorrelated)
  int lags = 0;             ///< the lags fitted, 1..lags (0: no series to pool, or too few blocks)
  std::size_t series = 0;   ///< the numbers pooled (series of K finite values that vary)
  std::size_t blocks = 0;   ///< K, the blocks per series
  std::vector<double> rho;  ///< the pooled autocorrelation measured at lags 1..lags
};

/// The autocorrelation an AR(1) series of K values with lag-1 correlation phi shows, in
/// expectation, at lags 1..lags as block_memory measures it (its own mean subtracted, each
/// lag's mean product over its own variance). The expectation of that ratio has no closed
/// form, so it is the mean over 4000 simulated series of fixed seed (within about 0.004).
[[nodiscard]] std::vector<double> expected_autocorrelation(double phi, std::size_t K, int lags);

/// For that series, the variance of its mean over the naive estimate s^2/K.
[[nodiscard]] double variance_factor(double phi, std::size_t K);

/// The jackknife's pseudo-values of one number from its K leave-one-out values:
/// K mean - (K-1) q_{-b}, in block order.
[[nodiscard]] std::vector<double> pseudo_values(const std::vector<double>& leave_one_out);

/// The pooled memory of series of equal length K (a series of another length, with a
/// non-finite value, or with no variance is skipped). Fewer than four blocks, or no series:
/// tau 1 and no lags.
[[nodiscard]] BlockMemory block_memory(const std::vector<std::vector<double>>& series);

/// The factor a time-block error is multiplied by for the blocks' memory: sqrt(tau), and
/// never below 1 (a negative pooled correlation is read as noise, not as anticorrelated
/// blocks that would shrink the error).
[[nodiscard]] double memory_factor(const BlockMemory& m);

}  // namespace sfs::analysis
