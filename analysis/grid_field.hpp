#pragma once
// Scalar fields on the cross-section grid with a validity mask, and the numerics the SFS
// analysis needs on them: smoothing and gradients that never spread an invalid cell.
#include <cstddef>
#include <vector>

namespace sfs::analysis {

/// nz x nx doubles, z-major like fields.h5, with a per-cell validity flag.
struct GridField {
  std::size_t nz = 0, nx = 0;
  std::vector<double> v;
  std::vector<char> valid;

  GridField() = default;
  GridField(std::size_t nz_, std::size_t nx_, double fill = 0.0)
      : nz(nz_), nx(nx_), v(nz_ * nx_, fill), valid(nz_ * nx_, 1) {}
  [[nodiscard]] double& operator()(std::size_t iz, std::size_t ix) { return v[iz * nx + ix]; }
  [[nodiscard]] double operator()(std::size_t iz, std::size_t ix) const { return v[iz * nx + ix]; }
  [[nodiscard]] bool ok(std::size_t iz, std::size_t ix) const { return valid[iz * nx + ix] != 0; }
};

/// Gaussian smoothing of width sigma (in cells; 0 = none) over valid cells only, each
/// output normalised by the weights it used, so masked cells never leak in. Invalid cells
/// stay invalid.
[[nodiscard]] GridField smooth(const GridField& f, double sigma_cells);

struct Gradient {
  GridField du;  ///< derivative along the cross-section axis (x or r)
  GridField dz;  ///< derivative along z
};

/// Second-order central differences (one-sided at the edge of the valid region). A cell
/// whose neighbours along an axis are both invalid has an invalid derivative.
[[nodiscard]] Gradient gradient(const GridField& f, double spacing_u, double spacing_z);

}  // namespace sfs::analysis
