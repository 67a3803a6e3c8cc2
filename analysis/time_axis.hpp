#pragma once
// The flow's time axis from the time blocks (design document, "Analysis: time axis"):
// each block's own fields analysed alone give W at mid-height, the zone's size and the
// co-linear region against time; the paper's outlook (iii) expects the fluidized zone to
// grow slowly, with I_cut ~ 1/t at fixed co-linearity accuracy.
//   - W_mid(t): the erf width at the whole window's mid-height row, per block.
//   - zone cells (I > I_cut) and co-linear cells (|co-linearity angle| < the co-linearity
//     tolerance) per block.
//   - I_cut(t): per block, the lowest I_cut whose zone's rms co-linearity angle is at most
//     the target accuracy, the median over blocks of that rms at the preset's I_cut (so
//     blocks are compared at their own noise level); a power law I_cut ~ t^beta is fitted.
//   - steady state: where W_mid's transient ends (steady_start: MSER with a significance
//     test); a warning when that is later than the analysed window's start.
//   - lag-1 autocorrelation of the block series (W_mid; per cell, the flow and mu_eff,
//     median over the zone): near 0 for independent blocks, about -1/K for white noise; a
//     warning above 0.3, where the jackknife understates the errors.
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "analysis/estimate.hpp"

namespace sfs::analysis {

/// The blocks' estimates (in time order), the whole window's and its fields' blocks. The
/// blocks are all of fields.h5's, whatever analysis.window_start keeps: the steady time is a
/// property of the run, and judged on the analysed window alone it would move each time the
/// window is trimmed. `analysed_from` is the analysed window's start; the warning says
/// whether that window begins before the steady time.
[[nodiscard]] nlohmann::json time_axis(const std::vector<Estimate>& blocks, const std::vector<FieldBlock>& spans,
                                       const Estimate& whole, const Preset& p, double analysed_from);

/// Where a series of block means becomes steady (White's MSER rule on batch means): over
/// the n finite points, the cut d <= n/2 that minimises the squared standard error of the
/// mean of the points from d on, sum (x_i - mean_d)^2 / (n - d)^2, so a transient is cut
/// where keeping it would cost more than the points it drops; `first` is the block index of
/// the d-th finite point. The cut counts only when the dropped blocks' mean differs from
/// the kept ones' by more than 3 standard errors (from the kept blocks' scatter; 3, not 2,
/// because MSER picks the cut where they deviate most); otherwise the series is steady
/// from its first block, so that noise alone does not make a steady run look late. `at_bound`: the cut is at n/2, where the
/// rule may not have seen the whole transient.
struct SteadyStart {
  std::size_t first = 0;        ///< index of the first steady block (K: none judged)
  bool transient = false;       ///< a significant transient was cut
  bool at_bound = false;        ///< the cut is at the rule's bound, n/2
  double mean = std::nan("");   ///< mean of the steady blocks
  double sd = std::nan("");     ///< their standard deviation
};
[[nodiscard]] SteadyStart steady_start(const std::vector<double>& series);

/// Lag-1 autocorrelation of a series (NaN for fewer than three finite points).
[[nodiscard]] double lag1_autocorrelation(const std::vector<double>& s);

}  // namespace sfs::analysis
