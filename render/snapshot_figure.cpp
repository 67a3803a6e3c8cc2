#include "render/snapshot_figure.hpp"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkColorTransferFunction.h>
#include <vtkDoubleArray.h>
#include <vtkRenderWindow.h>
#include <vtkGlyph3DMapper.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkRenderer.h>
#include <vtkCoordinate.h>
#include <vtkScalarBarActor.h>
#include <vtkSphereSource.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <cmath>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "render/figure_io.hpp"
#include "render/offscreen_window.hpp"

namespace sfs::render {

namespace {
vtkSmartPointer<vtkPolyData> points(const Snapshot& s, bool cylindrical) {
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> pts;
  vtkNew<vtkDoubleArray> radius, velocity, flow;
  radius->SetName("radius");
  velocity->SetName("velocity"), velocity->SetNumberOfComponents(3);
  flow->SetName(cylindrical ? "v_phi" : "v_y");
  for (std::size_t i = 0; i < s.size(); ++i) {
    pts->InsertNextPoint(s.x[i], s.y[i], s.z[i]);
    radius->InsertNextValue(s.radius[i]);
    velocity->InsertNextTuple3(s.vx[i], s.vy[i], s.vz[i]);
    const double r = std::hypot(s.x[i], s.y[i]);
    flow->InsertNextValue(cylindrical ? (r > 0 ? (s.x[i] * s.vy[i] - s.y[i] * s.vx[i]) / r : 0.0) : s.vy[i]);
  }
  pd->SetPoints(pts);
  pd->GetPointData()->AddArray(radius);
  pd->GetPointData()->AddArray(velocity);
  pd->GetPointData()->AddArray(flow);
  return pd;
}
}  // namespace

void write_snapshot_vtp(const std::filesystem::path& path, const Snapshot& s) {
  vtkNew<vtkXMLPolyDataWriter> w;
  w->SetInputData(points(s, false));
  w->SetDataModeToBinary();
  write_vtk_xml(w, path);
}

void render_snapshot(const std::filesystem::path& png, const Snapshot& s, bool cylindrical, double v_scale,
                     const ChartStyle& style) {
  OffscreenWindow win(style.width, style.height);
  auto pd = points(s, cylindrical);
  pd->GetPointData()->SetActiveScalars(cylindrical ? "v_phi" : "v_y");
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(1.0), sphere->SetThetaResolution(12), sphere->SetPhiResolution(8);
  vtkNew<vtkGlyph3DMapper> mapper;
  mapper->SetInputData(pd);
  mapper->SetSourceConnection(sphere->GetOutputPort());
  mapper->SetScaleArray("radius");
  mapper->SetScaleModeToScaleByMagnitude();
  mapper->SetScalarModeToUsePointFieldData();
  mapper->SelectColorArray(cylindrical ? "v_phi" : "v_y");
  vtkNew<vtkColorTransferFunction> lut;
  const double v = v_scale > 0 ? v_scale : 1.0;
  lut->AddRGBPoint(-v, 0.230, 0.299, 0.754);
  lut->AddRGBPoint(0.0, 0.865, 0.865, 0.865);
  lut->AddRGBPoint(v, 0.706, 0.016, 0.150);
  mapper->SetLookupTable(lut);
  mapper->SetScalarRange(-v, v);
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  // The grains fill the left 80 % of the figure, the colour bar the strip on the right:
  // two viewports, so the bar never covers a grain.
  constexpr double grains_part = 0.8;
  vtkNew<vtkRenderer> ren;
  ren->AddActor(actor);
  ren->SetBackground(1, 1, 1);
  ren->SetViewport(0.0, 0.0, grains_part, 1.0);
  vtkNew<vtkRenderer> legend;
  legend->SetBackground(1, 1, 1);
  legend->SetViewport(grains_part, 0.0, 1.0, 1.0);
  vtkNew<vtkScalarBarActor> bar;
  bar->SetLookupTable(lut);
  bar->SetTitle(cylindrical ? "v_φ [d/t0]" : "v_y [d/t0]");
  for (auto* t : {bar->GetTitleTextProperty(), bar->GetLabelTextProperty()}) style_text(t, style, style.font_size);
  bar->SetNumberOfLabels(5);
  bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  bar->GetPositionCoordinate()->SetValue(0.05, 0.1);
  bar->SetWidth(0.6), bar->SetHeight(0.8);
  legend->AddActor2D(bar);
  win.window()->AddRenderer(ren);
  win.window()->AddRenderer(legend);
  // Looking at the cell from the front and a little above, z up.
  double b[6];
  pd->GetBounds(b);
  const double c[3] = {0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])};
  const double size = std::max({b[1] - b[0], b[3] - b[2], b[5] - b[4]});
  auto* cam = ren->GetActiveCamera();
  cam->SetFocalPoint(c);
  cam->SetPosition(c[0] + 0.5 * size, c[1] - 1.6 * size, c[2] + 0.7 * size);
  cam->SetViewUp(0, 0, 1);
  ren->ResetCamera();  // the whole cell in view, with a margin: no zoom beyond it
  ren->ResetCameraClippingRange();
  win.window()->Render();
  save_png(win.window(), png);
}

}  // namespace sfs::render
