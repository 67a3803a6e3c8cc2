#pragma once
// Rigid motion of glued wall-grain parts (LAMMPS `fix move` on a `fix freeze` group):
// positions are prescribed from each grain's reference position at driven time 0,
// never integrated, and wall grains feel no gravity. The forces the free grains
// exert on each part are summed for diagnostics (the wall loads).
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sim/domain.hpp"
#include "sim/particles.hpp"
#include "sim/thread_ranges.hpp"

namespace sfs::sim {

struct WallMotion {
  enum class Kind { fixed, translate, rotate };
  std::string name;            ///< e.g. "bottom x<0", used in diagnostics
  Kind kind = Kind::fixed;
  double vx = 0, vy = 0, vz = 0;  ///< translate: velocity [d/t0]
  double omega = 0;               ///< rotate: angular velocity about the z axis through (cx, cy) [rad/t0]
  double cx = 0, cy = 0;
};

/// A rotating wall grain's offset from the axis at driven time t: its reference offset turned
/// by omega t (`turn` = {cos, sin} of it).
inline std::array<double, 2> turned_offset(const WallMotion& m, double x0, double y0, const std::array<double, 2>& turn) {
  const double rx = x0 - m.cx, ry = y0 - m.cy;
  return {turn[0] * rx - turn[1] * ry, turn[1] * rx + turn[0] * ry};
}

/// A wall grain's velocity under motion m, a rotating one's from its offset (qx, qy) from the
/// axis: the body's velocity there (as LAMMPS fix move sets it).
inline std::array<double, 3> wall_velocity(const WallMotion& m, double qx, double qy) {
  switch (m.kind) {
    case WallMotion::Kind::translate: return {m.vx, m.vy, m.vz};
    case WallMotion::Kind::rotate: return {-m.omega * qy, m.omega * qx, 0.0};
    case WallMotion::Kind::fixed: break;
  }
  return {0.0, 0.0, 0.0};
}

/// Where a wall grain of motion m is at driven time t, from its reference position at time 0:
/// the one rule of the walls' motion, for the engine (move_walls) and for lammps import,
/// which checks that a dump's wall grains moved with the drive. `turn` is {cos, sin} of
/// omega t for a rotation (taken once per part by move_walls), unused otherwise.
inline void wall_position(const WallMotion& m, const Domain& d, double x0, double y0, double z0, double t,
                          const std::array<double, 2>& turn, double& x, double& y, double& z) {
  switch (m.kind) {
    case WallMotion::Kind::fixed:
      x = x0, y = y0, z = z0;
      return;
    case WallMotion::Kind::translate:
      x = d.remap_x(x0 + m.vx * t), y = d.remap_y(y0 + m.vy * t), z = z0 + m.vz * t;
      return;
    case WallMotion::Kind::rotate: {
      const auto q = turned_offset(m, x0, y0, turn);
      x = m.cx + q[0], y = m.cy + q[1], z = z0;
      return;
    }
  }
}

/// Sets position, velocity and angular velocity of the given wall grains (part != 0) for
/// driven time t (a thread's part of a step moves its own: walls_in).
void move_walls(Particles& p, const std::vector<WallMotion>& motions, const Domain& d, double t,
                std::span<const std::uint32_t> grains);
/// The wall grains (part != 0), in increasing index: a step moves these only, not a scan
/// of every grain for its flag.
[[nodiscard]] std::vector<std::uint32_t> wall_grains(const Particles& p);
/// The wall grains (increasing, from wall_grains) within grains r.
[[nodiscard]] std::span<const std::uint32_t> walls_in(const std::vector<std::uint32_t>& walls, GrainRange r);

}  // namespace sfs::sim
