#pragma once
// The `simulate` stage: engine run with the coarse-graining sampler attached, writing
// fields.h5 (docs/design.md §12) and simulation.json (run statistics and diagnostics).
#include <filesystem>

#include "core/preset.hpp"
#include "core/run_folder.hpp"

namespace sfs::sim {

/// What fields.h5's provenance says made it ("engine"); --reuse-fields takes only these.
inline constexpr const char* engine_name = "sfsreport DEM (Hertz-Mindlin, velocity Verlet)";

struct SimulateOptions {
  bool resume = false;
  std::int64_t stop_at_step = -1;  ///< for tests: emulate an interruption
};

/// Runs the preset (checkpoints in run.unfinished_checkpoints(); a resume without any there
/// goes on from run.checkpoints()) and writes fields.h5, simulation.json and checkpoints/
/// into `out` (the run folder itself, or its staging folder: core/output_set.hpp).
void simulate_to_fields(const Preset& p, const RunFolder& run, const SimulateOptions& o, const std::filesystem::path& out);

}  // namespace sfs::sim
