#pragma once
// Verlet half list built from a cell list, with a skin and displacement-triggered
// rebuilds (LAMMPS `neighbor SKIN bin` + `neigh_modify every 1 delay 0 check yes`).
//
// Pairs are stored by owner (the grain of lower memory index), partners sorted, as a
// flat CSR slab with the tangential history parallel to it (LAMMPS fix neigh/history).
// A reverse CSR lists, for each grain, the pairs where it is the partner, so forces can
// be gathered per grain in a fixed order: the same bits for any thread count.
// History survives rebuilds and re-orderings: it is carried by grain id.
#include <cstdint>
#include <vector>

#include "sim/domain.hpp"
#include "sim/particles.hpp"

namespace sfs::sim {

class NeighborList {
public:
  /// Rebuilds the list for the current positions; history of pairs that are still
  /// listed is carried over, oriented for the new owner.
  void build(const Particles& p, const Domain& d, double skin);
  /// True once any grain moved more than skin/2 since the last build.
  [[nodiscard]] bool needs_rebuild(const Particles& p, const Domain& d) const;
  /// Called after particles were permuted by perm (new k = old perm[k]); the list is
  /// invalid until the next build, but history is kept by id.
  void note_permutation() { valid_ = false; }

  [[nodiscard]] std::size_t pairs() const { return partner.size(); }
  [[nodiscard]] bool valid() const { return valid_; }
  [[nodiscard]] double skin() const { return skin_; }
  [[nodiscard]] std::int64_t builds() const { return builds_; }

  // CSR by owner: pairs of owner i are [offset[i], offset[i+1]).
  std::vector<std::uint32_t> offset;
  std::vector<std::uint32_t> partner;
  std::vector<double> history;  ///< 3 per pair, oriented for the owner
  // Reverse CSR: pairs where grain j is the partner are rev_pair[rev_offset[j] .. rev_offset[j+1]).
  std::vector<std::uint32_t> rev_offset;
  std::vector<std::uint32_t> rev_pair;
  std::vector<std::uint32_t> rev_pos;  ///< position of pair k in rev_pair (its inverse)
  // Positions at the last build, for the displacement check.
  std::vector<double> xb, yb, zb;

  /// Raw state for checkpoints.
  struct State {
    std::vector<std::uint32_t> offset, partner, rev_offset, rev_pair;
    std::vector<double> history, xb, yb, zb;
    double skin;
    std::int64_t builds;
  };
  [[nodiscard]] State state() const;
  void restore(State s, const Particles& p);

private:
  void carry_history(const Particles& p, std::vector<double>& new_history) const;

  double skin_ = 0.0;
  bool valid_ = false;
  std::int64_t builds_ = 0;
  // History of the last list keyed by grain id: ids of owners, partners, xi.
  std::vector<std::int64_t> owner_id_, partner_id_;
};

}  // namespace sfs::sim
