#pragma once
// `sfsreport analyze`: fields.h5 -> analysis.h5 + analysis.json (DESIGN.md "Analysis").
//
// Masks: a cell is analysed when it holds at least analysis.min_samples grain-samples, is
// farther than analysis.wall_margin from every wall, farther than analysis.surface_margin
// below its column's free surface (the highest cell with packing fraction > 0.3), and its
// flow gradient exists. The flow (v_y, or omega in the cylindrical cell) is smoothed by a
// Gaussian of analysis.smoothing s before second-order central differences. Both bias
// theta where the shear zone is narrow: smoothing broadens an erf of width W to
// sqrt(W^2 + 2 s^2), so |theta| shrinks by ~1/(1 + 2 s^2/W^2) and kappa grows; central
// differences err by O((h/z)^2) near the bottom. tests/test_analyze.cpp measures both.
// Width: at each height the unsmoothed profile is fitted by an erf (erf_fit.hpp) with
// the amplitude fixed by the driving; alpha_W is the slope of log W against log of the
// height above the floor, over the heights where the fit is good (range reported).
// Stress = contact + kinetic. P = tr(sigma)/3 or sigma_33 (analysis.pressure);
// I = gamma_dot d / sqrt(P / rho_s). The fluidized zone is I > analysis.I_cut.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/erf_fit.hpp"
#include "analysis/fits.hpp"
#include "core/fields.hpp"
#include "core/preset.hpp"
#include "core/run_folder.hpp"

namespace sfs::analysis {

/// Names of the five SFS ratios sigma_ij / sigma_33, in the order used everywhere.
inline constexpr const char* ratio_names[5] = {"s11", "s12", "s13", "s22", "s23"};

struct CellMaps {
  std::size_t nz = 0, nx = 0;
  std::vector<double> theta, gamma_dot, pressure, inertial, sigma33, colinearity;
  std::vector<double> ratio[5];
  std::vector<double> valid, zone;  ///< 0/1
};

struct Check {
  std::string name;
  double value = 0, tolerance = 0;
  bool pass = false;
  std::string rule;
};

struct WidthProfile {
  std::vector<double> z, width, width_err, centre, centre_err;
  PowerLaw law;
};

struct ScanRow {
  double I_cut = 0;
  int cells = 0;
  double kappa = 0, kappa_err = 0;
};

struct AnalysisResult {
  CrossSectionGrid grid;
  CellMaps cells;
  PolyFit inside[5], inside_even[5], outside[5];
  WidthExponent exponent;  ///< from the mu(theta) fit in the zone
  WidthProfile width;
  double r2_theta = 0, r2_gamma_dot = 0, r2_inertial = 0;  ///< how well each explains mu_eff
  double colinearity_inside = 0, colinearity_outside = 0;  ///< rms angle [rad]
  std::vector<ScanRow> scan;
  std::vector<Check> checks;
  nlohmann::json settings;  ///< the analysis settings used (smoothing, I_cut, margins, ...)
  [[nodiscard]] nlohmann::json summary() const;
};

[[nodiscard]] AnalysisResult analyze_fields(const Fields& f, const Preset& p);

/// Writes analysis.h5 (maps, fits, width profile; summary JSON as an attribute) atomically.
void write_analysis(const std::filesystem::path& path, const AnalysisResult& r, const nlohmann::json& provenance);

/// The stage: reads run.fields(), writes run.analysis() and DIR/analysis.json.
void analyze_stage(const Preset& p, const RunFolder& run);

}  // namespace sfs::analysis

namespace sfs::analysis {

/// What render and report read back from analysis.h5.
struct AnalysisFile {
  std::vector<double> x, z;
  CellMaps cells;
  WidthProfile width;  ///< z, W, errors, centres (law left empty: it is in summary)
  nlohmann::json summary, provenance;
};
/// Reads analysis.h5; a missing, foreign or truncated file gives a RuntimeError naming it.
[[nodiscard]] AnalysisFile read_analysis(const std::filesystem::path& path);

}  // namespace sfs::analysis
