#include "render/map_figure.hpp"

#include <vtkAxis.h>
#include <vtkChartHistogram2D.h>
#include <vtkColorLegend.h>
#include <vtkColorTransferFunction.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkRenderWindow.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPen.h>
#include <vtkPlotLine.h>
#include <vtkPointData.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cmath>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "render/figure_io.hpp"
#include "render/offscreen_window.hpp"

namespace sfs::render {

namespace {

// Viridis (matplotlib) at 9 stops; diverging: a cool-warm map with a grey centre.
constexpr double viridis[9][3] = {{0.267, 0.005, 0.329}, {0.283, 0.141, 0.458}, {0.254, 0.265, 0.530},
                                  {0.207, 0.372, 0.553}, {0.164, 0.471, 0.558}, {0.128, 0.567, 0.551},
                                  {0.135, 0.659, 0.518}, {0.478, 0.821, 0.318}, {0.993, 0.906, 0.144}};
constexpr double diverging_map[5][3] = {{0.230, 0.299, 0.754}, {0.552, 0.690, 0.996}, {0.865, 0.865, 0.865},
                                        {0.958, 0.603, 0.482}, {0.706, 0.016, 0.150}};

double transformed(const MapPanel& p, double v) { return p.log10 ? (v > 0 ? std::log10(v) : std::nan("")) : v; }

vtkSmartPointer<vtkColorTransferFunction> transfer(const MapPanel& p) {
  const auto r = map_range(p);
  auto tf = vtkSmartPointer<vtkColorTransferFunction>::New();
  tf->SetColorSpaceToRGB();
  if (p.diverging) {
    for (int k = 0; k < 5; ++k) tf->AddRGBPoint(r.lo + (r.hi - r.lo) * k / 4.0, diverging_map[k][0], diverging_map[k][1], diverging_map[k][2]);
  } else {
    for (int k = 0; k < 9; ++k) tf->AddRGBPoint(r.lo + (r.hi - r.lo) * k / 8.0, viridis[k][0], viridis[k][1], viridis[k][2]);
  }
  tf->SetNanColor(0.75, 0.75, 0.75);
  tf->ClampingOn();
  return tf;
}

}  // namespace

MapRange map_range(const MapPanel& p) {
  double lo = 1e300, hi = -1e300;
  for (double v : p.values) {
    const double t = transformed(p, v);
    if (std::isfinite(t)) lo = std::min(lo, t), hi = std::max(hi, t);
  }
  if (lo > hi) lo = 0, hi = 1;
  if (p.diverging) {
    // Symmetric about the expected value, so it is the map's neutral colour.
    const double c = transformed(p, p.centre);
    const double half = std::max({std::fabs(hi - c), std::fabs(c - lo), 1e-12});
    lo = c - half, hi = c + half;
  }
  if (hi == lo) hi = lo + 1.0;
  return {lo, hi};
}

void map_colour(const MapPanel& p, double value, double rgb[3]) {
  transfer(p)->GetColor(transformed(p, value), rgb);
}

std::vector<double> contour_segments(const MapPanel& p) {
  return level_segments(p.x, p.z, p.contour, p.contour_level);
}

std::vector<double> level_segments(const std::vector<double>& gx, const std::vector<double>& gz,
                                   const std::vector<double>& field, double level) {
  std::vector<double> seg;
  const std::size_t nx = gx.size(), nz = gz.size();
  if (field.size() != nx * nz) return seg;
  auto f = [&](std::size_t iz, std::size_t ix) { return field[iz * nx + ix] - level; };
  // Marching squares on the cells' centres; a square with a NaN corner is skipped.
  for (std::size_t iz = 0; iz + 1 < nz; ++iz)
    for (std::size_t ix = 0; ix + 1 < nx; ++ix) {
      const double c[4] = {f(iz, ix), f(iz, ix + 1), f(iz + 1, ix + 1), f(iz + 1, ix)};
      const double px[4] = {gx[ix], gx[ix + 1], gx[ix + 1], gx[ix]};
      const double pz[4] = {gz[iz], gz[iz], gz[iz + 1], gz[iz + 1]};
      if (!(std::isfinite(c[0]) && std::isfinite(c[1]) && std::isfinite(c[2]) && std::isfinite(c[3]))) continue;
      std::vector<double> cross;
      for (int e = 0; e < 4; ++e) {
        const int a = e, b = (e + 1) % 4;
        if ((c[a] < 0) != (c[b] < 0)) {
          const double t = c[a] / (c[a] - c[b]);
          cross.push_back(px[a] + t * (px[b] - px[a]));
          cross.push_back(pz[a] + t * (pz[b] - pz[a]));
        }
      }
      if (cross.size() == 4) seg.insert(seg.end(), cross.begin(), cross.end());
      if (cross.size() == 8) seg.insert(seg.end(), cross.begin(), cross.end());  // saddle: two segments
    }
  return seg;
}

PlotArea render_map(const std::filesystem::path& png, const MapPanel& p, const ChartStyle& s) {
  const std::size_t nx = p.x.size(), nz = p.z.size();
  if (p.values.size() != nx * nz) throw RuntimeError("map '" + p.title + "' has the wrong number of values");
  OffscreenWindow win(s.width, s.height);
  vtkNew<vtkContextView> view;
  view->SetRenderWindow(win.window());
  view->GetRenderer()->SetBackground(1, 1, 1);
  vtkNew<vtkChartHistogram2D> chart;
  view->GetScene()->AddItem(chart);

  const double h = nx > 1 ? p.x[1] - p.x[0] : 1.0;
  vtkNew<vtkImageData> img;
  img->SetDimensions(static_cast<int>(nx), static_cast<int>(nz), 1);
  img->SetOrigin(p.x.front() - 0.5 * h, p.z.front() - 0.5 * h, 0);  // histogram bins start at the origin
  img->SetSpacing(h, h, 1);
  vtkNew<vtkDoubleArray> a;
  a->SetNumberOfTuples(static_cast<vtkIdType>(nx * nz));
  for (std::size_t k = 0; k < nx * nz; ++k) a->SetValue(static_cast<vtkIdType>(k), transformed(p, p.values[k]));
  img->GetPointData()->SetScalars(a);
  chart->SetInputData(img);
  chart->SetTransferFunction(transfer(p));
  // The quantity goes in the chart title (TrueType, so Greek renders); VTK 9.1's colour
  // legend has no font setting for its own title, so it gets none.
  chart->SetTitle(p.log10 ? "log10 " + p.title : p.title);
  style_text(chart->GetTitleProperties(), s, s.font_size);
  if (auto* legend = vtkColorLegend::SafeDownCast(chart->GetLegend())) {
    legend->SetTitle("");
    style_text(legend->GetLabelProperties(), s, static_cast<int>(0.7 * s.font_size));
  }

  const double xmin = p.x.front() - 0.5 * h, xmax = p.x.back() + 0.5 * h;
  const double zmin = p.z.front() - 0.5 * h, zmax = p.z.back() + 0.5 * h;
  auto add_segments = [&](const std::vector<double>& seg, bool dashed, unsigned char grey, float width) {
    if (seg.empty()) return;
    vtkNew<vtkTable> t;
    vtkNew<vtkDoubleArray> cx, cz;
    cx->SetName("x"), cz->SetName("z");
    for (std::size_t k = 0; k + 1 < seg.size(); k += 2) cx->InsertNextValue(seg[k]), cz->InsertNextValue(seg[k + 1]);
    t->AddColumn(cx), t->AddColumn(cz);
    vtkNew<vtkPlotLine> line;
    line->SetInputData(t, 0, 1);
    line->SetPolyLine(false);  // pairs of points are separate segments
    line->SetColor(grey, grey, grey, 255);
    line->SetWidth(width);
    if (dashed) line->GetPen()->SetLineType(vtkPen::DASH_LINE);
    chart->AddPlot(line);
  };
  for (double level : p.iso_levels) add_segments(level_segments(p.x, p.z, p.iso, level), false, 255, 1.5f);
  add_segments(contour_segments(p), true, 0, 2.5f);
  chart->GetAxis(vtkAxis::BOTTOM)->SetTitle(p.x_title);
  chart->GetAxis(vtkAxis::LEFT)->SetTitle(p.z_title);
  for (int ax : {vtkAxis::BOTTOM, vtkAxis::LEFT}) {
    style_text(chart->GetAxis(ax)->GetTitleProperties(), s, static_cast<int>(0.85 * s.font_size));
    style_text(chart->GetAxis(ax)->GetLabelProperties(), s, static_cast<int>(0.7 * s.font_size));
    chart->GetAxis(ax)->SetBehavior(vtkAxis::FIXED);
  }
  chart->GetAxis(vtkAxis::BOTTOM)->SetRange(xmin, xmax);
  chart->GetAxis(vtkAxis::LEFT)->SetRange(zmin, zmax);
  win.window()->Render();

  save_png(win.window(), png);

  auto* bx = chart->GetAxis(vtkAxis::BOTTOM);
  auto* lz = chart->GetAxis(vtkAxis::LEFT);
  return {bx->GetPoint1()[0], lz->GetPoint1()[1], bx->GetPoint2()[0], lz->GetPoint2()[1], xmin, xmax, zmin, zmax};
}

}  // namespace sfs::render
