#pragma once
// Exact pieces of the Heaviside coarse-graining: how much of a sphere lies in a bin, and
// how a straight branch divides among the bins it crosses. Bins are prisms over the
// averaged direction: [x0,x1] x [z0,z1] x all y (linear cell), or annuli
// [r0,r1] x [z0,z1] x all phi about the z axis (cylindrical cell).
#include <vector>

#include "cg/kernel.hpp"

namespace sfs::cg {

/// Volume of the sphere (centre u = x or r = distance from the axis, height zc, radius R)
/// inside one bin. Linear cell: in closed form, as the sum of four quadrants
/// {x > x_k, z > z_l} of the ball with signs (round-off only, ~1e-15 R^3). Cylindrical
/// cell: the part within the outer radius less the part within the inner one
/// (ball_within_radius; against the same quadrature on a z range split 64 times, 90 % of
/// random bins agree to 3e-11 R^3 and the worst to 8e-8 R^3).
[[nodiscard]] double sphere_volume_in_bin(GeometryType g, double u, double zc, double R, double u0,
                                          double u1, double z0, double z1);

/// Volume of the ball (centre at distance u >= 0 from the z axis, height zc, radius R)
/// within distance e of the axis and between heights z0 and z1: 0 or the ball's slice in
/// closed form where the edge misses or encloses every section of the slab; otherwise the z-integral of the exact area
/// of the horizontal section within e, split at the area's kinks and integrated with a
/// smoothing substitution + 16-point Gauss-Legendre. An annulus's volumes are differences
/// of two of these, one per edge, so neighbouring annuli share their edge's.
[[nodiscard]] double ball_within_radius(double u, double zc, double R, double e, double z0, double z1);

/// A cylindrical bin's share of the ball from ball_within_radius at its inner and outer
/// edges. One expression for sphere_volume_in_bin and for the sampler, which shares edges
/// between neighbouring annuli: the same bits by construction. A row's annuli then sum to
/// its slice of the ball exactly, but a bin whose true share is below the quadrature's
/// error (at most ~1e-7 R^3) can come out slightly negative.
[[nodiscard]] inline double annulus_from_radii(double within_inner, double within_outer) {
  return within_outer - within_inner;
}

/// Volume of the ball of radius R about the origin with x > a and z > b (all y); the
/// linear cell's bin volumes are signed sums of four of these, one per bin corner.
[[nodiscard]] double ball_quadrant(double a, double b, double R);

/// A linear-cell bin's share of the ball from the quadrants at its corners (x0, z0),
/// (x1, z0), (x0, z1), (x1, z1). One expression for sphere_volume_in_bin and for the
/// sampler, which shares corners between neighbouring bins: the same bits by construction.
[[nodiscard]] inline double bin_from_quadrants(double q00, double q10, double q01, double q11) {
  return q00 - q10 - q01 + q11;
}

/// A piece of a branch inside one bin: bin indices and the fraction of the branch's length.
struct BranchPiece {
  std::size_t iu, iz;
  double fraction;
};

/// Splits the straight segment from b to a (3-D points) among the bins it crosses;
/// pieces beyond the grid are given to the outermost bins. Fractions sum to one.
void clip_branch(GeometryType g, const Axis& au, const Axis& az, const double a[3], const double b[3],
                 std::vector<BranchPiece>& out);

}  // namespace sfs::cg
