#include "sim/cell_builder.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "sim/cell_geometry.hpp"
#include "sim/full_cell.hpp"

namespace sfs::sim {

namespace {

HertzMindlinParams law_of(const Preset& p) {
  const auto& m = p.material;
  return {m.kn, m.kn * m.kt_over_kn, m.gamma_n, m.gamma_t, m.friction, m.diameter};
}

void add_linear_walls(System& s, const Preset& p, std::mt19937_64& rng) {
  auto& P = s.particles();
  const double dw = p.geometry.wall_grain_diameter;
  const double L = p.geometry.linear.length_y;
  const double W = p.geometry.linear.width_x;
  const int ny = std::max(3, static_cast<int>(std::floor(L / dw)));
  const double sy = L / ny;                     // >= dw: spacing along the periodic direction
  // Rows along y: a triangular lattice (rows sqrt(3)/2 sy apart, every other row shifted by
  // half a spacing) or a square one (rows sy apart, aligned).
  const bool square = p.geometry.base_lattice == "square";
  const double h = square ? sy : std::sqrt(3.0) / 2.0 * sy;
  const double jitter = p.geometry.wall_jitter * dw;
  std::uniform_real_distribution<double> jit(-jitter, jitter);
  const double mwall = p.grain_mass(dw);
  // Bottom: rows along y at x = +-(k + 1/2) h, up to the side walls.
  for (int k = 0; (k + 0.5) * h <= 0.5 * W - 0.5 * dw; ++k) {
    for (const int side : {-1, 1}) {
      const double x = side * (k + 0.5) * h;
      for (int m = 0; m < ny; ++m) {
        const double y = (m + (square ? 0.0 : 0.5 * (k % 2))) * sy;
        P.add(x, y, jit(rng), 0.5 * dw, mwall, side < 0 ? 1 : 2);
      }
    }
  }
  if (p.geometry.side_walls == "flat") return;  // planes instead (side_planes)
  // Side walls: rows along y at heights k h, from the bottom to the top of the pour region.
  const double hs = std::sqrt(3.0) / 2.0 * sy;
  for (int k = 1; k * hs <= p.geometry.box_height + dw; ++k) {
    for (const int side : {-1, 1}) {
      for (int m = 0; m < ny; ++m) {
        const double y = (m + 0.5 * (k % 2)) * sy;
        P.add(side * 0.5 * W + jit(rng), y, k * hs, 0.5 * dw, mwall, side < 0 ? 3 : 4);
      }
    }
  }
}

/// The floor of a cylindrical cell as rings about the axis, from the inner wall out, each ring
/// evenly spaced over the sector, so that the lattice continues across the seam (a Cartesian
/// lattice cut to a sector would not). Used where the cell has a seam or an inner wall.
void add_ring_floor(Particles& P, const Preset& p, double h, std::uniform_real_distribution<double>& jit,
                    std::mt19937_64& rng) {
  const auto& c = p.geometry.cylindrical;
  const double dw = p.geometry.wall_grain_diameter;
  const double angle = Sector(c.sector).angle();
  const double mwall = p.grain_mass(dw);
  const bool square = p.geometry.base_lattice == "square";
  for (int k = 0;; ++k) {
    const double r = c.inner_radius + k * h;
    if (r > c.outer_radius - 0.5 * dw) break;
    const int around = std::max(1, static_cast<int>(std::floor(angle * r / dw)));
    const double offset = (k % 2 != 0 && !square) ? 0.5 : 0.0;
    for (int m = 0; m < around; ++m) {
      const double a = angle * (m + offset) / around;
      P.add(r * std::cos(a), r * std::sin(a), jit(rng), 0.5 * dw, mwall, r < c.split_radius ? 1 : 2);
    }
  }
}

/// A cylindrical wall of glued grains at radius R over the sector, in rows up to the top of the
/// pour region, each grain jittered radially.
void add_cylinder_wall(Particles& P, const Preset& p, double R, std::uint8_t part,
                       std::uniform_real_distribution<double>& jit, std::mt19937_64& rng) {
  const double dw = p.geometry.wall_grain_diameter;
  const double angle = Sector(p.geometry.cylindrical.sector).angle();
  const double mwall = p.grain_mass(dw);
  const int around = std::max(1, static_cast<int>(std::floor(angle * R / dw)));
  const double hs = std::sqrt(3.0) / 2.0 * dw;
  for (int k = 1; k * hs <= p.geometry.box_height + dw; ++k) {
    const double offset = (k % 2) * 0.5;
    for (int m = 0; m < around; ++m) {
      const double a = angle * (m + offset) / around;
      const double r = R + jit(rng);
      P.add(r * std::cos(a), r * std::sin(a), k * hs, 0.5 * dw, mwall, part);
    }
  }
}

void add_cylindrical_walls(System& s, const Preset& p, std::mt19937_64& rng) {
  auto& P = s.particles();
  const auto& c = p.geometry.cylindrical;
  const double dw = p.geometry.wall_grain_diameter;
  const double Rs = c.split_radius;
  const double Ro = c.outer_radius;
  const bool square = p.geometry.base_lattice == "square";
  const double h = square ? dw : std::sqrt(3.0) / 2.0 * dw;
  const double jitter = p.geometry.wall_jitter * dw;
  std::uniform_real_distribution<double> jit(-jitter, jitter);
  const double mwall = p.grain_mass(dw);
  if (c.sector < 360.0 || c.has_inner_wall()) {
    add_ring_floor(P, p, h, jit, rng);
  } else {
    const double rmax = Ro - 0.5 * dw;
    const int rows = static_cast<int>(std::ceil(rmax / h));
    for (int k = -rows; k <= rows; ++k) {
      const double y = k * h;
      const double shift = (k % 2 != 0 && !square) ? 0.5 * dw : 0.0;
      const int cols = static_cast<int>(std::ceil(rmax / dw)) + 1;
      for (int m = -cols; m <= cols; ++m) {
        const double x = m * dw + shift;
        const double r = std::hypot(x, y);
        if (r > rmax) continue;
        P.add(x, y, jit(rng), 0.5 * dw, mwall, r < Rs ? 1 : 2);
      }
    }
  }
  add_cylinder_wall(P, p, Ro, 3, jit, rng);
  if (c.has_inner_wall()) add_cylinder_wall(P, p, c.inner_radius, 4, jit, rng);
}

/// The flat side walls of a linear cell (geometry.side_walls = "flat"): frictional planes
/// at x = -+W/2, sliding along y at -half and +half with their plates. They are part of
/// the cell's description, not of a checkpoint, so build_cell and set_driving make them.
void side_planes(System& s, const Preset& p, double half) {
  auto& planes = s.planes();
  planes.clear();
  if (p.geometry.type != GeometryType::linear || p.geometry.side_walls != "flat") return;
  const double W = p.geometry.linear.width_x;
  PlaneWall lo, hi;
  lo.name = "side x=-W/2", lo.axis = 0, lo.position = -0.5 * W, lo.side = 1, lo.velocity[1] = -half;
  hi.name = "side x=+W/2", hi.axis = 0, hi.position = 0.5 * W, hi.side = -1, hi.velocity[1] = half;
  planes = {lo, hi};
}

/// Wall parts of the cell, all at rest.
void name_wall_parts(System& s, const Preset& p) {
  auto& w = s.walls();
  if (p.geometry.type == GeometryType::linear) {
    w.assign(5, WallMotion{});
    w[1].name = "bottom x<0", w[2].name = "bottom x>0";
    w[3].name = "side x=-W/2", w[4].name = "side x=+W/2";
  } else {
    w.assign(p.geometry.cylindrical.has_inner_wall() ? 5 : 4, WallMotion{});
    w[1].name = "disc r<R_s", w[2].name = "bottom r>R_s", w[3].name = "outer wall";
    if (w.size() > 4) w[4].name = "inner wall";
  }
}

void pour(System& s, const Preset& p, std::mt19937_64& rng) {
  auto sites = pour_sites(p);
  // Random sites, then the lowest layers first: the pile starts loose and random but
  // no grain falls far (a long free fall would hit the pile at high speed).
  std::shuffle(sites.begin(), sites.end(), rng);
  const double spacing = 1.05 * max_grain_diameter(p);
  std::stable_sort(sites.begin(), sites.end(), [&](const Vec3& a, const Vec3& b) {
    return std::floor(a.z / spacing + 0.5) < std::floor(b.z / spacing + 0.5);
  });
  const double dmean = p.material.diameter;
  const double poly = p.material.polydispersity;
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  auto& P = s.particles();
  for (std::int64_t n = 0; n < p.geometry.grains; ++n) {
    const double d = dmean * (1.0 + poly * unit(rng));
    const double room = 0.45 * (spacing - d);  // jitter that keeps neighbours apart
    const auto& c = sites[static_cast<std::size_t>(n)];
    const auto i = P.add(c.x + room * unit(rng), c.y + room * unit(rng), c.z + room * unit(rng),
                         0.5 * d, p.grain_mass(d), 0);
    P.vx[i] = 0.1 * unit(rng);
    P.vy[i] = 0.1 * unit(rng);
    P.vz[i] = 0.1 * unit(rng);
  }
}

}  // namespace

SystemConfig system_config(const Preset& p) {
  SystemConfig c;
  c.law = law_of(p);
  c.dt = p.integration.dt;
  c.skin = p.integration.skin;
  c.gravity = 1.0;
  c.sort_every = p.integration.sort_every;
  c.max_overlap = p.integration.max_overlap;
  const double margin = 2.0 * p.geometry.wall_grain_diameter;
  const double top = 2.0 * p.geometry.box_height + 10.0;
  if (p.geometry.type == GeometryType::linear) {
    c.domain.periodic_y = true;
    c.domain.ly = p.geometry.linear.length_y;
    const double hw = 0.5 * p.geometry.linear.width_x;
    c.domain.lo[0] = -hw - margin, c.domain.hi[0] = hw + margin;
  } else {
    const double ro = p.geometry.cylindrical.outer_radius + margin;
    c.domain.lo[0] = -ro, c.domain.hi[0] = ro;
    c.domain.lo[1] = -ro, c.domain.hi[1] = ro;
    c.domain.sector = Sector(p.geometry.cylindrical.sector);
  }
  c.domain.lo[2] = -margin, c.domain.hi[2] = top;
  return c;
}

System build_cell(const Preset& p) {
  if (p.geometry.type == GeometryType::cylindrical && p.geometry.cylindrical.tiled_from > 0.0) {
    // The full cell as the turned copies of a sector's cell (sim/full_cell.hpp): the cell
    // `lammps export` writes for a sector preset, grain for grain.
    Preset sector = p;
    auto& c = sector.geometry.cylindrical;
    c.sector = c.tiled_from, c.tiled_from = 0.0;
    const Sector tiles(c.sector);
    sector.geometry.grains = p.geometry.grains / tiles.copies();
    const System one = build_cell(sector);
    System s(system_config(p));
    name_wall_parts(s, p);
    s.particles() = full_cell_of(one.particles(), tiles);
    return s;
  }
  System s(system_config(p));
  std::mt19937_64 rng(p.seed);
  name_wall_parts(s, p);
  side_planes(s, p, 0.0);
  if (p.geometry.type == GeometryType::linear)
    add_linear_walls(s, p, rng);
  else
    add_cylindrical_walls(s, p, rng);
  pour(s, p, rng);
  // Free grains get ids after the walls; ids are the order of creation.
  return s;
}

void set_driving(System& s, const Preset& p) {
  name_wall_parts(s, p);
  auto& w = s.walls();
  using K = WallMotion::Kind;
  if (p.geometry.type == GeometryType::linear) {
    const double half = 0.5 * p.driving.velocity;
    for (int k : {1, 3}) w[k].kind = K::translate, w[k].vx = 0, w[k].vy = -half, w[k].vz = 0;
    for (int k : {2, 4}) w[k].kind = K::translate, w[k].vx = 0, w[k].vy = half, w[k].vz = 0;
    side_planes(s, p, half);
  } else {
    const bool disc = p.geometry.cylindrical.rotating == "disc";
    for (std::size_t k = 1; k < w.size(); ++k) {
      // The inner wall turns with the disc.
      const bool with_disc = k == 1 || k == 4;
      const bool turns = disc ? with_disc : !with_disc;
      w[k].kind = turns ? K::rotate : K::fixed;
      w[k].omega = turns ? p.driving.omega : 0.0;
      w[k].cx = w[k].cy = 0.0;
    }
  }
}

}  // namespace sfs::sim
