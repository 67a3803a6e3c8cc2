#include "analysis/fits.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace sfs::analysis {

PolyFit fit_quadratic(const std::vector<double>& x, const std::vector<double>& y, bool even) {
  PolyFit f;
  f.even = even;
  f.n = static_cast<int>(x.size());
  const int p = even ? 2 : 3;
  if (f.n <= p) return f;
  Eigen::MatrixXd X(f.n, p);
  Eigen::VectorXd Y(f.n);
  for (int i = 0; i < f.n; ++i) {
    X(i, 0) = 1.0;
    if (even) {
      X(i, 1) = x[i] * x[i];
    } else {
      X(i, 1) = x[i];
      X(i, 2) = x[i] * x[i];
    }
    Y(i) = y[i];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X);
  const Eigen::VectorXd beta = qr.solve(Y);
  const Eigen::VectorXd res = Y - X * beta;
  const double rss = res.squaredNorm();
  const double mean = Y.mean();
  const double tss = (Y.array() - mean).square().sum();
  const double s2 = rss / (f.n - p);
  const Eigen::MatrixXd cov = s2 * (X.transpose() * X).inverse();
  f.a = beta(0), f.sa = std::sqrt(cov(0, 0));
  if (even) {
    f.c = beta(1), f.sc = std::sqrt(cov(1, 1));
  } else {
    f.b = beta(1), f.sb = std::sqrt(cov(1, 1));
    f.c = beta(2), f.sc = std::sqrt(cov(2, 2));
  }
  f.r2 = tss > 0 ? 1.0 - rss / tss : 0.0;
  f.ok = true;
  return f;
}

WidthExponent width_exponent(const PolyFit& m) {
  WidthExponent w;
  if (!m.ok || m.a == 0.0) return w;
  w.kappa = -2.0 * m.c / m.a;
  // Errors of a and c propagated to first order (their covariance neglected).
  w.kappa_err = std::abs(w.kappa) * std::sqrt(std::pow(m.sc / m.c, 2) + std::pow(m.sa / m.a, 2));
  if (m.c == 0.0) w.kappa_err = 2.0 * m.sc / std::abs(m.a);
  w.alpha = 1.0 / (1.0 + w.kappa);
  w.alpha_err = w.kappa_err / std::pow(1.0 + w.kappa, 2);
  // The paper's formula with d^2 mu / d theta^2 = 2c taken literally (not divided by mu(0)).
  w.alpha_literal = 1.0 / (1.0 - 2.0 * m.c);
  w.alpha_literal_err = 2.0 * m.sc / std::pow(1.0 - 2.0 * m.c, 2);
  return w;
}

}  // namespace sfs::analysis
