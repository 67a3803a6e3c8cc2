#pragma once
// Time-averaged cross-section fields from configurations (docs/design.md §7):
// the engine's sampler and `lammps import` feed it the same inputs, grains and contact
// branches, so both give the same fields.h5.
//
// Conventions: stress is compression positive, sigma = (1/V) sum f_ij (x) r_ij with f_ij
// the force on i and r_ij = x_i - x_j (symmetrised); a contact with a wall grain is
// spread from the contact point to the free grain's centre only. Kinetic stress is the
// momentum flux minus the mean flow, removed exactly from accumulated sums; in the
// cylindrical cell the mean flow of a bin is (U_r, omega r, U_z) with omega the bin's
// angular velocity, so a rigid rotation has no kinetic stress. Cylindrical cell: every
// contribution is turned into the local (r, phi, z) basis: a grain's at its centre, a
// contact's at its contact point (where the force acts; one rotation per contact keeps
// its invariants, and a branch is short against the radius everywhere but on the axis).
//
// Time blocks (fields.h5 schema 2): the window's samples fall into K consecutive blocks of
// nearly equal count (sample i of N in block floor(i K / N)); each block keeps its own
// sums, and the whole window's fields are computed from the blocks' sums added in block
// order. The analysis resamples the blocks for its error bars.
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/fields.hpp"
#include "core/preset.hpp"
#include "cg/geometry.hpp"
#include "cg/kernel.hpp"
#include "cg/row_balance.hpp"

namespace sfs::cg {

struct GrainPoint {
  double x, y, z;
  double vx, vy, vz;
  double m, r;
};

/// A contact's stress contribution f (x) (a - b), spread along the segment from b to a;
/// c is the contact point (used for the cylindrical basis).
struct ContactSegment {
  double a[3], b[3], c[3];
  double f[3];
};

/// How the window's samples are split into time blocks.
struct BlockPlan {
  std::int64_t samples = 0;  ///< samples the window will hold (0: unknown, all in one block)
  std::int64_t blocks = 1;   ///< K (at most one block per sample: a shorter window has fewer)
  /// Block of the i-th sample (0-based): floor(i K / N), clamped to the last block.
  [[nodiscard]] std::size_t block_of(std::int64_t i) const;
};

class CoarseGrainer {
public:
  CoarseGrainer(GeometryType g, Axis u, Axis z, double extent_y, KernelType k, double width,
                BlockPlan plan = {});

  /// The grid of a preset: bins of sampling.bin, symmetric about the split (linear) or
  /// from the axis (cylindrical), from z = 0 up to top.
  static CoarseGrainer for_preset(const Preset& p, double top, BlockPlan plan = {});

  /// Adds one time sample taken at driven time t (recorded as the blocks' time spans), in
  /// parallel by rows of bins with the same bits for any thread count.
  void add_sample(std::span<const GrainPoint> grains, std::span<const ContactSegment> contacts,
                  double t = 0.0);
  [[nodiscard]] std::int64_t samples() const { return samples_; }

  /// The averaged fields (grid, arrays, and each time block's arrays with its samples and
  /// time span); the caller adds preset, window and provenance.
  [[nodiscard]] Fields fields() const;

  /// Accumulators as text (hex doubles), for checkpoints; restore rejects a mismatch.
  [[nodiscard]] std::string save_state() const;
  void restore_state(const std::string& s);

  [[nodiscard]] double bin_volume(std::size_t iu, std::size_t iz) const;
  [[nodiscard]] const Axis& axis_u() const { return u_; }
  [[nodiscard]] const Axis& axis_z() const { return z_; }

private:
  struct Local {
    double u;      ///< x or r
    double e1[3];  ///< first basis vector (x or r-hat)
    double e2[3];  ///< second (y or phi-hat)
  };
  [[nodiscard]] Local local_at(double x, double y) const;

  /// One time block's sums, nbins x k each (bin index iz * nu + iu).
  struct Sums {
    std::vector<double> w, m, mv, mvv, mr, mrr, mvr, vol, contact, ncontact;
    std::int64_t samples = 0;
    double t_first = 0.0, t_last = 0.0;  ///< times of its first and last sample
    explicit Sums(std::size_t nbins);
    [[nodiscard]] std::vector<std::vector<double>*> arrays();
    [[nodiscard]] std::vector<const std::vector<double>*> arrays() const;
    void add(const Sums& o);
  };
  /// The averaged arrays of one set of sums.
  void fill(const Sums& s, std::map<std::string, CellArray, std::less<>>& out) const;

  GeometryType g_;
  Axis u_, z_;
  double extent_y_;
  Kernel1D kernel_;
  BlockPlan plan_;
  std::int64_t samples_ = 0;
  std::size_t nbins_;
  std::vector<Sums> blocks_;
  RowBalance balance_;  ///< add_sample's row ranges (not checkpointed: it changes no sum)
  /// add_sample's scratch: the first and last row each grain, then each contact, reaches.
  std::vector<std::pair<std::size_t, std::size_t>> item_rows_;
};

}  // namespace sfs::cg
