#include "analysis/fits.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace sfs::analysis {

namespace {
/// Weighted least squares of Y on the columns of X: coefficients and their covariance
/// (residual variance s^2 from the weighted residuals), and the weighted RSS and TSS.
struct Solved {
  Eigen::VectorXd beta;
  Eigen::MatrixXd cov;
  double rss = 0, tss = 0;
};
Solved solve(const Eigen::MatrixXd& X, const Eigen::VectorXd& Y, const Eigen::VectorXd& W) {
  const Eigen::VectorXd sw = W.array().sqrt();
  const Eigen::MatrixXd Xw = sw.asDiagonal() * X;
  const Eigen::VectorXd Yw = sw.asDiagonal() * Y;
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Xw);
  Solved s;
  s.beta = qr.solve(Yw);
  const Eigen::VectorXd res = Yw - Xw * s.beta;
  s.rss = res.squaredNorm();
  const double wsum = W.sum();
  const double mean = wsum > 0 ? (W.array() * Y.array()).sum() / wsum : 0.0;
  s.tss = (W.array() * (Y.array() - mean).square()).sum();
  const auto n = static_cast<double>(X.rows()), p = static_cast<double>(X.cols());
  // Weights are relative (1/sigma^2 up to a common factor): s^2 rescales them.
  const double s2 = s.rss / (n - p);
  s.cov = s2 * (Xw.transpose() * Xw).inverse();
  return s;
}
Eigen::VectorXd weights_or_ones(const std::vector<double>& w, std::size_t n) {
  Eigen::VectorXd W = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(n));
  if (w.size() == n)
    for (std::size_t i = 0; i < n; ++i) W(static_cast<Eigen::Index>(i)) = w[i];
  return W;
}
}  // namespace

namespace {
/// Y on the columns of X, weighted by 1/(sigma_i^2 + s_int^2) with the intrinsic scatter s_int
/// set so that the weighted residuals have chi^2 = n - p (fits.hpp); sigma empty: unweighted.
Solved fit_with_scatter(const Eigen::MatrixXd& X, const Eigen::VectorXd& Y, const std::vector<double>& sigma, double& scatter) {
  const auto n = static_cast<int>(X.rows()), p = static_cast<int>(X.cols());
  scatter = 0.0;
  Eigen::VectorXd W = Eigen::VectorXd::Ones(n);
  if (sigma.size() == static_cast<std::size_t>(n)) {
    // chi^2(s) = sum r_i^2 / (sigma_i^2 + s^2) falls with s; find chi^2 = n - p by bisection
    // (s = 0 when the errors alone already explain the residuals).
    Eigen::VectorXd s2(n);
    for (int i = 0; i < n; ++i) s2(i) = sigma[static_cast<std::size_t>(i)] * sigma[static_cast<std::size_t>(i)];
    const auto chi2_at = [&](double s, Eigen::VectorXd& w) {
      w = (s2.array() + s * s).inverse().matrix();
      const Solved q = solve(X, Y, w);
      return (w.array() * (Y - X * q.beta).array().square()).sum();
    };
    const double dof = n - p;
    const Solved plain = solve(X, Y, Eigen::VectorXd::Ones(n));
    const double spread = std::sqrt(plain.rss / dof);  // the scatter with no errors at all
    Eigen::VectorXd w;
    if (s2.maxCoeff() > 0.0 && chi2_at(0.0, w) > dof && spread > 0.0) {
      double lo = 0.0, hi = 2.0 * spread;
      for (int it = 0; it < 50; ++it) {
        const double mid = 0.5 * (lo + hi);
        (chi2_at(mid, w) > dof ? lo : hi) = mid;
      }
      scatter = hi;
      chi2_at(hi, W);
    } else if (s2.maxCoeff() > 0.0 && s2.minCoeff() > 0.0) {
      chi2_at(0.0, W);
    }
  }
  return solve(X, Y, W);
}

/// The design matrix of a + (b theta) + c theta^2, with `extra` columns after it.
Eigen::MatrixXd quadratic_design(const std::vector<double>& x, bool even, int extra) {
  const int n = static_cast<int>(x.size()), p = even ? 2 : 3;
  Eigen::MatrixXd X(n, p + extra);
  for (int i = 0; i < n; ++i) {
    const double t = x[static_cast<std::size_t>(i)];
    X(i, 0) = 1.0;
    if (even) {
      X(i, 1) = t * t;
    } else {
      X(i, 1) = t, X(i, 2) = t * t;
    }
  }
  return X;
}

/// The quadratic's coefficients and errors from the first columns of a solved fit.
void read_quadratic(const Solved& s, PolyFit& f) {
  f.a = s.beta(0), f.sa = std::sqrt(s.cov(0, 0));
  if (f.even) {
    f.c = s.beta(1), f.sc = std::sqrt(s.cov(1, 1));
  } else {
    f.b = s.beta(1), f.sb = std::sqrt(s.cov(1, 1));
    f.c = s.beta(2), f.sc = std::sqrt(s.cov(2, 2));
  }
  f.r2 = s.tss > 0 ? 1.0 - s.rss / s.tss : 0.0;
  f.ok = std::isfinite(f.a) && std::isfinite(f.c);
}
}  // namespace

