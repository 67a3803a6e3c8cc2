#include "analysis/grid_field.hpp"

#include <cmath>

namespace sfs::analysis {

GridField smooth(const GridField& f, double sigma) {
  if (sigma <= 0.0) return f;
  const int reach = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<double> w(2 * reach + 1);
  for (int k = -reach; k <= reach; ++k) w[k + reach] = std::exp(-0.5 * k * k / (sigma * sigma));
  // Separable: along x, then along z, each normalised by the valid weights it used.
  const auto pass = [&](const GridField& in, GridField& out, bool along_x) {
    const long n = static_cast<long>(along_x ? f.nx : f.nz);
    for (std::size_t iz = 0; iz < f.nz; ++iz)
      for (std::size_t ix = 0; ix < f.nx; ++ix) {
        if (!f.ok(iz, ix)) continue;
        double s = 0, ws = 0;
        for (int k = -reach; k <= reach; ++k) {
          const long j = static_cast<long>(along_x ? ix : iz) + k;
          if (j < 0 || j >= n) continue;
          const std::size_t jz = along_x ? iz : static_cast<std::size_t>(j);
          const std::size_t jx = along_x ? static_cast<std::size_t>(j) : ix;
          if (!f.ok(jz, jx)) continue;
          s += w[k + reach] * in(jz, jx);
          ws += w[k + reach];
        }
        out(iz, ix) = s / ws;
      }
  };
  GridField tmp = f, out = f;
  pass(f, tmp, true);
  pass(tmp, out, false);
  return out;
}

namespace {
/// Derivative at index i of a line of n values with validity, spacing h.
bool line_derivative(const GridField& f, bool along_x, std::size_t iz, std::size_t ix, double h, double& d) {
  auto ok = [&](long a) {
    if (along_x) return a >= 0 && a < static_cast<long>(f.nx) && f.ok(iz, static_cast<std::size_t>(a));
    return a >= 0 && a < static_cast<long>(f.nz) && f.ok(static_cast<std::size_t>(a), ix);
  };
  auto at = [&](long a) {
    return along_x ? f(iz, static_cast<std::size_t>(a)) : f(static_cast<std::size_t>(a), ix);
  };
  const long i = along_x ? static_cast<long>(ix) : static_cast<long>(iz);
  if (ok(i - 1) && ok(i + 1)) {
    d = (at(i + 1) - at(i - 1)) / (2.0 * h);
  } else if (ok(i + 1) && ok(i + 2)) {  // second-order one-sided
    d = (-3.0 * at(i) + 4.0 * at(i + 1) - at(i + 2)) / (2.0 * h);
  } else if (ok(i - 1) && ok(i - 2)) {
    d = (3.0 * at(i) - 4.0 * at(i - 1) + at(i - 2)) / (2.0 * h);
  } else {
    return false;
  }
  return true;
}
}  // namespace

Gradient gradient(const GridField& f, double hu, double hz) {
  Gradient g{GridField(f.nz, f.nx), GridField(f.nz, f.nx)};
  for (std::size_t iz = 0; iz < f.nz; ++iz)
    for (std::size_t ix = 0; ix < f.nx; ++ix) {
      double du = 0, dz = 0;
      const bool okc = f.ok(iz, ix);
      const bool oku = okc && line_derivative(f, true, iz, ix, hu, du);
      const bool okz = okc && line_derivative(f, false, iz, ix, hz, dz);
      g.du(iz, ix) = du, g.dz(iz, ix) = dz;
      g.du.valid[iz * f.nx + ix] = oku && okz;
      g.dz.valid[iz * f.nx + ix] = oku && okz;
    }
  return g;
}

}  // namespace sfs::analysis
