#include "render/xy_chart.hpp"

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkRenderWindow.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "render/figure_io.hpp"
#include "render/offscreen_window.hpp"

namespace sfs::render {

LegendPlacement place_legend(const std::vector<std::pair<double, double>>& pts, std::size_t labels, std::size_t longest_label,
                             const ChartStyle& s, std::optional<std::pair<double, double>> x_range) {
  LegendPlacement out;
  if (pts.empty()) return out;
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& [x, y] : pts) x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  if (x_range) x0 = x_range->first, x1 = x_range->second;  // a fixed axis: corners are its own
  if (!(x1 > x0) || !(y1 > y0)) return out;
  // The legend's size as a fraction of the plot area (about 80 % of the figure), from its
  // font (0.75 of the figure's): a glyph is about 0.6 em wide and a row 1.3 em high.
  const double em = 0.75 * s.font_size;
  const double fw = std::min(0.9, ((static_cast<double>(longest_label) + 5.0) * 0.6 * em) / (0.8 * s.width));
  const double fh = std::min(0.9, (static_cast<double>(labels) * 1.3 * em + 0.6 * em) / (0.8 * s.height));
  std::size_t best = pts.size() + 1;
  for (int corner = 0; corner < 4; ++corner) {  // top right first: VTK's own default wins ties
    const bool top = corner < 2, right = corner % 2 == 0;
    std::size_t hidden = 0;
    for (const auto& [x, y] : pts) {
      const double u = (x - x0) / (x1 - x0), v = (y - y0) / (y1 - y0);
      if (u >= 0.0 && u <= 1.0 && (right ? u >= 1.0 - fw : u <= fw) && (top ? v >= 1.0 - fh : v <= fh)) ++hidden;
    }
    if (hidden < best) best = hidden, out.top = top, out.right = right;
  }
  if (best > 0) {
    // Room for the legend beyond the data on its side: the data then fill 1 - fh of the axis.
    const double span = (y1 - y0) / (1.0 - fh);
    out.extend_y = true;
    out.y_min = out.top ? y0 - 0.02 * span : y1 - 1.02 * span;
    out.y_max = out.top ? y0 + 1.02 * span : y1 + 0.02 * span;
  }
  return out;
}

namespace {

/// Display width of a UTF-8 label in characters (continuation bytes are not characters).
std::size_t glyphs(const std::string& t) {
  std::size_t n = 0;
  for (unsigned char ch : t) n += (ch & 0xC0) != 0x80;
  return n;
}

}  // namespace

void render_xy_chart(const std::filesystem::path& png, const XYChart& c, const ChartStyle& s) {
  OffscreenWindow win(s.width, s.height);
  vtkNew<vtkContextView> view;
  view->SetRenderWindow(win.window());
  view->GetRenderer()->SetBackground(1, 1, 1);
  vtkNew<vtkChartXY> chart;
  view->GetScene()->AddItem(chart);
  bool any_label = false;
  std::vector<std::pair<double, double>> plotted;  // every drawn point, in axis coordinates
  std::size_t labels = 0, longest_label = 0;
  for (const auto& sr : c.series) {
    if (sr.x.empty()) continue;
    auto t = vtkSmartPointer<vtkTable>::New();
    vtkNew<vtkDoubleArray> cx, cy;
    cx->SetName("x"), cy->SetName(sr.label.empty() ? "y" : sr.label.c_str());
    // Log axes are drawn as log10 of the data on linear axes: VTK 9.1's chart log scale
    // leaves the plots empty off-screen.
    for (std::size_t i = 0; i < sr.x.size(); ++i) {
      const double x = c.log_x ? std::log10(sr.x[i]) : sr.x[i];
      const double y = c.log_y ? std::log10(sr.y[i]) : sr.y[i];
      if (std::isfinite(x) && std::isfinite(y)) cx->InsertNextValue(x), cy->InsertNextValue(y), plotted.emplace_back(x, y);
    }
    if (!sr.label.empty()) ++labels, longest_label = std::max(longest_label, glyphs(sr.label));
    t->AddColumn(cx), t->AddColumn(cy);
    auto* plot = chart->AddPlot(sr.line ? vtkChart::LINE : vtkChart::POINTS);
    plot->SetInputData(t, 0, 1);
    plot->SetColor(sr.rgb[0], sr.rgb[1], sr.rgb[2], 255);
    plot->SetLabel(sr.label);
    plot->SetLegendVisibility(!sr.label.empty());
    any_label = any_label || !sr.label.empty();
    if (sr.line) {
      plot->SetWidth(sr.size);
    } else if (auto* pts = vtkPlotPoints::SafeDownCast(plot)) {
      pts->SetMarkerStyle(vtkPlotPoints::CIRCLE);
      pts->SetMarkerSize(sr.size);
    }
  }
  chart->SetTitle(c.title);
  style_text(chart->GetTitleProperties(), s, s.font_size);
  chart->GetAxis(vtkAxis::BOTTOM)->SetTitle(c.log_x ? "log10 " + c.x_title : c.x_title);
  chart->GetAxis(vtkAxis::LEFT)->SetTitle(c.log_y ? "log10 " + c.y_title : c.y_title);
  for (int ax : {vtkAxis::BOTTOM, vtkAxis::LEFT}) {
    style_text(chart->GetAxis(ax)->GetTitleProperties(), s, s.font_size);
    style_text(chart->GetAxis(ax)->GetLabelProperties(), s, static_cast<int>(0.8 * s.font_size));
  }
  if (c.fixed_x) {
    auto* ax = chart->GetAxis(vtkAxis::BOTTOM);
    ax->SetBehavior(vtkAxis::FIXED);
    ax->SetRange(c.x_min, c.x_max);
  }
  if (any_label) {
    chart->SetShowLegend(true);
    style_text(chart->GetLegend()->GetLabelProperties(), s, static_cast<int>(0.75 * s.font_size));
    const LegendPlacement at = place_legend(plotted, labels, longest_label, s,
                                            c.fixed_x ? std::optional(std::pair(c.x_min, c.x_max)) : std::nullopt);
    chart->GetLegend()->SetHorizontalAlignment(at.right ? vtkChartLegend::RIGHT : vtkChartLegend::LEFT);
    chart->GetLegend()->SetVerticalAlignment(at.top ? vtkChartLegend::TOP : vtkChartLegend::BOTTOM);
    if (at.extend_y) {
      auto* ay = chart->GetAxis(vtkAxis::LEFT);
      ay->SetBehavior(vtkAxis::FIXED);
      ay->SetRange(at.y_min, at.y_max);
    }
  }
  win.window()->Render();

  save_png(win.window(), png);
}

}  // namespace sfs::render