PolyFit fit_quadratic(const std::vector<double>& x, const std::vector<double>& y, bool even,
                      const std::vector<double>& sigma) {
  PolyFit f;
  f.even = even;
  f.n = static_cast<int>(x.size());
  if (f.n <= (even ? 2 : 3)) return f;
  const Eigen::MatrixXd X = quadratic_design(x, even, 0);
  const Eigen::VectorXd Y = Eigen::Map<const Eigen::VectorXd>(y.data(), f.n);
  read_quadratic(fit_with_scatter(X, Y, sigma, f.scatter), f);
  return f;
}

HeightTermFit fit_quadratic_with_height(const std::vector<double>& x, const std::vector<double>& z, const std::vector<double>& y,
                                        bool even, const std::vector<double>& sigma, double z_ref) {
  HeightTermFit h;
  PolyFit& f = h.quadratic;
  f.even = even;
  f.n = static_cast<int>(x.size());
  const int p = even ? 2 : 3;
  if (f.n <= p + 1 || z.size() != x.size() || y.size() != x.size()) return h;
  const auto [lo, hi] = std::minmax_element(z.begin(), z.end());
  if (!(*hi - *lo > 1e-9 * (1.0 + std::fabs(*hi)))) return h;  // one height: no drift to fit
  if (std::isfinite(z_ref)) {
    h.z_ref = z_ref;
  } else {
    for (double v : z) h.z_ref += v / f.n;
  }
  Eigen::MatrixXd X = quadratic_design(x, even, 1);
  for (int i = 0; i < f.n; ++i) X(i, p) = z[static_cast<std::size_t>(i)] - h.z_ref;
  const Eigen::VectorXd Y = Eigen::Map<const Eigen::VectorXd>(y.data(), f.n);
  const Solved s = fit_with_scatter(X, Y, sigma, f.scatter);
  read_quadratic(s, f);
  h.g = s.beta(p), h.sg = std::sqrt(s.cov(p, p));
  f.ok = f.ok && std::isfinite(h.g);
  return h;
}

