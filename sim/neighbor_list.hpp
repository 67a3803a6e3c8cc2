#pragma once
// Verlet half list built from a cell list, with a skin and displacement-triggered
// rebuilds (LAMMPS `neighbor SKIN bin` + `neigh_modify every 1 delay 0 check yes`).
//
// Pairs are stored by owner (the grain of lower memory index), partners sorted, as a
// flat CSR slab with the tangential history parallel to it (LAMMPS fix neigh/history);
// while an active list (below) lasts, its pairs' history lives in its own order instead
// (Active::history) and is written back at the next filter or build.
// A reverse CSR lists, for each grain, the pairs where it is the partner, so forces can
// be gathered per grain in a fixed order (force_loop.hpp).
// History survives rebuilds and re-orderings: it is carried by grain id.
//
// Two levels (multi-level Verlet lists): the list proper holds pairs within
// R_i + R_j + skin and is rebuilt from cells when a grain moved skin/2; the *active*
// list, which the force loop walks, holds the subset within R_i + R_j + s_a and is
// re-filtered from the list proper when a grain moved s_a/2. s_a is chosen at each
// filter from the fastest grain, so that a filter lasts about 50 steps (within
// [skin/100, skin/4]): in a dense slow flow it is far below the skin. In a dense slow flow
// most listed pairs are not touching; the active list spares testing them every step.
// Physics is unchanged: every pair that can touch before the next filter is active.
//
// In a sector of a cylinder (sim/sector.hpp) the pairs across the seam are a list of their own
// (SeamPairs, sim/seam_pairs.hpp): the list proper and the active list hold interior pairs
// only, which the vectorised force loop walks unchanged.
#include <cstdint>
#include <span>
#include <vector>

#include "sim/domain.hpp"
#include "sim/particles.hpp"
#include "sim/seam_pairs.hpp"
#include "sim/thread_ranges.hpp"

namespace sfs::sim {

struct PackedPosition;  // sim/distance_test.hpp: the force loop's record of a grain's position

class NeighborList {
public:
  /// Rebuilds the list (and the seam pairs of a sector) for the current positions; history
  /// of pairs that are still listed is carried over, oriented for the new owner and in its
  /// frame. folds: the sector angles each grain was just rotated by (fold_into_sector), by
  /// grain id; empty where none was.
  void build(const Particles& p, const Domain& d, double skin, double dt, std::span<const std::int16_t> folds = {});
  enum class Update { none, refilter, rebuild };
  /// Largest squared displacements since the last build and since the last filter.
  struct Moved {
    double build = 0.0, filter = 0.0;
  };
  /// The largest displacements among grains r, in one vectorised pass (a thread's part of
  /// a step; the step takes the maximum over its threads).
  [[nodiscard]] Moved moved(const Particles& p, const Domain& d, GrainRange r) const;
  /// What the list needs after the grains moved by m (the maximum over all grains): a
  /// rebuild once any grain moved more than skin/2 since the last build, else a re-filter
  /// once any moved more than the active skin/2 since the last filter.
  [[nodiscard]] Update update_for(const Particles& p, Moved m) const;
  /// Re-filters the active list from the list proper (positions must be those of a
  /// valid list: no rebuild needed). packed: the grains' current positions as the force
  /// loop's records (pack_grains), if the caller has them: then the pairs are tested eight
  /// at a time (with AVX-512; the same operations, the same list).
  void refilter(const Particles& p, const Domain& d, double dt, const PackedPosition* packed = nullptr);
  /// Called after particles were permuted by perm (new k = old perm[k]); the list is
  /// invalid until the next build, but history is kept by id.
  void note_permutation() { valid_ = false; }

  [[nodiscard]] std::size_t pairs() const { return partner.size(); }
  [[nodiscard]] bool valid() const { return valid_; }
  [[nodiscard]] std::int64_t builds() const { return builds_; }

  // CSR by owner: pairs of owner i are [offset[i], offset[i+1]).
  std::vector<std::uint32_t> offset;
  std::vector<std::uint32_t> partner;
  // Reverse CSR: pairs where grain j is the partner are rev_pair[rev_offset[j] .. rev_offset[j+1]).
  std::vector<std::uint32_t> rev_offset;
  std::vector<std::uint32_t> rev_pair;
  // Positions at the last build, for the displacement check.
  GrainColumn xb, yb, zb;

