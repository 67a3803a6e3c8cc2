#pragma once
// Coarse-graining kernels on the cross-section grid (docs/design.md §7).
//
// Kernels are separable in the two cross-section coordinates, phi(u, z) = k(u) k(z), with
// u = x (linear cell) or r (cylindrical). A bin's weight for a point is the kernel's
// integral over the bin, W_b = [C(u1 - u) - C(u0 - u)] [C(z1 - z) - C(z0 - z)] with C the
// kernel's CDF; the outermost bins take the tails beyond the grid, so the weights of a
// point sum to one exactly (a telescoping sum). That makes every coarse-grained total
// exact: sum over bins of (value x bin volume) is the sum of the contributions, for any
// kernel. Heaviside: C is a step, each point belongs to one bin, and a branch is split
// among the bins it crosses exactly (clipped at every bin edge). Lucy (1D Lucy of
// support c = kernel_width) and Gaussian (standard deviation kernel_width, truncated at
// 3 sigma and renormalised): a branch's weights are integrated along it by 16-point
// Gauss-Legendre quadrature.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "core/exact_fp_guard.hpp"
#include "core/preset.hpp"

namespace sfs::cg {

/// Bin edges along one axis; the first and last bins reach to -inf/+inf for weights.
struct Axis {
  double origin = 0.0;   ///< lower edge of bin 0
  double spacing = 0.9;  ///< bin size
  std::size_t n = 0;     ///< number of bins
  [[nodiscard]] double edge(std::size_t i) const { return origin + spacing * static_cast<double>(i); }
  [[nodiscard]] double centre(std::size_t i) const { return origin + spacing * (static_cast<double>(i) + 0.5); }
  /// Bin containing v (clamped to the grid). Inline: the sampler asks it several times for
  /// every grain and contact of every sample.
  [[nodiscard]] std::size_t bin(double v) const {
    const double t = std::floor((v - origin) / spacing);
    if (!(t >= 0.0)) return 0;
    return std::min(n - 1, static_cast<std::size_t>(t));
  }
};

/// Non-zero weights of one coordinate: bins [first, first + w.size()).
struct AxisWeights {
  std::size_t first = 0;
  std::vector<double> w;
};

class Kernel1D {
public:
  Kernel1D(KernelType type, double width);
  /// Weights of the point v over the axis's bins (sum exactly 1).
  void weights(const Axis& a, double v, AxisWeights& out) const;
  [[nodiscard]] KernelType type() const { return type_; }
  [[nodiscard]] double support() const { return support_; }
  /// CDF of the kernel: integral of k from -inf to u.
  [[nodiscard]] double cdf(double u) const;

private:
  KernelType type_;
  double width_;
  double support_;  ///< half-width beyond which k = 0
  double norm_;     ///< Gaussian truncation normalisation
};

/// The 16-point Gauss-Legendre rule on [0, 1].
struct GaussLegendre16 {
  static const double node[16];
  static const double weight[16];
};

}  // namespace sfs::cg
