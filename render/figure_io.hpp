#pragma once
// What every figure shares: the TrueType text style (so Greek letters render) and the
// atomic PNG capture of a rendered window.
#include <filesystem>
#include <vector>

#include "render/ratio_chart.hpp"

class vtkRenderWindow;
class vtkXMLWriterBase;
class vtkTextProperty;

namespace sfs::render {

/// Black text of the given size in the style's TrueType font file.
void style_text(vtkTextProperty* t, const ChartStyle& s, int size);

/// Writes a VTK XML writer's file (.vti, .vtp) through the tool's atomic writer: the writer
/// encodes into memory, so VTK never meets a full disk of its own (its XML writers crashed the
/// process on one, the ninth review's F1: heap corruption, no message).
void write_vtk_xml(vtkXMLWriterBase* writer, const std::filesystem::path& path);

/// Captures the (already rendered) window as RGB and writes it to png atomically.
void save_png(vtkRenderWindow* window, const std::filesystem::path& png);

/// One figure of several: the PNG tiles in rows of `columns`, left to right and top to
/// bottom (all tiles of one size; a short last row is padded white), written atomically.
void compose_png(const std::filesystem::path& png, const std::vector<std::filesystem::path>& tiles, int columns);

}  // namespace sfs::render