  /// Weights in Active::work, in units of one listed pair's distance test: a touching
  /// pair's gather, law and sums cost about three, a grain's own share of a step (packing,
  /// its sums, kicks and drift) about two (measured on the benchmark's packing).
  static constexpr std::uint32_t contact_work_weight = 3;
  static constexpr std::uint32_t owner_work_weight = 2;
  /// Extra weight of a pair whose partner lies in the next thread's range.
  static constexpr std::uint32_t border_work_weight = 24;

  /// The active list: CSR by owner like the list proper; pair a is list pair pair[a].
  struct Active {
    std::vector<std::uint32_t> offset, partner, pair;
    std::vector<std::uint32_t> rev_offset, rev_pos;  ///< reverse CSR: slot of each active pair
    std::vector<std::uint32_t> owner;                ///< the owner of each active pair (a flat loop's i)
    /// 3 per active pair: the tangential history while this filter lasts, in the order the
    /// force loop walks. The list proper's copy of these pairs is stale until the next
    /// filter or build writes it back (every other listed pair's history is zero: a pair
    /// with history stays active).
    std::vector<double> history;
    /// Expected work of a step before each owner (CSR-like, n + 1 entries): listed pairs,
    /// contact_work_weight per pair carrying history (touching), owner_work_weight per
    /// grain, border_work_weight per pair crossing into the next thread's range (for
    /// omp_get_max_threads() at the filter). Thread ranges (sim/thread_ranges.hpp) start
    /// from an even split of it; results do not depend on it, only the speed does.
    std::vector<std::uint32_t> work;
    GrainColumn xf, yf, zf;                          ///< positions at the last filter
    double skin = 0.0;                               ///< s_a of the last filter
    std::int64_t filters = 0;
  } active;

  /// The pairs across a sector's seam (empty in a full cell), with their springs.
  SeamPairs seam;

  /// Raw state for checkpoints.
  struct State {
    std::vector<std::uint32_t> offset, partner, rev_offset, rev_pair;
    std::vector<double> history;
    GrainColumn xb, yb, zb;
    double skin;
    std::int64_t builds;
    Active active;
    SeamPairs seam;
  };
  [[nodiscard]] State state() const;
  /// Every listed pair's tangential history as it is now: `history` with the active
  /// pairs' written over it.
  [[nodiscard]] std::vector<double> current_history() const;
  void restore(State s, const Particles& p);

private:
  /// 3 per listed pair, oriented for the owner. Stale for the active pairs while a filter
  /// lasts (theirs is Active::history): current_history() is the up-to-date copy.
  std::vector<double> history;
  /// The springs of the last list (the list proper's and the seam's), by grain id, onto the
  /// new one: new_history for the list proper (already in place), new_seam's history for its
  /// pairs.
  void carry_history(const Particles& p, const Domain& d, std::span<const std::int16_t> folds,
                     std::vector<double>& new_history, SeamPairs& new_seam) const;
  /// refilter's work, without first writing the active history back (build has replaced
  /// the list the active pairs pointed into).
  void filter(const Particles& p, const Domain& d, double dt, const PackedPosition* packed = nullptr);
  /// The active pairs' history into the list proper's, before the active list changes.
  void store_active_history();  // std::logic_error if the two lists disagree
  /// The active pairs' history over their entries of h (3 per listed pair).
  void write_active_history(std::vector<double>& h) const;
  /// The active pairs' history from the list proper's, after a filter.
  void load_active_history();
  void index_owners();
  void weigh_borders(int nparts);

  double skin_ = 0.0;
  bool valid_ = false;
  std::int64_t builds_ = 0;
  // History of the last list keyed by grain id: ids of owners, partners, xi (the seam
  // pairs' ids likewise).
  std::vector<std::int64_t> owner_id_, partner_id_;
  std::vector<std::int64_t> seam_owner_id_, seam_partner_id_;
  void record_ids(const Particles& p);
  // Scratch of refilter, kept so that a filter does not fault in fresh pages: which listed
  // pairs stay, and the reverse list's fill pointers.
  std::vector<std::uint8_t> keep_;
  std::vector<std::uint32_t> fill_;
};

}  // namespace sfs::sim
