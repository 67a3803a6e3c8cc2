#include "render/figure_io.hpp"

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkSmartPointer.h>
#include <vtkPNGWriter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkRenderWindow.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>
#include <vtkXMLWriterBase.h>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"

#include <algorithm>

namespace sfs::render {

void style_text(vtkTextProperty* t, const ChartStyle& s, int size) {
  t->SetFontFamily(VTK_FONT_FILE);
  t->SetFontFile(s.font_file.c_str());
  t->SetFontSize(size);
  t->SetColor(0, 0, 0);
}

namespace {

/// Encodes writer's input as PNG in memory and writes the bytes with the tool's own atomic
/// writer: libpng never touches the disk, so a full disk is the tool's one error message
/// (libpng printed its own "Write Error" lines on stderr, under --quiet too).
void write_png(vtkPNGWriter* writer, const std::filesystem::path& png) {
  writer->WriteToMemoryOn();
  writer->Write();
  vtkUnsignedCharArray* bytes = writer->GetResult();
  if (!bytes || bytes->GetNumberOfValues() == 0) throw RuntimeError("cannot encode '" + png.string() + "' as PNG");
  write_text_atomic(png, std::string_view(reinterpret_cast<const char*>(bytes->GetPointer(0)),
                                          static_cast<std::size_t>(bytes->GetNumberOfValues())));
}

}  // namespace

void write_vtk_xml(vtkXMLWriterBase* writer, const std::filesystem::path& path) {
  writer->WriteToOutputStringOn();
  if (writer->Write() != 1) throw RuntimeError("cannot encode '" + path.string() + "'");
  write_text_atomic(path, writer->GetOutputString());
}

void save_png(vtkRenderWindow* window, const std::filesystem::path& png) {
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->ShouldRerenderOff();  // the window was just rendered: no second render
  grab->SetInputBufferTypeToRGB();
  grab->Update();
  vtkNew<vtkPNGWriter> w;
  w->SetInputConnection(grab->GetOutputPort());
  write_png(w, png);
}

void compose_png(const std::filesystem::path& png, const std::vector<std::filesystem::path>& tiles, int columns) {
  if (tiles.empty() || columns < 1) throw RuntimeError("compose_png: no tiles for '" + png.string() + "'");
  std::vector<vtkSmartPointer<vtkImageData>> images;
  for (const auto& t : tiles) {
    vtkNew<vtkPNGReader> r;
    r->SetFileName(t.string().c_str());
    r->Update();
    auto img = vtkSmartPointer<vtkImageData>::New();
    img->DeepCopy(r->GetOutput());
    if (img->GetNumberOfPoints() == 0) throw RuntimeError("compose_png: cannot read the tile '" + t.string() + "'");
    images.push_back(img);
  }
  int dims[3];
  images.front()->GetDimensions(dims);
  const int w = dims[0], h = dims[1];
  const int rows = (static_cast<int>(images.size()) + columns - 1) / columns;
  const int comps = images.front()->GetNumberOfScalarComponents();
  vtkNew<vtkImageData> out;
  out->SetDimensions(w * columns, h * rows, 1);
  out->AllocateScalars(VTK_UNSIGNED_CHAR, comps);
  auto* dst = static_cast<unsigned char*>(out->GetScalarPointer());
  std::fill(dst, dst + static_cast<std::size_t>(w * columns) * static_cast<std::size_t>(h * rows) * static_cast<std::size_t>(comps),
            static_cast<unsigned char>(255));
  for (std::size_t k = 0; k < images.size(); ++k) {
    int d[3];
    images[k]->GetDimensions(d);
    if (d[0] != w || d[1] != h || images[k]->GetNumberOfScalarComponents() != comps)
      throw RuntimeError("compose_png: the tiles of '" + png.string() + "' differ in size");
    const auto* src = static_cast<const unsigned char*>(images[k]->GetScalarPointer());
    const int col = static_cast<int>(k) % columns, row = static_cast<int>(k) / columns;
    // Image rows run bottom-up: the first tile row goes at the top.
    const int y0 = (rows - 1 - row) * h, x0 = col * w;
    for (int y = 0; y < h; ++y)
      std::copy(src + static_cast<std::size_t>(y * w) * comps, src + static_cast<std::size_t>((y + 1) * w) * comps,
                dst + (static_cast<std::size_t>(y0 + y) * static_cast<std::size_t>(w * columns) + static_cast<std::size_t>(x0)) * comps);
  }
  vtkNew<vtkPNGWriter> writer;
  writer->SetInputData(out);
  write_png(writer, png);
}

}  // namespace sfs::render
