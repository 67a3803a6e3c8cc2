#pragma once
// Cross-section maps (the paper's Fig. 3): a cell field coloured with a perceptually
// uniform map (viridis; a diverging blue-grey-red map centred on an expected value for
// signed ratios), masked cells grey, and optionally the dashed contour of a second field
// at a level (the I = I_cut boundary), drawn as geometry since OpenGL2 has no stipple.
#include <filesystem>
#include <string>
#include <vector>

#include "render/ratio_chart.hpp"

namespace sfs::render {

struct MapPanel {
  std::vector<double> x, z;      ///< cell centres
  std::vector<double> values;    ///< nz x nx, z-major; NaN = masked
  bool log10 = false;            ///< colour log10 of the values (for gamma_dot, I)
  bool diverging = false;        ///< diverging map centred on `centre`
  double centre = 0.0;
  std::string title, x_title = "x [d]", z_title = "z [d]";
  std::vector<double> contour;   ///< nz x nx field whose level set is dashed (empty: none)
  double contour_level = 0.0;
  std::vector<double> iso;       ///< nz x nx field drawn as solid iso-lines (e.g. the sheets)
  std::vector<double> iso_levels;
};

/// Colour range actually used (after log10), for tests and legends.
struct MapRange {
  double lo, hi;
};
[[nodiscard]] MapRange map_range(const MapPanel& p);
/// The RGB (0..1) the map gives a value (after log10 when asked).
void map_colour(const MapPanel& p, double value, double rgb[3]);
/// Level-set segments of a field in data coordinates, pairs of points (marching squares;
/// squares with a NaN corner are skipped).
[[nodiscard]] std::vector<double> level_segments(const std::vector<double>& x, const std::vector<double>& z,
                                                 const std::vector<double>& field, double level);
/// The dashed contour's segments.
[[nodiscard]] std::vector<double> contour_segments(const MapPanel& p);

/// Renders the map to a PNG; also returns where the plot area landed (pixels), so tests
/// can map pixels back to data coordinates.
struct PlotArea {
  double x0, y0, x1, y1;  ///< pixel corners of the data range (origin bottom-left)
  double xmin, xmax, zmin, zmax;
};
PlotArea render_map(const std::filesystem::path& png, const MapPanel& p, const ChartStyle& style);

}  // namespace sfs::render
