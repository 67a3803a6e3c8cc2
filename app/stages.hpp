#pragma once
// The pipeline's stages and what each depends on (docs/design.md §1):
// simulate -> fields.h5 -> analyze -> analysis.h5 -> render -> figures/ -> report.
#include <filesystem>
#include <string>
#include <vector>

#include "core/preset.hpp"
#include "core/run_folder.hpp"
#include "core/run_lock.hpp"

namespace sfs::app {

struct StageOptions {
  bool force = false;   ///< run even when up to date
  bool resume = false;  ///< simulate: continue from the newest checkpoint
  /// simulate: take an existing fields.h5 as this preset's simulation when the preset it
  /// records has the same simulation keys, whichever revision of the tool made it (its own
  /// provenance keeps that revision). The stamp alone would re-simulate after any rebuild,
  /// because it keys on the tool's version.
  bool reuse_fields = false;
  /// The folder's lock, handed to a child process started for the same folder (render's
  /// Xvfb fallback); null: the child locks for itself.
  const RunLock* lock = nullptr;
  /// analyze, render, report: the stage's --set overrides (analysis and render keys only), and
  /// whether the effective preset they make is to become the folder's, with the outputs.
  std::vector<std::string> overrides;
  bool record_preset = false;
};

void run_simulate(const RunFolder& run, const Preset& preset, const StageOptions& o);
void run_analyze(const RunFolder& run, const Preset& preset, const StageOptions& o);
void run_render(const RunFolder& run, const Preset& preset, const StageOptions& o);
void run_report(const RunFolder& run, const Preset& preset, const StageOptions& o);

/// `report --compare`: two run folders' reports in one, written to `out`.
void run_compare(const std::filesystem::path& a, const std::filesystem::path& b, const std::filesystem::path& out);

/// All four in order, each skipped when up to date.
void run_build(const RunFolder& run, const Preset& preset, const StageOptions& o);

}  // namespace sfs::app
