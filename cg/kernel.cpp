#include "cg/kernel.hpp"

#include <algorithm>
#include <cmath>

namespace sfs::cg {

Kernel1D::Kernel1D(KernelType type, double width) : type_(type), width_(width) {
  switch (type) {
    case KernelType::heaviside: support_ = 0.0; norm_ = 1.0; break;
    case KernelType::lucy: support_ = width; norm_ = 1.0; break;
    case KernelType::gaussian: support_ = 3.0 * width; norm_ = std::erf(3.0 / std::sqrt(2.0)); break;
  }
}

double Kernel1D::cdf(double u) const {
  switch (type_) {
    case KernelType::heaviside: return u >= 0.0 ? 1.0 : 0.0;
    case KernelType::lucy: {
      // k(u) = 5/(4c) (1 + 3t)(1 - t)^3, t = |u|/c: CDF 1/2 + sgn(u) 5/4 (t - 2t^3 + 2t^4 - 3t^5/5).
      const double t = std::min(std::fabs(u) / width_, 1.0);
      const double half = 1.25 * (t - 2.0 * t * t * t + 2.0 * t * t * t * t - 0.6 * t * t * t * t * t);
      return u >= 0.0 ? 0.5 + half : 0.5 - half;
    }
    case KernelType::gaussian: {
      const double uc = std::clamp(u, -support_, support_);
      return 0.5 + 0.5 * std::erf(uc / (width_ * std::sqrt(2.0))) / norm_;
    }
  }
  return 0.0;
}

void Kernel1D::weights(const Axis& a, double v, AxisWeights& out) const {
  out.w.clear();
  if (type_ == KernelType::heaviside) {
    out.first = a.bin(v);
    out.w.push_back(1.0);
    return;
  }
  const std::size_t lo = a.bin(v - support_);
  const std::size_t hi = a.bin(v + support_);
  out.first = lo;
  for (std::size_t i = lo; i <= hi; ++i) {
    // The outermost bins of the grid take the tails: C(-inf) = 0, C(+inf) = 1.
    const double upper = i + 1 == a.n ? 1.0 : cdf(a.edge(i + 1) - v);
    const double lower = i == 0 ? 0.0 : cdf(a.edge(i) - v);
    out.w.push_back(upper - lower);
  }
}

// Nodes and weights mapped from [-1, 1] (numpy.polynomial.legendre.leggauss(16)).
const double GaussLegendre16::node[16] = {
    0.0052995325041750307, 0.0277124884633837, 0.067184398806084122, 0.1222977958224985,
    0.19106187779867811, 0.27099161117138632, 0.35919822461037054, 0.45249374508118129,
    0.54750625491881877, 0.64080177538962946, 0.72900838882861363, 0.80893812220132189,
    0.87770220417750155, 0.93281560119391593, 0.9722875115366163, 0.99470046749582497};
const double GaussLegendre16::weight[16] = {
    0.013576229705877019, 0.031126761969323853, 0.047579255841246296, 0.062314485627767015,
    0.074797994408288382, 0.08457825969750131, 0.091301707522461806, 0.094725305227534293,
    0.094725305227534293, 0.091301707522461806, 0.08457825969750131, 0.074797994408288382,
    0.062314485627767015, 0.047579255841246296, 0.031126761969323853, 0.013576229705877019};

}  // namespace sfs::cg
