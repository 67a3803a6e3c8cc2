#include "sim/walls.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace sfs::sim {

namespace {
/// Parts a grain can belong to: Particles::part is one byte.
constexpr std::size_t part_limit = 256;
}  // namespace

void move_walls(Particles& p, const std::vector<WallMotion>& motions, const Domain& d, double t,
                std::span<const std::uint32_t> grains) {
  // A rotation's cosine and sine at t, once per part: the same for all its grains (before,
  // they were taken for each grain, two library calls per wall grain and step).
  std::array<std::array<double, 2>, part_limit> turn{};
  for (std::size_t k = 0; k < std::min(motions.size(), part_limit); ++k)
    if (motions[k].kind == WallMotion::Kind::rotate) {
      const double a = motions[k].omega * t;
      turn[k] = {std::cos(a), std::sin(a)};
    }
  for (const std::uint32_t i : grains) {
    const WallMotion& m = motions[p.part[i]];
    switch (m.kind) {
      case WallMotion::Kind::fixed:
        wall_position(m, d, p.x0[i], p.y0[i], p.z0[i], t, turn[p.part[i]], p.x[i], p.y[i], p.z[i]);
        p.vx[i] = p.vy[i] = p.vz[i] = 0.0;
        p.wx[i] = p.wy[i] = p.wz[i] = 0.0;
        break;
      case WallMotion::Kind::translate:
        wall_position(m, d, p.x0[i], p.y0[i], p.z0[i], t, turn[p.part[i]], p.x[i], p.y[i], p.z[i]);
        p.vx[i] = m.vx, p.vy[i] = m.vy, p.vz[i] = m.vz;
        p.wx[i] = p.wy[i] = p.wz[i] = 0.0;
        break;
      case WallMotion::Kind::rotate: {
        // Rigid rotation about the vertical axis: the grains also spin at omega (as
        // LAMMPS fix move rotate sets omega), so the contact velocity is that of the body.
        const auto q = turned_offset(m, p.x0[i], p.y0[i], turn[p.part[i]]);
        p.x[i] = m.cx + q[0], p.y[i] = m.cy + q[1], p.z[i] = p.z0[i];
        const auto v = wall_velocity(m, q[0], q[1]);
        p.vx[i] = v[0], p.vy[i] = v[1], p.vz[i] = v[2];
        p.wx[i] = 0.0, p.wy[i] = 0.0, p.wz[i] = m.omega;
        break;
      }
    }
  }
}

std::vector<std::uint32_t> wall_grains(const Particles& p) {
  std::vector<std::uint32_t> walls;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.is_wall(i)) walls.push_back(static_cast<std::uint32_t>(i));
  return walls;
}

std::span<const std::uint32_t> walls_in(const std::vector<std::uint32_t>& walls, GrainRange r) {
  const auto first = std::lower_bound(walls.begin(), walls.end(), r.begin,
                                      [](std::uint32_t w, std::int64_t i) { return w < i; });
  const auto last = std::lower_bound(first, walls.end(), r.end,
                                     [](std::uint32_t w, std::int64_t i) { return w < i; });
  return {first, last};
}

}  // namespace sfs::sim
