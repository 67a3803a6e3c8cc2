#pragma once
// Least-squares fits of a ratio against theta (DESIGN.md "Analysis"): r = a + b theta + c
// theta^2 (or the even form b = 0), with standard errors from the residual variance
// (cov = s^2 (X^T X)^-1, s^2 = RSS / (n - p)), R^2 and n.
#include <vector>

namespace sfs::analysis {

struct PolyFit {
  double a = 0, b = 0, c = 0;
  double sa = 0, sb = 0, sc = 0;  ///< standard errors
  double r2 = 0;
  int n = 0;
  bool even = false;
  bool ok = false;  ///< false when there are too few points
};

[[nodiscard]] PolyFit fit_quadratic(const std::vector<double>& x, const std::vector<double>& y, bool even);

/// Width exponent from the curvature of mu(theta) = a + c theta^2: kappa = -2c/a,
/// alpha = 1/(1 + kappa), and the paper's literal 1/(1 + 2c), with propagated errors.
struct WidthExponent {
  double kappa = 0, kappa_err = 0;
  double alpha = 0, alpha_err = 0;
  double alpha_literal = 0, alpha_literal_err = 0;
};
[[nodiscard]] WidthExponent width_exponent(const PolyFit& mu_fit);

}  // namespace sfs::analysis