WidthExponent width_exponent(const PolyFit& m) {
  WidthExponent w;
  if (!m.ok || m.a == 0.0) return w;
  w.kappa = -2.0 * m.c / m.a;
  // Errors of a and c propagated to first order (their covariance neglected); the analysis
  // replaces them by resampling over time blocks.
  w.kappa_err = std::abs(w.kappa) * std::sqrt(std::pow(m.sc / m.c, 2) + std::pow(m.sa / m.a, 2));
  if (m.c == 0.0) w.kappa_err = 2.0 * m.sc / std::abs(m.a);
  w.alpha = 1.0 / (1.0 + w.kappa);
  w.alpha_err = w.kappa_err / std::pow(1.0 + w.kappa, 2);
  // The paper's formula with d^2 mu / d theta^2 = 2c taken literally (not divided by mu(0)).
  w.alpha_literal = 1.0 / (1.0 - 2.0 * m.c);
  w.alpha_literal_err = 2.0 * m.sc / std::pow(1.0 - 2.0 * m.c, 2);
  return w;
}

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& w) {
  LineFit f;
  f.n = static_cast<int>(x.size());
  if (f.n < 3) return f;
  Eigen::MatrixXd X(f.n, 2);
  Eigen::VectorXd Y(f.n);
  for (int i = 0; i < f.n; ++i) X(i, 0) = 1.0, X(i, 1) = x[static_cast<std::size_t>(i)], Y(i) = y[static_cast<std::size_t>(i)];
  const Eigen::VectorXd W = weights_or_ones(w, x.size());
  const Solved s = solve(X, Y, W);
  f.a = s.beta(0), f.b = s.beta(1);
  if (w.size() == x.size()) {
    // Absolute weights: the error from the weights, scaled up by the reduced chi^2 when the
    // points scatter beyond their error bars.
    const Eigen::VectorXd sw = W.array().sqrt();
    const Eigen::MatrixXd Xw = sw.asDiagonal() * X;
    const double chi2 = s.rss / std::max(1, f.n - 2);
    const Eigen::Matrix2d cov = (Xw.transpose() * Xw).inverse() * std::max(chi2, 1.0);
    f.sa = std::sqrt(cov(0, 0)), f.sb = std::sqrt(cov(1, 1));
  } else {
    f.sa = std::sqrt(s.cov(0, 0)), f.sb = std::sqrt(s.cov(1, 1));
  }
  f.ok = std::isfinite(f.b);
  return f;
}

std::vector<double> fit_polynomial(const std::vector<double>& x, const std::vector<double>& y,
                                   const std::vector<double>& w, int degree) {
  const int n = static_cast<int>(x.size());
  const int d = std::min(degree, n - 2);
  if (d < 0) return {};
  Eigen::MatrixXd X(n, d + 1);
  Eigen::VectorXd Y(n);
  for (int i = 0; i < n; ++i) {
    double p = 1.0;
    for (int k = 0; k <= d; ++k) X(i, k) = p, p *= x[static_cast<std::size_t>(i)];
    Y(i) = y[static_cast<std::size_t>(i)];
  }
  const Eigen::VectorXd W = weights_or_ones(w, x.size());
  const Eigen::VectorXd sw = W.array().sqrt();
  const Eigen::VectorXd beta = (sw.asDiagonal() * X).colPivHouseholderQr().solve(sw.asDiagonal() * Y);
  return {beta.data(), beta.data() + beta.size()};
}

double SelectedPolynomial::value(double x) const {
  const double t = (x - centre) / scale;
  double v = 0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) v = v * t + *it;
  return v;
}

double SelectedPolynomial::derivative(double x) const {
  const double t = (x - centre) / scale;
  double v = 0;
  for (std::size_t k = c.size(); k-- > 1;) v = v * t + static_cast<double>(k) * c[k];
  return v / scale;
}

SelectedPolynomial fit_polynomial_bic(const std::vector<double>& x, const std::vector<double>& y,
                                      const std::vector<double>& sigma, int max_degree) {
  SelectedPolynomial best;
  const std::size_t n = x.size();
  if (n == 0 || y.size() != n || sigma.size() != n) return best;
  std::vector<double> w(n), t(n);
  for (std::size_t i = 0; i < n; ++i) w[i] = 1.0 / (sigma[i] * sigma[i]);
  // On [-1, 1], so that high powers stay well conditioned.
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  const double centre = 0.5 * (*lo + *hi), scale = *hi > *lo ? 0.5 * (*hi - *lo) : 1.0;
  for (std::size_t i = 0; i < n; ++i) t[i] = (x[i] - centre) / scale;
  double best_bic = INFINITY;
  for (int d = 0; d <= max_degree && d + 2 <= static_cast<int>(n); ++d) {
    SelectedPolynomial p;
    p.centre = centre, p.scale = scale;
    p.c = fit_polynomial(t, y, w, d);
    if (static_cast<int>(p.c.size()) != d + 1) break;
    p.degree = d;
    for (std::size_t i = 0; i < n; ++i) p.chi2 += w[i] * std::pow(y[i] - p.value(x[i]), 2);
    const double bic = p.chi2 + (d + 1) * std::log(static_cast<double>(n));
    if (bic < best_bic) best_bic = bic, best = p;
  }
  return best;
}

}  // namespace sfs::analysis
