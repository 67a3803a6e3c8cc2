#pragma once
// Error bars from time blocks (design document, "Analysis: errors").
//
// The window's K time blocks (fields.h5 /blocks) are resampled by the jackknife: the whole
// analysis runs again on each leave-one-block-out window, so the correlations between
// cells, between the ratios and theta, and through the fits are all kept. The standard
// error of any number q is sqrt((K-1)/K sum_b (q_b - mean q)^2). Blocks must be longer than
// the flow's memory for this to hold; where they are not, neighbouring blocks are alike and
// the spread understates the error. So the analysis also resamples the K/2 blocks of merged
// pairs and keeps the larger of the two errors (a blocking test, Flyvbjerg and Petersen
// 1989); the lag-1 autocorrelation of the block means says how correlated the blocks are
// (time_axis.hpp). The flow's profile, whose only error source is the time blocks, has its
// block errors widened by the blocks' measured memory first (block_memory.hpp).
// Time blocks cannot see what does not change in time: a packing's frozen stress
// heterogeneity differs from one realisation to the next but not from block to block, and it
// scatters the cells about the fits. A spatial jackknife sees it: the whole window's pass is
// repeated with one tile of cells left out at a time (spatial_tiles), and where its error of
// a number exceeds the time blocks' error, it stands.
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/block_memory.hpp"
#include "core/fields.hpp"

namespace sfs::analysis {

/// The window without block b: the other blocks' fields averaged, each weighted by its
/// samples (velocity and omega by its grain samples, as the mass-weighted means they are).
/// Count fields (grain_samples, contacts) are rescaled to the whole window's samples, so
/// that count thresholds mask the same cells as in the whole window.
[[nodiscard]] Fields leave_one_out(const Fields& f, std::size_t b);

/// The window from driven time t on: the blocks whose middle is at or after t (so the window
/// starts at the block boundary nearest t, whatever the sample times' rounding), averaged as
/// a whole window of their own (counts are theirs, not rescaled). Throws a ConfigError naming
/// `key` when fewer than two blocks remain or the fields have none.
[[nodiscard]] Fields window_from(const Fields& f, double t, const std::string& key);

/// Block b alone as a set of fields (counts rescaled as above; window = the block's span).
[[nodiscard]] Fields block_fields(const Fields& f, std::size_t b);

/// The same window with its blocks merged in consecutive groups of `factor` (the last
/// group takes the rest): the blocking test's longer blocks.
[[nodiscard]] Fields merged_blocks(const Fields& f, std::size_t factor);

/// The spatial jackknife's tiles: the grid cut into patches of `patch` x `patch` bins, the
/// patches dealt round-robin to `tiles` tiles in reading order (every tile gets a patch
/// before any gets two), a row's start shifted where rows would otherwise line up, so that
/// a tile's patches spread over the cross-section and its range of theta for any width.
/// Returns each cell's tile.
[[nodiscard]] std::vector<int> spatial_tiles(std::size_t nz, std::size_t nx, int patch, int tiles);

/// Every number in a JSON tree, by JSON pointer (booleans and nulls are not numbers).
[[nodiscard]] std::map<std::string, double> numeric_leaves(const nlohmann::json& j);

/// Jackknife standard error of every numeric leaf of the replicates' trees (a leaf missing
/// or null in some replicates uses those that have it; with fewer than two, none).
[[nodiscard]] std::map<std::string, double> jackknife_errors(const std::vector<nlohmann::json>& replicates);

/// Jackknife standard error of every number's shift between two passes over the same
/// resamples (replicate i of both leaves out the same block), from the shifts themselves: the
/// noise the two passes share cancels, and what is left is the noise of what differs between
/// them (the cells one adds or drops, the same cells' values moved). Only numbers finite in
/// both passes of every pair (at least two) get one.
[[nodiscard]] std::map<std::string, double> paired_shift_errors(const std::vector<nlohmann::json>& base,
                                                                const std::vector<nlohmann::json>& other);

/// The blocks' memory pooled over the estimates of leave-one-block-out replicates that
/// `pooled` selects by JSON pointer (their pseudo-values, block_memory.hpp): settings, grid
/// heights, errors and numbers missing from any replicate are left out.
[[nodiscard]] BlockMemory memory_of_replicates(const std::vector<nlohmann::json>& replicates,
                                               const std::function<bool(const std::string&)>& pooled);

/// The memory as analysis.json's errors.memory records it, with the factor applied.
[[nodiscard]] nlohmann::json memory_json(const BlockMemory& m, double factor);

/// Jackknife standard error per cell of replicate maps (NaN cells skipped).
[[nodiscard]] std::vector<double> jackknife_map(const std::vector<const std::vector<double>*>& replicates);

/// Attaches errors to a tree of values: beside every numeric member "q" of an object whose
/// pointer is in `errors`, writes "q" + suffix (keys ending in "_fit_err" are not values).
void attach(nlohmann::json& values, const std::map<std::string, double>& errors, const std::string& suffix);

/// Whether a key names an error, a setting or a grid coordinate rather than an estimate.
[[nodiscard]] bool not_an_estimate(const std::string& key);

}  // namespace sfs::analysis
