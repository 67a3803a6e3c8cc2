#include "render/ratio_chart.hpp"

#include <vtkAxis.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "render/offscreen_window.hpp"

namespace sfs::render {

namespace {
void style_text(vtkTextProperty* t, const ChartStyle& s, int size) {
  t->SetFontFamily(VTK_FONT_FILE);  // a TrueType file, so Greek letters render
  t->SetFontFile(s.font_file.c_str());
  t->SetFontSize(size);
  t->SetColor(0, 0, 0);
}

vtkSmartPointer<vtkTable> table(const std::vector<double>& x, const std::vector<double>& y) {
  auto t = vtkSmartPointer<vtkTable>::New();
  vtkNew<vtkDoubleArray> cx, cy;
  cx->SetName("x"), cy->SetName("y");
  for (std::size_t i = 0; i < x.size(); ++i) cx->InsertNextValue(x[i]), cy->InsertNextValue(y[i]);
  t->AddColumn(cx), t->AddColumn(cy);
  return t;
}
}  // namespace

void render_ratio_chart(const std::filesystem::path& png, const RatioPanel& p, const ChartStyle& s) {
  OffscreenWindow win(s.width, s.height);
  vtkNew<vtkContextView> view;
  view->SetRenderWindow(win.window());
  view->GetRenderer()->SetBackground(1, 1, 1);
  vtkNew<vtkChartXY> chart;
  view->GetScene()->AddItem(chart);

  std::vector<double> xi, yi, xo, yo;
  for (std::size_t k = 0; k < p.theta.size(); ++k)
    (p.zone[k] ? xi : xo).push_back(p.theta[k]), (p.zone[k] ? yi : yo).push_back(p.ratio[k]);
  auto add_points = [&](const std::vector<double>& x, const std::vector<double>& y, unsigned char r) {
    if (x.empty()) return;
    auto t = table(x, y);
    auto* pts = chart->AddPlot(vtkChart::POINTS);
    pts->SetInputData(t, 0, 1);
    pts->SetColor(r, 0, 0, 255);
    vtkPlotPoints::SafeDownCast(pts)->SetMarkerStyle(vtkPlotPoints::CIRCLE);
    vtkPlotPoints::SafeDownCast(pts)->SetMarkerSize(6.0f);
  };
  add_points(xo, yo, 220);  // outside the zone: red, drawn first
  add_points(xi, yi, 0);    // inside: black, on top
  if (!xi.empty()) {
    const auto [lo, hi] = std::minmax_element(xi.begin(), xi.end());
    std::vector<double> fx, fy;
    for (int k = 0; k <= 100; ++k) {
      const double th = *lo + (*hi - *lo) * k / 100.0;
      fx.push_back(th), fy.push_back(p.a + p.b * th + p.c * th * th);
    }
    auto t = table(fx, fy);
    auto* line = chart->AddPlot(vtkChart::LINE);
    line->SetInputData(t, 0, 1);
    line->SetColor(30, 90, 200, 255);
    line->SetWidth(3.0f);
  }
  chart->GetAxis(vtkAxis::BOTTOM)->SetTitle("θ [rad]");
  chart->GetAxis(vtkAxis::LEFT)->SetTitle(p.y_title);
  for (int ax : {vtkAxis::BOTTOM, vtkAxis::LEFT}) {
    style_text(chart->GetAxis(ax)->GetTitleProperties(), s, s.font_size);
    style_text(chart->GetAxis(ax)->GetLabelProperties(), s, static_cast<int>(0.8 * s.font_size));
  }
  win.window()->Render();

  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(win.window());
  grab->ShouldRerenderOff();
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
