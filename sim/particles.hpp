#pragma once
// Grain state as structure-of-arrays (LAMMPS's per-atom arrays): the force loop and the
// integrator stream through contiguous doubles. Free grains and glued wall grains live
// in the same arrays; `part` says which is which (0 = free, k > 0 = wall part k).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim/cache_aligned.hpp"

namespace sfs::sim {

/// One value per grain, cache-line aligned (sim/cache_aligned.hpp): the integrator's and the
/// packing's vectorised passes stream through these.
using GrainColumn = CacheAlignedVector<double>;

struct Particles {
  GrainColumn x, y, z;                       ///< position [d]
  GrainColumn vx, vy, vz;                    ///< velocity [d/t0]
  GrainColumn wx, wy, wz;                    ///< angular velocity [rad/t0]
  GrainColumn fx, fy, fz;                    ///< force [m g]
  GrainColumn tx, ty, tz;                    ///< torque [m g d]
  GrainColumn radius;                        ///< [d]
  GrainColumn mass;                          ///< [m]
  GrainColumn x0, y0, z0;                    ///< wall grains: position at driven time 0
  CacheAlignedVector<std::int64_t> id;       ///< stable identity across sorts and restarts
  CacheAlignedVector<std::uint8_t> part;     ///< 0 free grain, k > 0 wall part k

  [[nodiscard]] std::size_t size() const { return x.size(); }
  [[nodiscard]] bool is_wall(std::size_t i) const { return part[i] != 0; }

  /// Appends a grain at rest.
  std::size_t add(double px, double py, double pz, double r, double m, std::uint8_t wall_part);
  /// Reorders every array by perm (new index k holds old index perm[k]).
  void permute(const std::vector<std::size_t>& perm);
  void reserve(std::size_t n);
};

}  // namespace sfs::sim
