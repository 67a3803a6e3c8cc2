#pragma once
// What every figure shares: the TrueType text style (so Greek letters render) and the
// atomic PNG capture of a rendered window.
#include <filesystem>

#include "render/ratio_chart.hpp"

class vtkRenderWindow;
class vtkTextProperty;

namespace sfs::render {

/// Black text of the given size in the style's TrueType font file.
void style_text(vtkTextProperty* t, const ChartStyle& s, int size);

/// Captures the (already rendered) window as RGB and writes it to png atomically.
void save_png(vtkRenderWindow* window, const std::filesystem::path& png);

}  // namespace sfs::render
