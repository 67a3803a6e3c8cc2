#pragma once
// Rigid motion of glued wall-grain parts (LAMMPS `fix move` on a `fix freeze` group):
// positions are prescribed from each grain's reference position at driven time 0,
// never integrated, and wall grains feel no gravity. The forces the free grains
// exert on each part are summed for diagnostics (the wall loads).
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
