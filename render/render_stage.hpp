#pragma once
// The `render` stage: fields.h5 + analysis.h5 -> figures/*.png, figures/cross_section.vti
// and figures/manifest.json (figures with captions, data files, VTK version; for the report). Every figure is drawn
// off-screen (no X server); the same inputs give the same bytes. The figures go into a folder
// of the caller's: the run's figures/ itself, or figures/ in its staging folder
// (core/output_set.hpp), which replaces the old figures/ as a whole.
#include <string>
#include <vector>

#include "core/preset.hpp"
#include "core/run_folder.hpp"

namespace sfs::render {

struct FigureEntry {
  std::string file;     ///< relative to figures/
  std::string caption;
};

std::vector<FigureEntry> render_stage(const Preset& p, const RunFolder& run, const std::filesystem::path& figures);

}  // namespace sfs::render
