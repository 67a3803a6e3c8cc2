#pragma once
// The flow profile at one height, v(u) = A erf((u - c)/W) + B, fitted by Levenberg-
// Marquardt for (c, W) with A, B fixed by the driving: linear cell A = V/2, B = 0; the
// cylindrical cell's omega/Omega = 1/2 - 1/2 erf((r - c)/W) (disc turning) is A = -1/2,
// B = 1/2. Standard errors from the residual variance and the Jacobian.
#include <vector>

namespace sfs::analysis {

struct ErfFit {
  double centre = 0, centre_err = 0;
  double width = 0, width_err = 0;
  double rms = 0;
  int n = 0;
  bool ok = false;
};

[[nodiscard]] ErfFit fit_erf(const std::vector<double>& u, const std::vector<double>& v, double A, double B,
                             double centre0, double width0);

/// log W = log W0 + alpha log z by least squares (each point weighted by its error).
struct PowerLaw {
  double exponent = 0, exponent_err = 0, prefactor = 0;
  double z_min = 0, z_max = 0;
  int n = 0;
  bool ok = false;
};
[[nodiscard]] PowerLaw fit_power_law(const std::vector<double>& z, const std::vector<double>& w,
                                     const std::vector<double>& w_err);

}  // namespace sfs::analysis
