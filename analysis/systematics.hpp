#pragma once
// The systematic error budget (design document, "Analysis: errors"): the analysis's own
// choices re-made within reason, each a source, and the spread they cause. For every
// number q of the summary, a source's systematic error is half the range of q over its
// variants (the nominal choice included); the total is the sources' quadrature sum.
// A variant's shift of q, Delta, is partly noise: the cells it adds, drops or moves carry
// their own. Where the shift's paired error sigma_Delta is known (the same time block left
// out of the nominal and the variant's passes, resampling.hpp), the shift counts as
// sign(Delta) sqrt(max(0, Delta^2 - sigma_Delta^2)): Delta^2 - sigma_Delta^2 is unbiased for the
// square of the shift the choice would make without noise (a shift consistent with its noise
// is no systematic error: Barlow 2002, "Systematic errors: facts and fictions"), so a shift
// within its noise adds nothing that the statistical error does not already hold, and one far
// beyond it counts almost whole. The clipped square is biased high, its root low for shifts of
// one or two sigma_Delta (design document 9.7). The raw half-range is kept beside.
//   I_cut:          every value of analysis.I_cut_scan
//   wall_margin:    nominal -1 d and +1 d
//   surface_margin: nominal -1 d and +1 d
//   smoothing:      none and twice the nominal (0.9 d when the nominal is none)
//   height_origin:  the floor grains' centres instead of their top (or the converse)
//   sheet_width:    W(z) of the sheets free (log-log polynomial) instead of the power law
//                   (or the converse)
//   sheet_centre:   the centre x0(z) a straight line, and a polynomial of up to two degrees more
// sigma_Delta is the time blocks' alone, not widened for their memory and not the tiles': noise
// of the packing that the blocks cannot see is never subtracted.
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/estimate.hpp"

namespace sfs::analysis {

struct Variant {
  std::string source;  ///< the choice varied
  std::string label;   ///< its value, as text
  Preset preset;       ///< the preset with that choice made
};

/// The variants of a preset's analysis settings (nominal not included).
[[nodiscard]] std::vector<Variant> systematic_variants(const Preset& p);

struct SystematicBudget {
  std::map<std::string, double> total;  ///< by JSON pointer: quadrature sum over sources
  nlohmann::json sources;  ///< per source: variants (values, shifts and their errors) and the half-ranges of the headlines
};

/// The budget from the nominal values, each variant's values (in the order of `variants`)
/// and each variant's paired shift errors by JSON pointer (empty, or a number missing: the
/// shift counts whole).
[[nodiscard]] SystematicBudget systematic_budget(const nlohmann::json& nominal, const std::vector<Variant>& variants,
                                                 const std::vector<nlohmann::json>& values,
                                                 const std::vector<std::map<std::string, double>>& shift_errors = {});

/// A shift with its noise taken out: sign(shift) sqrt(max(0, shift^2 - error^2)).
[[nodiscard]] double shift_beyond_noise(double shift, double error);

/// The numbers whose per-source budgets the summary shows (JSON pointers into the values).
[[nodiscard]] const std::vector<std::string>& budget_headlines();

}  // namespace sfs::analysis
