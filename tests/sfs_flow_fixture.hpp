#pragma once
// Synthetic fields.h5 content with a known answer: a flow v = V/2 erf(x / W(z)) with
// W = W0 (z/H)^alpha, and a stress field in the SFS form with a chosen mu(theta) =
// mu0 (1 - kappa theta^2 / 2), so alpha_W = alpha and kappa are known exactly.
#include <cmath>
#include <numbers>
#include <random>

#include "analysis/sfs_basis.hpp"
#include "core/fields.hpp"
#include "core/preset.hpp"
#include "core/units.hpp"

namespace sfs::test {

struct SfsFlow {
  double V = 0.5, W0 = 8.0, H = 24.0, alpha = 0.4, mu0 = 0.35, kappa = 1.6, noise = 0.0;
  double h = 0.9;  ///< bin size
  unsigned seed = 1;
};

inline Preset sfs_flow_preset() {
  Preset p = parse_preset(load_preset_json("quick", {"geometry.linear.width_x=48", "driving.velocity=0.5",
                                                    "analysis.smoothing=0", "analysis.min_samples=10",
                                                    "analysis.I_cut=1e-3", "analysis.I_cut_scan=[5e-4,1e-3,2e-3]"}));
  return p;
}

inline Fields sfs_flow_fields(const SfsFlow& s, const Preset& p) {
  Fields f;
  f.grid.geometry = GeometryType::linear;
  const double h = s.h;
  const int nx = static_cast<int>(std::round(48.6 / h)), nz = static_cast<int>(std::round(27.0 / h));
  for (int i = 0; i < nx; ++i) f.grid.x.push_back(-24.3 + h * (i + 0.5));
  for (int k = 0; k < nz; ++k) f.grid.z.push_back(h * (k + 0.5));
  f.grid.spacing = h, f.grid.extent_y = 10.0, f.samples = 100;
  f.preset = p.to_json();
  f.provenance = {{"tool", "test"}};
  for (const auto* n : {"grain_samples", "packing_fraction", "velocity", "stress_contact", "stress_kinetic"}) f.add(n);
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> eps(0.0, 1.0);
  const double floor_top = 0.5 * p.geometry.wall_grain_diameter;
  for (std::size_t k = 0; k < f.grid.nz(); ++k)
    for (std::size_t i = 0; i < f.grid.nx(); ++i) {
      const double x = f.grid.x[i], z = f.grid.z[k], zr = z - floor_top;
      if (z > s.H) continue;  // above the surface: empty cells
      f.at("grain_samples")(k, i) = 400.0;
      f.at("packing_fraction")(k, i) = 0.6;
      const double W = s.W0 * std::pow(zr / s.H, s.alpha);
      f.at("velocity")(k, i, 1) = 0.5 * s.V * std::erf(x / W);
      // Exact SFS basis: theta = atan(alpha x / zr), gradient along (1, -alpha x / zr).
      const double g = s.V / (std::sqrt(std::numbers::pi) * W) * std::exp(-x * x / (W * W));
      const auto b = analysis::sfs_basis(g, -g * x * s.alpha / zr);
      const double P = 1.0 + 0.6 * units::grain_density * (s.H - z);
      const double mu = s.mu0 * (1.0 - 0.5 * s.kappa * b.theta * b.theta) + s.noise * eps(rng);
      const auto sigma = analysis::from_sfs(b, {0.9 * P, P, P, 0.0, 0.0, mu * P});
      for (int q = 0; q < 6; ++q) f.at("stress_contact")(k, i, q) = sigma[q];
    }
  return f;
}

}  // namespace sfs::test
