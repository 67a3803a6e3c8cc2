#pragma once
// The pairs across a sector's seam (docs/design.md §17): a grain near one face and the image
// of a grain near the other. They are found at each neighbour-list build, kept in a list of
// their own and all tested at every force evaluation (sim/seam_forces.hpp): they are few, the
// grains of the two faces, and the vectorised loop over the interior pairs stays as it is.
#include <cstdint>
#include <span>
#include <vector>

#include "sim/domain.hpp"
#include "sim/particles.hpp"

namespace sfs::sim {

/// Seam pair k: owner[k] (the lower index) and partner[k], seen through its image
/// R(image[k] sector angles) x_partner; its spring (3 per pair) in the owner's frame,
/// oriented for the owner, as every pair's.
struct SeamPairs {
  std::vector<std::uint32_t> owner, partner;
  std::vector<std::int8_t> image;
  std::vector<double> history;
  [[nodiscard]] std::size_t size() const { return owner.size(); }
};

/// Every pair of grains of p within R_i + R_j + skin of each other across the seam of d's
/// sector (none in a full cell), sorted by owner then partner, history zero. Pairs of two
/// wall grains are left out, as in the list proper.
[[nodiscard]] SeamPairs find_seam_pairs(const Particles& p, const Domain& d, double skin);

/// Rotates every grain outside d's sector back into it: position, velocity, angular velocity,
/// and a wall grain's reference position (its motion is a rigid one about the axis, so the
/// rotated reference moves it where the rotated grain is). Returns the sector angles each
/// grain was rotated by, indexed by grain id (empty when nothing was rotated).
std::vector<std::int16_t> fold_into_sector(Particles& p, const Domain& d);

}  // namespace sfs::sim
