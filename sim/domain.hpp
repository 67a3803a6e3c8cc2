#pragma once
// The simulation domain: periodic along y (the linear cell's split direction) and
// optionally along x, or a sector of a cylinder with angular periodic faces (sim/sector.hpp),
// open elsewhere. Grains that leave the bounds abort the run. Periodic boxes span [0, L)
// along their axis.
#include <cmath>
#include <limits>

#include "core/exact_fp_guard.hpp"
#include "sim/sector.hpp"

namespace sfs::sim {

struct Domain {
  /// The minimum image along one axis, as LAMMPS's: one period subtracted (added) where
  /// a separation exceeds (falls below) half of it; an open axis has an infinite half
  /// period and never wraps. A value with selects, not branches: hot loops take it once
  /// (image_x(), image_y()) and vectorise (sim/distance_test.hpp does the same in AVX-512).
  struct MinimumImage {
    double half, period;
    [[nodiscard]] double operator()(double v) const {
      return v > half ? v - period : (v < -half ? v + period : v);
    }
  };
  [[nodiscard]] MinimumImage image_x() const { return image(periodic_x, lx); }
  [[nodiscard]] MinimumImage image_y() const { return image(periodic_y, ly); }

  bool periodic_x = false;
  double lx = 0.0;  ///< periodic length along x [d]
  bool periodic_y = false;
  double ly = 0.0;  ///< periodic length along y [d]
  /// The cylindrical cell's angular periodicity about the z axis (the full cell: no seam).
  Sector sector;
  /// Bounds a grain centre must stay within (else the run aborts) [d].
  double lo[3] = {-1e30, -1e30, -1e30};
  double hi[3] = {1e30, 1e30, 1e30};

  /// Minimum image of an x separation (|dx| <= lx/2 after this).
  [[nodiscard]] double wrap_dx(double dx) const { return image_x()(dx); }
  /// Puts an x coordinate back into [0, lx).
  [[nodiscard]] double remap_x(double x) const { return remap(periodic_x, lx, x); }
  /// Minimum image of a y separation (|dy| <= ly/2 after this).
  [[nodiscard]] double wrap_dy(double dy) const { return image_y()(dy); }
  /// Puts a y coordinate back into [0, ly).
  [[nodiscard]] double remap_y(double y) const { return remap(periodic_y, ly, y); }

private:
  /// A coordinate of a periodic axis back into [0, period); untouched inside it, so that a
  /// grain that did not cross keeps its bits.
  static double remap(bool periodic, double period, double v) {
    if (!periodic || (v < period && v >= 0.0)) return v;
    return v - period * std::floor(v / period);
  }
  static MinimumImage image(bool periodic, double period) {
    return {periodic ? 0.5 * period : std::numeric_limits<double>::infinity(), period};
  }
};

}  // namespace sfs::sim
