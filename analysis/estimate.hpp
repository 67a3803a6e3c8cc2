#pragma once
// One pass of the SFS analysis over one set of fields (design document, "Analysis"):
// masks, the sheets (flow_sheets.hpp), the SFS basis and ratios per cell, the fits of the
// ratios against theta, kappa and alpha, alpha_W, and every summary statistic. It is run on
// the whole window, on each time block, on each leave-one-block-out resample (the error
// bars, resampling.hpp) and on the systematic variants (systematics.hpp): a pure function of
// its fields and settings.
//
// Masks: a cell is analysed ("valid") when it holds at least min_samples grain-samples, is
// at least wall_margin from the side walls and the floor (z - z0), at least surface_margin
// below its column's free surface (the highest cell with packing fraction > 0.3), its
// sheet angle is known, and P, sigma_33 > 0. The fluidized zone is I > I_cut among valid
// cells; a zone cell enters the fits ("fitted") unless its basis is undetermined (|grad v|
// within gradient_snr of its block error, known only from the blocks).
// theta and the basis come from the fitted sheets; where no sheet model can be fitted (no
// flow profile), from the smoothed flow's central differences (theta_source says which).
// gamma_dot = |grad v| (r |grad omega| in the cylinder) always comes from the measured
// flow, smoothed by a Gaussian of `smoothing` [d]: it sets I and the zone.
#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/fits.hpp"
#include "analysis/flow_sheets.hpp"
#include "core/fields.hpp"
#include "core/preset.hpp"

namespace sfs::analysis {

/// Names of the five SFS ratios sigma_ij / sigma_33, in the order used everywhere.
inline constexpr const char* ratio_names[5] = {"s11", "s12", "s13", "s22", "s23"};
/// Their labels in figures and pages (UTF-8).
inline constexpr const char* ratio_labels[5] = {"σ11/σ33", "σ12/σ33", "σ13/σ33", "σ22/σ33", "σ23/σ33 = μ_eff"};
/// The value each takes in the SFS form (paper eq. 1), NaN where the form leaves it free
/// (P'/P and mu_eff): the checks' targets and the centres of the figures' diverging maps.
inline constexpr double ratio_sfs_value[5] = {__builtin_nan(""), 0.0, 0.0, 1.0, __builtin_nan("")};
/// mu_eff = sigma_23 / sigma_33 among them.
inline constexpr int mu_eff_ratio = 4;

/// The quadratic the paper's argument reads (kappa, alpha, the figures' curves): the even
/// fit (b = 0) in the linear cell, symmetric about the split; the full fit in the
/// cylindrical cell, where nothing is symmetric in theta. The one home of this rule.
[[nodiscard]] const char* headline_fit(GeometryType g);

/// The height origin z0 of W(z) and of the sheets: the top of the floor's glued grains
/// ("floor_top", the default) or their centres ("floor_centres").
[[nodiscard]] double height_origin(const Preset& p);

struct CellMaps {
  std::size_t nz = 0, nx = 0;
  std::vector<double> theta, gamma_dot, pressure, inertial, sigma33, colinearity;
  std::vector<double> ratio[5];
  std::vector<double> valid, zone, fitted;  ///< 0/1
};

/// What a pass takes besides fields and settings: per-cell errors of each ratio for the
/// fits' weights (from the blocks; empty: unweighted) and the cells whose basis is
/// undetermined.
struct PassInputs {
  std::array<std::vector<double>, 5> errors;
  std::vector<char> undetermined;
  std::vector<char> excluded;  ///< cells left out of every map statistic (the spatial jackknife's tiles)
  /// z_ref of the mu_eff fit with a height term (NaN: the fitted cells' mean height). The
  /// analysis fixes it at the nominal pass's, so that every resample and variant gives kappa at
  /// fixed height at the same height.
  double height_reference = __builtin_nan("");
};

struct ScanRow {
  double I_cut = 0;
  int cells = 0;
  double kappa = 0;
};

struct Estimate {
  CrossSectionGrid grid;
  CellMaps cells;
  SheetModel sheets;
  std::string theta_source;  ///< "sheets" or "gradient"
  PolyFit inside[5], inside_even[5], outside[5];
  WidthExponent exponent;  ///< from the headline mu_eff fit
  HeightTermFit mu_height;  ///< the headline mu_eff fit with a drift with height beside it
  std::vector<ScanRow> scan;
  nlohmann::json values;  ///< every number computed from the data, in the summary's layout
  [[nodiscard]] const PolyFit& headline(int ratio) const;
};

/// One pass. Throws RuntimeError when the fields lack what the geometry needs.
[[nodiscard]] Estimate estimate(const Fields& f, const Preset& p, const PassInputs& in = {});

}  // namespace sfs::analysis
