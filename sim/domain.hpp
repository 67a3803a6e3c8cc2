#pragma once
// The simulation domain: periodic along y (the linear cell's split direction) and
// optionally along x, open elsewhere. Grains that leave the bounds abort the run.
// Periodic boxes span [0, L) along their axis.
#include <cmath>

namespace sfs::sim {

struct Domain {
  bool periodic_x = false;
  double lx = 0.0;  ///< periodic length along x [d]
  bool periodic_y = false;
  double ly = 0.0;  ///< periodic length along y [d]
  /// Bounds a grain centre must stay within (else the run aborts) [d].
  double lo[3] = {-1e30, -1e30, -1e30};
  double hi[3] = {1e30, 1e30, 1e30};

  /// Minimum image of an x separation (|dx| <= lx/2 after this).
  [[nodiscard]] double wrap_dx(double dx) const {
    if (!periodic_x) return dx;
    if (dx > 0.5 * lx) return dx - lx;
    if (dx < -0.5 * lx) return dx + lx;
    return dx;
  }
  [[nodiscard]] double remap_x(double x) const {
    if (!periodic_x) return x;
    if (x >= lx || x < 0.0) return x - lx * std::floor(x / lx);
    return x;
  }
  /// Minimum image of a y separation (|dy| <= ly/2 after this).
  [[nodiscard]] double wrap_dy(double dy) const {
    if (!periodic_y) return dy;
    if (dy > 0.5 * ly) return dy - ly;
    if (dy < -0.5 * ly) return dy + ly;
    return dy;
  }
  /// Puts a y coordinate back into [0, ly).
  [[nodiscard]] double remap_y(double y) const {
    if (!periodic_y) return y;
    if (y >= ly) return y - ly * std::floor(y / ly);
    if (y < 0.0) return y - ly * std::floor(y / ly);
    return y;
  }
};

}  // namespace sfs::sim
