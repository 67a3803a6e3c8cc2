#pragma once
// The angular periodic boundary of a cylindrical sector (MercuryDPM's AngledPeriodicBoundary;
// docs/design.md §17): the cell is the sector 0 <= phi < angle about the z axis, and a grain
// that leaves through one face re-enters through the other with its position, velocity and
// angular velocity rotated by the sector angle. This is the one home of that rule: the
// neighbour list, the seam pairs' forces, the sampler and the LAMMPS bridge call it.
//
// Frames. Every grain's state is stored in the sector's frame. A pair across the seam is a
// seam pair (i, j, s): its partner is seen through the image R(s angle) x_j, s = +-1, and the
// pair is evaluated exactly as an interior pair of i and that image, so its spring lives in
// i's frame (oriented for i, as every spring is). Grains are folded back into the sector only
// when the neighbour list is rebuilt (as LAMMPS re-wraps periodic boxes); a fold by m sector
// angles rotates the grain's state by m angle, and the springs it owns with it
// (NeighborList::build carries them).
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "core/exact_fp_guard.hpp"

namespace sfs::sim {

class Sector {
public:
  /// The full cell (360 degrees): no seam.
  Sector() = default;
  /// A sector of `degrees`, which must divide 360 (std::invalid_argument otherwise).
  explicit Sector(double degrees);

  /// Copies of the sector in the full cell (360 / degrees); 1 for the full cell.
  [[nodiscard]] int copies() const { return copies_; }
  [[nodiscard]] bool has_seam() const { return copies_ > 1; }
  [[nodiscard]] double angle() const { return 2.0 * std::numbers::pi / copies_; }
  [[nodiscard]] double degrees() const { return 360.0 / copies_; }

  /// A rotation about the z axis by m sector angles (any integer m). m = 0 mod copies() is the
  /// identity, applied as such (no arithmetic), so that grains off the seam keep their bits.
  struct Rotation {
    double c = 1.0, s = 0.0;
    bool identity = true;
    void apply(double& x, double& y) const {
      if (identity) return;
      const double rx = c * x - s * y, ry = s * x + c * y;
      x = rx, y = ry;
    }
    void apply(double v[3]) const { apply(v[0], v[1]); }
  };
  [[nodiscard]] Rotation rotation(int m) const;

  /// The number of sector angles by which (x, y) must be rotated to lie inside the sector
  /// (0 when it does). Inside: phi in [0, angle), by the faces' signed distances.
  [[nodiscard]] int fold_steps(double x, double y) const;

  /// Signed distance from the plane of face 0 (phi = 0): positive inside.
  [[nodiscard]] static double above_face_0(double /*x*/, double y) { return y; }
  /// Signed distance from the plane of the far face (phi = angle): positive inside.
  [[nodiscard]] double below_far_face(double x, double y) const { return x * far_s_ - y * far_c_; }
  /// Whether (x, y) lies within `reach` of face 0 (the half-plane phi = 0, r > 0) and of the
  /// far face: the grains whose images another face's grains may touch.
  [[nodiscard]] bool near_face_0(double x, double y, double reach) const { return x > 0.0 && y < reach; }
  [[nodiscard]] bool near_far_face(double x, double y, double reach) const {
    return x * far_c_ + y * far_s_ > 0.0 && below_far_face(x, y) < reach;
  }

  /// The smallest distance from the axis at which grains may interact in a sector of
  /// `degrees` with pairs listed within `cutoff`: beyond it a grain's two images lie more
  /// than two cutoffs apart (2 r sin(angle/2) >= 2 cutoff), so no grain meets its own image and
  /// a pair is either interior or across the seam through one image, never both.
  [[nodiscard]] static double smallest_interaction_radius(double degrees, double cutoff);

private:
  int copies_ = 1;
  double far_c_ = 1.0, far_s_ = 0.0;  ///< cos and sin of angle
  std::vector<double> cos_{1.0}, sin_{0.0};  ///< of m angle, m = 0 .. copies - 1
};

}  // namespace sfs::sim
