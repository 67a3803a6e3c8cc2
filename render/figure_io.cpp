#include "render/figure_io.hpp"

#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkRenderWindow.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"

namespace sfs::render {

void style_text(vtkTextProperty* t, const ChartStyle& s, int size) {
  t->SetFontFamily(VTK_FONT_FILE);
  t->SetFontFile(s.font_file.c_str());
  t->SetFontSize(size);
  t->SetColor(0, 0, 0);
}

void save_png(vtkRenderWindow* window, const std::filesystem::path& png) {
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->ShouldRerenderOff();  // the window was just rendered: no second render
  grab->SetInputBufferTypeToRGB();
  grab->Update();
  AtomicFile out(png);
  vtkNew<vtkPNGWriter> w;
  w->SetFileName(out.temp_path().string().c_str());
  w->SetInputConnection(grab->GetOutputPort());
  w->Write();
  if (!std::filesystem::exists(out.temp_path())) throw RuntimeError("cannot write '" + png.string() + "'");
  out.commit();
}

}  // namespace sfs::render
