#include "analysis/sfs_basis.hpp"

#include <cmath>
#include <numbers>

namespace sfs::analysis {

namespace {
using M3 = std::array<std::array<double, 3>, 3>;
M3 full(const std::array<double, 6>& s) {  // order xx, yy, zz, xy, xz, yz
  return {{{s[0], s[3], s[4]}, {s[3], s[1], s[5]}, {s[4], s[5], s[2]}}};
}
std::array<double, 6> packed(const M3& m) { return {m[0][0], m[1][1], m[2][2], m[0][1], m[0][2], m[1][2]}; }
M3 rotate(const M3& R, const M3& S, bool inverse) {
  // inverse = false: R S R^T; true: R^T S R.
  M3 out{};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      double v = 0;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          v += (inverse ? R[i][a] * R[j][b] : R[a][i] * R[b][j]) * S[i][j];
      out[a][b] = v;
    }
  return out;
}
M3 rows(const SfsBasis& b) { return {b.t, b.f, b.n}; }
}  // namespace

SfsBasis sfs_basis(double gu, double gz, double scale) {
  SfsBasis b;
  const double g = std::hypot(gu, gz);
  b.gamma_dot = scale * g;
  b.theta = std::atan2(-gz, gu);
  b.f = {0.0, 1.0, 0.0};
  if (g == 0.0) {
    b.n = {-1.0, 0.0, 0.0};
  } else {
    b.n = {-gu / g, 0.0, -gz / g};
  }
  // t perpendicular to n in the u-z plane, pointing up (t_z >= 0; t_u >= 0 when level).
  std::array<double, 3> t = {-b.n[2], 0.0, b.n[0]};
  if (t[2] < 0.0 || (t[2] == 0.0 && t[0] < 0.0)) t = {-t[0], 0.0, -t[2]};
  b.t = t;
  return b;
}

std::array<double, 6> to_sfs(const SfsBasis& b, const std::array<double, 6>& sigma) {
  const auto m = packed(rotate(rows(b), full(sigma), false));
  // packed order 11, 22, 33, 12, 13, 23
  return m;
}

std::array<double, 6> from_sfs(const SfsBasis& b, const std::array<double, 6>& s) {
  return packed(rotate(rows(b), full(s), true));
}

double colinearity_angle(const std::array<double, 6>& s) {
  // Principal direction of the 2-3 block [[s22, s23], [s23, s33]] measured from f:
  // psi = atan2(2 s23, s22 - s33) / 2; for the strain rate (compression positive sign
  // convention of the stress: -E) it is 45 degrees.
  const double psi = 0.5 * std::atan2(2.0 * s[5], s[1] - s[2]);
  return psi - 0.25 * std::numbers::pi;
}

}  // namespace sfs::analysis
