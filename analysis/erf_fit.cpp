#include "analysis/erf_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace sfs::analysis {

ErfFit fit_erf(const std::vector<double>& u, const std::vector<double>& v, double A, double B, double c0,
               double w0) {
  ErfFit f;
  f.n = static_cast<int>(u.size());
  if (f.n < 4 || w0 <= 0) return f;
  double c = c0, w = w0, lambda = 1e-3;
  auto residuals = [&](double cc, double ww, Eigen::VectorXd& r, Eigen::MatrixXd* J) {
    r.resize(f.n);
    if (J) J->resize(f.n, 2);
    for (int i = 0; i < f.n; ++i) {
      const double s = (u[i] - cc) / ww;
      r(i) = v[i] - (A * std::erf(s) + B);
      if (J) {
        const double g = A * 2.0 / std::sqrt(std::numbers::pi) * std::exp(-s * s);
        (*J)(i, 0) = g / ww;      // -d model / dc, as d r / dc
        (*J)(i, 1) = g * s / ww;  // d r / dW
      }
    }
    return r.squaredNorm();
  };
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  double cost = residuals(c, w, r, &J);
  for (int it = 0; it < 200; ++it) {
    const Eigen::Matrix2d JtJ = J.transpose() * J;
    const Eigen::Vector2d g = J.transpose() * r;
    Eigen::Matrix2d Aug = JtJ;
    Aug.diagonal() *= (1.0 + lambda);
    const Eigen::Vector2d step = -Aug.ldlt().solve(g);
    const double cn = c + step(0), wn = std::max(1e-3, w + step(1));
    Eigen::VectorXd rn;
    const double cn_cost = residuals(cn, wn, rn, nullptr);
    if (cn_cost < cost) {
      const bool converged = std::fabs(cost - cn_cost) < 1e-14 * (1.0 + cost);
      c = cn, w = wn, cost = residuals(c, w, r, &J);
      lambda = std::max(1e-9, lambda / 3.0);
      if (converged) break;
    } else {
      lambda *= 4.0;
      if (lambda > 1e10) break;
    }
  }
  const double s2 = cost / std::max(1, f.n - 2);
  const Eigen::Matrix2d cov = s2 * (J.transpose() * J).inverse();
  f.centre = c, f.width = w;
  f.centre_err = std::sqrt(std::max(0.0, cov(0, 0)));
  f.width_err = std::sqrt(std::max(0.0, cov(1, 1)));
  f.rms = std::sqrt(cost / f.n);
  f.ok = std::isfinite(f.width_err) && w > 0;
  return f;
}

PowerLaw fit_power_law(const std::vector<double>& z, const std::vector<double>& w, const std::vector<double>& we) {
  PowerLaw p;
  p.n = static_cast<int>(z.size());
  if (p.n < 3) return p;
  // Weighted least squares in log space: sigma(log W) = W_err / W.
  Eigen::MatrixXd X(p.n, 2);
  Eigen::VectorXd Y(p.n), Wt(p.n);
  for (int i = 0; i < p.n; ++i) {
    X(i, 0) = 1.0, X(i, 1) = std::log(z[i]);
    Y(i) = std::log(w[i]);
    const double sl = std::max(we[i] / w[i], 1e-6);
    Wt(i) = 1.0 / (sl * sl);
  }
  const Eigen::MatrixXd XtW = X.transpose() * Wt.asDiagonal();
  const Eigen::Matrix2d N = XtW * X;
  const Eigen::Vector2d beta = N.ldlt().solve(XtW * Y);
  const Eigen::VectorXd res = Y - X * beta;
  // Scale the covariance by the reduced chi^2 so scatter beyond the error bars counts.
  const double chi2 = (res.array().square() * Wt.array()).sum() / std::max(1, p.n - 2);
  const Eigen::Matrix2d cov = N.inverse() * std::max(chi2, 1.0);
  p.prefactor = std::exp(beta(0));
  p.exponent = beta(1);
  p.exponent_err = std::sqrt(cov(1, 1));
  p.z_min = *std::min_element(z.begin(), z.end());
  p.z_max = *std::max_element(z.begin(), z.end());
  p.ok = true;
  return p;
}

}  // namespace sfs::analysis
