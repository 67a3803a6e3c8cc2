#include "sim/cell_geometry.hpp"

#include <cmath>

#include "sim/sector.hpp"

namespace sfs::sim {

double max_grain_diameter(const Preset& p) {
  return p.material.diameter * (1.0 + p.material.polydispersity);
}

namespace {

/// Calls site(x, y, z) for every pour site, in the order pour_sites lists them.
template <class Site>
void visit_pour_sites(const Preset& p, Site&& site) {
  const double s = 1.05 * max_grain_diameter(p);
  // Clearance from a wall-grain centre plane: its radius plus its largest jitter (a flat
  // side wall needs none).
  const double dw = (1.0 + 2.0 * p.geometry.wall_jitter) * p.geometry.wall_grain_diameter;
  const double z0 = 0.5 * dw + 0.5 * s;
  const double z1 = p.geometry.box_height - 0.5 * s;
  if (p.geometry.type == GeometryType::linear) {
    const double side = p.geometry.side_walls == "flat" ? 0.0 : 0.5 * dw;
    const double half = 0.5 * p.geometry.linear.width_x - side - 0.5 * s;
    const auto ny = static_cast<int>(std::floor(p.geometry.linear.length_y / s));
    const double sy = ny > 0 ? p.geometry.linear.length_y / ny : s;
    for (double z = z0; z <= z1; z += s)
      for (int iy = 0; iy < ny; ++iy)
        for (double x = -half; x <= half + 1e-12; x += s)
          site(x, (iy + 0.5) * sy, z);
  } else {
    const auto& c = p.geometry.cylindrical;
    const double rmax = c.outer_radius - 0.5 * dw - 0.5 * s;
    // Clear of the inner wall, and in a sector half a spacing clear of both faces, so that
    // no grain is poured onto another's image across the seam.
    const double rmin = c.has_inner_wall() ? c.inner_radius + 0.5 * dw + 0.5 * s : 0.0;
    const Sector sector(c.sector);
    const auto inside = [&](double x, double y) {
      const double r2 = x * x + y * y;
      if (r2 > rmax * rmax || r2 < rmin * rmin) return false;
      if (!sector.has_seam()) return true;
      return Sector::above_face_0(x, y) >= 0.5 * s && sector.below_far_face(x, y) >= 0.5 * s &&
             sector.fold_steps(x, y) == 0;
    };
    for (double z = z0; z <= z1; z += s)
      for (double y = -rmax; y <= rmax + 1e-12; y += s)
        for (double x = -rmax; x <= rmax + 1e-12; x += s)
          if (inside(x, y)) site(x, y, z);
  }
}

}  // namespace

std::vector<Vec3> pour_sites(const Preset& p) {
  std::vector<Vec3> sites;
  visit_pour_sites(p, [&](double x, double y, double z) { sites.push_back({x, y, z}); });
  return sites;
}

std::int64_t pour_site_count(const Preset& p) {
  std::int64_t n = 0;
  visit_pour_sites(p, [&](double, double, double) { ++n; });
  return n;
}

}  // namespace sfs::sim
