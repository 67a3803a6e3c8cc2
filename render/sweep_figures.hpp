#pragma once
// The sweep report's figures (app/sweep.hpp): every member's W(z) in one figure (rate
// independence where they collapse), mu_eff against the inertial number for every member's
// zone cells with the fitted mu(I) law, and mu_eff against theta with each member's fit.
#include <filesystem>
#include <string>
#include <vector>

#include "analysis/mu_of_i.hpp"
#include "core/preset.hpp"
#include "render/render_stage.hpp"

namespace sfs::render {

struct SweepMember {
  std::filesystem::path folder;  ///< the member's run folder
  std::string label;             ///< its varied values, for the legend
};

/// Writes the figures into out/figures (out: the sweep folder, or its staging folder) and
/// returns them (file and caption).
std::vector<FigureEntry> render_sweep_figures(const std::filesystem::path& out, const std::vector<SweepMember>& members,
                                              const analysis::MuOfI& law, const Preset& style_preset);

}  // namespace sfs::render
