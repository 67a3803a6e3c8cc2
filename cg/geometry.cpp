#include "cg/geometry.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <utility>
#include <cmath>
#include <numbers>

namespace sfs::cg {

namespace {

/// Area of the intersection of a disc (radius rho, centre at distance d from the origin)
/// with the disc of radius r about the origin.
double lens(double d, double rho, double r) {
  if (r <= 0.0 || rho <= 0.0) return 0.0;
  if (d + rho <= r) return std::numbers::pi * rho * rho;
  if (d >= r + rho) return 0.0;
  if (d + r <= rho) return std::numbers::pi * r * r;
  const double c1 = std::clamp((d * d + r * r - rho * rho) / (2.0 * d * r), -1.0, 1.0);
  const double c2 = std::clamp((d * d + rho * rho - r * r) / (2.0 * d * rho), -1.0, 1.0);
  const double k = (-d + r + rho) * (d + r - rho) * (d - r + rho) * (d + r + rho);
  return r * r * std::acos(c1) + rho * rho * std::acos(c2) - 0.5 * std::sqrt(std::max(0.0, k));
}

/// Volume of the ball of radius R about the origin above the plane z = b (a cap).
double cap_above(double b, double R) {
  if (b >= R) return 0.0;
  if (b <= -R) return 4.0 / 3.0 * std::numbers::pi * R * R * R;
  return std::numbers::pi * (2.0 / 3.0 * R * R * R - R * R * b + b * b * b / 3.0);
}

/// Volume of the ball of radius R about the origin with x > a and z > b, for a, b >= 0.
/// The y-integral of the ball over the quarter-disc region is 2 sqrt(R^2 - x^2 - z^2);
/// integrating it over x in [a, w(z)], w = sqrt(R^2 - z^2), and then over z in [b, c],
/// c = sqrt(R^2 - a^2), gives V = G(c) - G(b) with the primitive
///   G(z) = pi/2 (R^2 z - z^3/3) - a/2 (z s + c^2 A) - (R^2 z - z^3/3) S
///          + a ((c^2 A - z s)/6 - 2 R^2 A / 3) + 2 R^3 T / 3,
/// s = sqrt(c^2 - z^2), A = asin(z/c), S = asin(a/w), T = atan(a z / (R s))
/// (the S term integrated by parts; its remainder splits into three standard integrals).
/// The arcsines are written as atan2 of the same sides, which stays accurate where they
/// approach pi/2; at z = c all three angles are pi/2 (their limit for any a > 0, and the
/// a = 0 terms cancel there).
double quarter_ball(double a, double b, double R) {
  // Empty when the corner lies outside the ball; tested on the same rounded c as the square
  // root below, so a corner within an ulp of the surface gives 0, not sqrt(-tiny) = NaN.
  if (a >= R) return 0.0;
  const double c = std::sqrt((R - a) * (R + a));
  if (b >= c) return 0.0;
  const double half_pi = 0.5 * std::numbers::pi;
  const auto G = [&](double z, double s, double A, double S, double T) {
    const double P = R * R * z - z * z * z / 3.0;
    return half_pi * P - 0.5 * a * (z * s + c * c * A) - P * S + a * ((c * c * A - z * s) / 6.0 - 2.0 / 3.0 * R * R * A) +
           2.0 / 3.0 * R * R * R * T;
  };
  const double s = std::sqrt((c - b) * (c + b));
  return G(c, 0.0, half_pi, half_pi, half_pi) - G(b, s, std::atan2(b, s), std::atan2(a, s), std::atan2(a * b, R * s));
}

/// The edges i (1 <= i < n) of axis a that can lie in [lo, hi], as [first, last): the edges
/// of the bins lo and hi fall in, b0 to b1 + 1. The edges strictly inside are b0 + 1 to b1;
/// the two bounding ones are spares against a bin() rounded at an edge, and an edge further
/// out lies a whole bin beyond the segment's end, so it gives no cut.
std::pair<std::size_t, std::size_t> edges_near(const Axis& a, double lo, double hi) {
  if (a.n < 2 || !std::isfinite(lo) || !std::isfinite(hi) || lo > hi) return {1, std::max<std::size_t>(1, a.n)};
  const std::size_t b0 = a.bin(lo), b1 = a.bin(hi);
  return {std::max<std::size_t>(1, b0), std::min(a.n, b1 + 2)};
}

/// clip_branch's cut list, kept per thread so that a sample allocates nothing per contact.
std::vector<double>& clip_cuts_scratch() {
  thread_local std::vector<double> cuts;
  return cuts;
}

}  // namespace

// A negative bound is the complement of its mirror image.
double ball_quadrant(double a, double b, double R) {
  if (a < 0.0) return cap_above(b, R) - ball_quadrant(-a, b, R);
  if (b < 0.0) return cap_above(a, R) - quarter_ball(a, -b, R);
  return quarter_ball(a, b, R);
}

double sphere_volume_in_bin(GeometryType g, double u, double zc, double R, double u0, double u1,
                            double z0, double z1) {
  if (g == GeometryType::linear) {
    // Closed form: the bin is the difference of four quadrants {x > x_k, z > z_l}.
    return bin_from_quadrants(ball_quadrant(u0 - u, z0 - zc, R), ball_quadrant(u1 - u, z0 - zc, R),
                              ball_quadrant(u0 - u, z1 - zc, R), ball_quadrant(u1 - u, z1 - zc, R));
  }
  return annulus_from_radii(ball_within_radius(u, zc, R, u0, z0, z1), ball_within_radius(u, zc, R, u1, z0, z1));
}

double ball_within_radius(double u, double zc, double R, double e, double z0, double z1) {
  const double lo = std::max(z0, zc - R), hi = std::min(z1, zc + R);
  if (!(hi > lo) || e <= 0.0) return 0.0;
  // The largest section radius in the slab: at the centre's height, or at the nearer end.
  const double w = zc >= lo && zc <= hi ? 0.0 : std::min(std::fabs(lo - zc), std::fabs(hi - zc));
  const double rho_max = std::sqrt(std::max(0.0, (R - w) * (R + w)));
  if (e <= u - rho_max) return 0.0;  // no section of the slab reaches within e
  if (e >= u + rho_max) {
    // Every section of the slab lies within e: the ball's slice, as two caps.
    return cap_above(lo - zc, R) - cap_above(hi - zc, R);
  }
  // The section's part within e has no elementary primitive (elliptic integrals): it is
  // integrated, split at its kinks, the heights where the section radius equals |u - e|
  // or u + e.
  std::array<double, 6> cuts{lo, hi};
  std::size_t ncuts = 2;
  for (double qq : {std::fabs(u - e), u + e}) {
    if (qq >= R) continue;
    const double h = std::sqrt(R * R - qq * qq);
    for (double z : {zc - h, zc + h})
      if (z > lo && z < hi) cuts[ncuts++] = z;
  }
  for (std::size_t i = 1; i < ncuts; ++i)  // insertion sort of at most six
    for (std::size_t j = i; j > 0 && cuts[j] < cuts[j - 1]; --j) std::swap(cuts[j], cuts[j - 1]);
  double vol = 0.0;
  for (std::size_t c = 0; c + 1 < ncuts; ++c) {
    const double a = cuts[c], b = cuts[c + 1];
    if (!(b > a)) continue;
    // z = a + (b - a) s(t), s = 3t^2 - 2t^3: square-root behaviour at a kink or pole
    // becomes smooth in t, so Gauss-Legendre converges fast.
    for (int k = 0; k < 16; ++k) {
      const double t = GaussLegendre16::node[k];
      const double s = t * t * (3.0 - 2.0 * t);
      const double ds = 6.0 * t * (1.0 - t);
      const double z = a + (b - a) * s;
      const double rho = std::sqrt(std::max(0.0, R * R - (z - zc) * (z - zc)));
      vol += GaussLegendre16::weight[k] * ds * (b - a) * lens(u, rho, e);
    }
  }
  return vol;
}

void clip_branch(GeometryType g, const Axis& au, const Axis& az, const double a[3], const double b[3],
                 std::vector<BranchPiece>& out) {
  out.clear();
  const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  // Only the edges the branch can reach are tried. Every tried edge's parameter is written
  // and kept when it lies inside the branch, without a branch on it: most tried edges
  // give no cut, at no fixed pattern.
  const auto [z_first, z_last] = edges_near(az, std::min(a[2], b[2]), std::max(a[2], b[2]));
  std::pair<std::size_t, std::size_t> u_edges;
  double A = 0.0, B = 0.0, C = 0.0;  // cylindrical: r(s)^2 = A s^2 + 2 B s + C in the horizontal plane
  if (g == GeometryType::linear) {
    u_edges = edges_near(au, std::min(a[0], b[0]), std::max(a[0], b[0]));
  } else {
    A = d[0] * d[0] + d[1] * d[1];
    B = b[0] * d[0] + b[1] * d[1];
    C = b[0] * b[0] + b[1] * b[1];
    // r over the branch: from its closest approach to the axis to the farther end.
    const double s_near = A > 0.0 ? std::clamp(-B / A, 0.0, 1.0) : 0.0;
    const double r_near = std::sqrt(std::max(0.0, (A * s_near + 2.0 * B) * s_near + C));
    u_edges = edges_near(au, r_near, std::max(std::hypot(a[0], a[1]), std::hypot(b[0], b[1])));
  }
  const auto [u_first, u_last] = u_edges;
  std::vector<double>& cuts = clip_cuts_scratch();
  const std::size_t room = 2 + (z_last - z_first) + 2 * (u_last - u_first);  // two roots per circle
  if (cuts.size() < room) cuts.resize(room);
  double* cut = cuts.data();
  std::size_t n = 0;
  const auto keep = [&](double s) { cut[n] = s, n += (s > 0.0) & (s < 1.0); };
  cut[n++] = 0.0, cut[n++] = 1.0;
  // z edges: z(s) = b_z + s d_z.
  if (d[2] != 0.0)
    for (std::size_t i = z_first; i < z_last; ++i) keep((az.edge(i) - b[2]) / d[2]);
  if (g == GeometryType::linear) {
    if (d[0] != 0.0)
      for (std::size_t i = u_first; i < u_last; ++i) keep((au.edge(i) - b[0]) / d[0]);
  } else if (A > 0.0) {
    for (std::size_t i = u_first; i < u_last; ++i) {
      const double e = au.edge(i);
      const double disc = B * B - A * (C - e * e);
      if (disc <= 0.0) continue;
      const double sq = std::sqrt(disc);
      keep((-B - sq) / A), keep((-B + sq) / A);
    }
  }
  std::sort(cut, cut + n);
  for (std::size_t c = 0; c + 1 < n; ++c) {
    const double len = cut[c + 1] - cut[c];
    if (!(len > 0.0)) continue;
    const double s = 0.5 * (cut[c] + cut[c + 1]);
    const double p[3] = {b[0] + s * d[0], b[1] + s * d[1], b[2] + s * d[2]};
    const double u = g == GeometryType::linear ? p[0] : std::hypot(p[0], p[1]);
    const BranchPiece piece{au.bin(u), az.bin(p[2]), len};
    if (!out.empty() && out.back().iu == piece.iu && out.back().iz == piece.iz)
      out.back().fraction += len;
    else
      out.push_back(piece);
  }
}

}  // namespace sfs::cg
