#pragma once
// Least-squares fits of a ratio against theta (design document, "Analysis: fits"): r = a +
// b theta + c theta^2 (or the even form b = 0), with R^2, n and the fit's own standard
// errors (cov = s^2 (X^T W X)^-1, s^2 the weighted residual variance: cells treated as
// independent; the analysis replaces them by resampling over time blocks).
// With per-cell errors sigma_i (from the time blocks) each cell is weighted by
// 1/(sigma_i^2 + s_int^2), s_int the intrinsic scatter of the cells about the curve, set so
// that the weighted residuals have chi^2 = n - p: noisy cells (near the free surface, where
// sigma_33 is small) weigh less, but a few nearly frozen cells, whose stress hardly changes
// from block to block, cannot outweigh the rest.
#include <vector>

namespace sfs::analysis {

struct PolyFit {
  double a = 0, b = 0, c = 0;
  double sa = 0, sb = 0, sc = 0;  ///< the fit's own standard errors (cells independent)
  double r2 = 0;                  ///< weighted coefficient of determination
  double scatter = 0;             ///< intrinsic scatter s_int (weighted fits; 0 otherwise)
  int n = 0;
  bool even = false;
  bool ok = false;  ///< false when there are too few points
  [[nodiscard]] double at(double x) const { return a + b * x + c * x * x; }
};

/// Fits y(x); sigma empty: unweighted.
[[nodiscard]] PolyFit fit_quadratic(const std::vector<double>& x, const std::vector<double>& y, bool even,
                                    const std::vector<double>& sigma = {});

/// mu = a + g (z - z_ref) + c theta^2 (+ b theta when not even), z_ref the given height or,
/// when NaN, the cells' mean height, weighted as fit_quadratic weights (the same
/// intrinsic-scatter rule): the quadratic with a drift of mu_eff with height at fixed theta
/// beside it. |theta| falls with height where the zone widens upward, so the quadratic alone
/// takes such a drift for curvature; with it, a and c are those of height z_ref. Not ok when
/// the cells span no height (nothing to fit a drift over) or are too few.
struct HeightTermFit {
  PolyFit quadratic;  ///< a, b, c and their errors (r2 with the height term)
  double g = 0, sg = 0;  ///< the drift d mu / dz at fixed theta [1/d] and its fit error
  double z_ref = 0;
};
[[nodiscard]] HeightTermFit fit_quadratic_with_height(const std::vector<double>& x, const std::vector<double>& z,
                                                      const std::vector<double>& y, bool even,
                                                      const std::vector<double>& sigma = {},
                                                      double z_ref = __builtin_nan(""));

/// Width exponent from the curvature of mu(theta) = a + b theta + c theta^2: kappa =
/// -mu''(0)/mu(0) = -2c/a, alpha = 1/(1 + kappa), and the paper's literal 1/(1 + |2c|)
/// (its d^2 mu/d theta^2 not divided by mu(0)), with first-order errors from the fit.
struct WidthExponent {
  double kappa = 0, kappa_err = 0;
  double alpha = 0, alpha_err = 0;
  double alpha_literal = 0, alpha_literal_err = 0;
};
[[nodiscard]] WidthExponent width_exponent(const PolyFit& mu_fit);

/// Weighted straight line y = a + b x (w empty: unweighted); the fit's own errors are
/// scaled by the reduced chi^2 when it exceeds 1.
struct LineFit {
  double a = 0, b = 0, sa = 0, sb = 0;
  int n = 0;
  bool ok = false;
};
[[nodiscard]] LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y,
                               const std::vector<double>& w = {});

/// Weighted polynomial of the given degree (coefficients c0, c1, ...; fewer when there are
/// too few points: at most n - 2).
[[nodiscard]] std::vector<double> fit_polynomial(const std::vector<double>& x, const std::vector<double>& y,
                                                 const std::vector<double>& w, int degree);

/// The polynomial of degree 0..max_degree that the data's errors select: the smallest
/// Bayesian information criterion chi^2 + (degree + 1) ln n (Schwarz 1978), so exact data
/// gets the highest degree and noisy data the smoothest curve its errors allow.
struct SelectedPolynomial {
  std::vector<double> c;  ///< coefficients c0, c1, ... in the scaled variable t = (x - centre) / scale
  double centre = 0.0, scale = 1.0;
  int degree = -1;
  double chi2 = 0;
  [[nodiscard]] double value(double x) const;
  [[nodiscard]] double derivative(double x) const;
};
[[nodiscard]] SelectedPolynomial fit_polynomial_bic(const std::vector<double>& x, const std::vector<double>& y,
                                                    const std::vector<double>& sigma, int max_degree);

}  // namespace sfs::analysis
