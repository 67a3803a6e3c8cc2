#pragma once
// Every pair of a dumped frame's atoms that touches, found by a cell list: what the frame's
// contacts dump must list (lammps import, docs/design.md §15). A dump is trusted for nothing:
// a contact left out of it would be a force left out of the stress without a word, and a pair
// overlapping far beyond what the engine lets a run reach is no run of the preset.
#include <cstddef>
#include <vector>

#include "sim/domain.hpp"

namespace sfs::lammps {

struct TouchingPair {
  std::size_t i, j;  ///< rows, i < j
  double overlap;    ///< r_i + r_j - distance [d], > 0
};

/// The pairs whose centres lie closer than the sum of their radii by more than `round_off`
/// of it (positions are dumped to the last digit, so a pair at contact to round-off may be
/// listed or not), pairs of two wall grains left out (the deck excludes them), with the
/// domain's periodic axes' minimum image.
[[nodiscard]] std::vector<TouchingPair> touching_pairs(const std::vector<double>& x, const std::vector<double>& y,
                                                       const std::vector<double>& z, const std::vector<double>& r,
                                                       const std::vector<char>& wall, const sim::Domain& dom, double round_off);

}  // namespace sfs::lammps
