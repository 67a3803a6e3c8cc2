#include "cg/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sfs::cg {

namespace {

/// Area of the disc of radius rho centred at u = 0 to the left of the line u = t, up to
/// a constant that cancels in differences.
double strip_primitive(double t, double rho) {
  const double u = std::clamp(t, -rho, rho);
  return u * std::sqrt(std::max(0.0, rho * rho - u * u)) + rho * rho * std::asin(rho > 0 ? u / rho : 0.0);
}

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

double section_area(GeometryType g, double u, double rho, double u0, double u1) {
  if (g == GeometryType::linear) return strip_primitive(u1 - u, rho) - strip_primitive(u0 - u, rho);
  return lens(u, rho, u1) - lens(u, rho, std::max(u0, 0.0));
}

}  // namespace

double sphere_volume_in_bin(GeometryType g, double u, double zc, double R, double u0, double u1,
                            double z0, double z1) {
  const double lo = std::max(z0, zc - R), hi = std::min(z1, zc + R);
  if (!(hi > lo)) return 0.0;
  // Kinks of the section area: heights where the section radius meets an edge distance.
  std::vector<double> cuts = {lo, hi};
  std::vector<double> q;
  if (g == GeometryType::linear) {
    q = {std::fabs(u0 - u), std::fabs(u1 - u)};
  } else {
    for (double e : {u0, u1})
      if (e > 0) q.push_back(std::fabs(u - e)), q.push_back(u + e);
  }
  for (double qq : q) {
    if (qq >= R) continue;
    const double h = std::sqrt(R * R - qq * qq);
    for (double z : {zc - h, zc + h})
      if (z > lo && z < hi) cuts.push_back(z);
  }
  std::sort(cuts.begin(), cuts.end());
  double vol = 0.0;
  for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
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
      vol += GaussLegendre16::weight[k] * ds * (b - a) * section_area(g, u, rho, u0, u1);
    }
  }
  return vol;
}

void clip_branch(GeometryType g, const Axis& au, const Axis& az, const double a[3], const double b[3],
                 std::vector<BranchPiece>& out) {
  out.clear();
  const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  std::vector<double> cuts = {0.0, 1.0};
  // z edges: z(s) = b_z + s d_z.
  if (d[2] != 0.0)
    for (std::size_t i = 1; i < az.n; ++i) {
      const double s = (az.edge(i) - b[2]) / d[2];
      if (s > 0.0 && s < 1.0) cuts.push_back(s);
    }
  if (g == GeometryType::linear) {
    if (d[0] != 0.0)
      for (std::size_t i = 1; i < au.n; ++i) {
        const double s = (au.edge(i) - b[0]) / d[0];
        if (s > 0.0 && s < 1.0) cuts.push_back(s);
      }
  } else {
    // r(s)^2 = A s^2 + 2 B s + C in the horizontal plane.
    const double A = d[0] * d[0] + d[1] * d[1];
    const double B = b[0] * d[0] + b[1] * d[1];
    const double C = b[0] * b[0] + b[1] * b[1];
    if (A > 0.0)
      for (std::size_t i = 1; i < au.n; ++i) {
        const double e = au.edge(i);
        const double disc = B * B - A * (C - e * e);
        if (disc <= 0.0) continue;
        const double sq = std::sqrt(disc);
        for (double s : {(-B - sq) / A, (-B + sq) / A})
          if (s > 0.0 && s < 1.0) cuts.push_back(s);
      }
  }
  std::sort(cuts.begin(), cuts.end());
  for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
    const double len = cuts[c + 1] - cuts[c];
    if (!(len > 0.0)) continue;
    const double s = 0.5 * (cuts[c] + cuts[c + 1]);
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
