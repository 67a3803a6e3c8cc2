#pragma once
// A 2-D chart off-screen (vtkChartXY): point and line series, axis titles with Greek
// letters (TrueType font), optional log axes and a legend. Every chart figure uses it.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "render/ratio_chart.hpp"

namespace sfs::render {

struct Series {
  std::vector<double> x, y;
  bool line = false;                       ///< line through the points, else markers
  std::array<unsigned char, 3> rgb = {0, 0, 0};
  float size = 6.0f;                       ///< marker size or line width [px]
  std::string label;                       ///< legend entry ("" = not listed)
};

struct XYChart {
  std::string title, x_title, y_title;
  bool log_x = false, log_y = false;  ///< plot log10 of the data (axis titles say so)
  bool fixed_x = false;               ///< the x axis spans [x_min, x_max] (panels sharing an axis)
  double x_min = 0, x_max = 1;
  std::vector<Series> series;
};

/// Where the legend goes: the plot's corner that hides the fewest data points (top right,
/// VTK's default, on a tie), with the y axis extended beyond the data on the legend's side
/// when every corner hides some, so that no point is drawn under it. `pts` are the plotted
/// points in axis coordinates (log10 already taken); the legend's size is estimated from
/// its rows, its longest label (characters) and the style's font and figure size; `x_range`
/// is a fixed x axis's span (points outside it are not drawn).
struct LegendPlacement {
  bool top = true, right = true;
  bool extend_y = false;        ///< the y axis spans [y_min, y_max] instead of VTK's own range
  double y_min = 0, y_max = 1;
};
[[nodiscard]] LegendPlacement place_legend(const std::vector<std::pair<double, double>>& pts, std::size_t labels,
                                           std::size_t longest_label, const ChartStyle& style,
                                           std::optional<std::pair<double, double>> x_range = std::nullopt);

void render_xy_chart(const std::filesystem::path& png, const XYChart& c, const ChartStyle& style);

}  // namespace sfs::render
