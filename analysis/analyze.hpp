#pragma once
// `sfsreport analyze`: fields.h5 -> analysis.h5 + analysis.json (design document, "Analysis").
//
// The whole analysis: one pass over the whole window (estimate.hpp) with the ratio fits
// weighted by each cell's error; the statistical error of every number by the jackknife
// over time blocks (resampling.hpp; without blocks, the fits' own errors, flagged as
// treating cells as independent); the systematic error of every number from the analysis
// choices re-made (systematics.hpp); the flow's time axis (time_axis.hpp); and the checks
// with both errors (checks.hpp).
//
// Order of the passes: (1) the K leave-one-out windows, unweighted, give each cell's error
// of every ratio and of gamma_dot; (2) those errors (the fits' weights) and the undetermined cells
// (gamma_dot < gradient_snr x its error) follow, fixed from then on; (3) the whole window
// and (4) the K leave-one-out windows again, with those inputs, give the values and their
// statistical errors; (5) the variants give the systematic budget; (6) each block alone
// gives the time axis.
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/estimate.hpp"
#include "core/fields.hpp"
#include "core/preset.hpp"
#include "core/run_folder.hpp"

namespace sfs::analysis {

inline constexpr int analysis_schema_version = 3;

/// Names of the per-cell maps, in the order written to analysis.h5 (each also with an error map).
[[nodiscard]] const std::vector<std::string>& map_names();
/// A map of the cell maps by name.
[[nodiscard]] const std::vector<double>& map_of(const CellMaps& c, const std::string& name);

struct AnalysisResult {
  Estimate nominal;       ///< the whole window's pass
  nlohmann::json summary; ///< every value with _err and _sys, settings, checks, budget, time axis
  std::map<std::string, std::vector<double>> cell_errors;  ///< per-cell statistical errors of each map
  std::vector<std::string> field_error_names;              ///< fields with per-cell errors
  std::map<std::string, CellArray> field_errors;           ///< per-cell standard errors of the fields (block means)
};

/// The fields the analysis averages: sampling's whole window, or its time blocks from
/// analysis.window_start on (resampling.hpp, window_from). Render and report draw and quote
/// the same window.
[[nodiscard]] Fields analysed_window(const Fields& f, const Preset& p);

/// What every pass of analyze_fields over `window` (analysed_window's) takes besides the
/// preset: the fits' per-cell weights and the undetermined cells, from its leave-one-block-out
/// resamples (fewer than two blocks: none). For tools that re-run estimate() as the analysis
/// does (validation/kappa_budget.cpp).
[[nodiscard]] PassInputs fit_inputs(const Fields& window, const Preset& p);

/// The whole analysis of analysed_window(f, p).
[[nodiscard]] AnalysisResult analyze_fields(const Fields& f, const Preset& p);

/// Writes analysis.h5 (maps, their errors, the width profile; summary JSON as an attribute) atomically.
void write_analysis(const std::filesystem::path& path, const AnalysisResult& r, const nlohmann::json& provenance);

/// The stage: reads run.fields(), writes analysis.h5 and analysis.json into `out` (the run
/// folder itself, or its staging folder: core/output_set.hpp).
void analyze_stage(const Preset& p, const RunFolder& run, const std::filesystem::path& out);

struct WidthProfile {
  std::vector<double> z, width, width_err, centre, centre_err;
};

/// What render and report read back from analysis.h5.
struct AnalysisFile {
  std::vector<double> x, z;
  CellMaps cells;
  std::map<std::string, std::vector<double>> cell_errors;
  WidthProfile width;  ///< the fitted heights: z, W, errors, centres
  nlohmann::json summary, provenance;
};
/// Reads analysis.h5; a missing, foreign or truncated file gives a RuntimeError naming it.
[[nodiscard]] AnalysisFile read_analysis(const std::filesystem::path& path);

}  // namespace sfs::analysis
