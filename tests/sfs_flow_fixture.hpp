#pragma once
// Synthetic fields.h5 content with a known answer, on the grid a preset's sampler would use.
//
// Linear cell: v = V/2 erf(x / W(z')), W = W0 (z'/H)^alpha, z' = z - z0 above the height
// origin. Cylindrical cell: omega = Omega (1/2 - 1/2 erf((r - r0(z'))/W(z'))), with the
// centre moving in as the zone rises, r0 = R_s (1 - (z'/R_s)^(5/2)) (the form measured in
// split-bottom cells: Fenistein, van de Meent and van Hecke 2004). The stress is exactly of
// the SFS form in the exact sheet basis: sigma22 = sigma33 = P(z), sigma11 = 0.9 P,
// sigma12 = sigma13 = 0, sigma23 = mu(theta) P with mu = mu0 (1 - kappa theta^2 / 2), so
// alpha_W = alpha and kappa are known exactly, and so is theta in every cell. With
// mu_height_slope = g, mu gains g (z' - H/2): a drift with height at fixed theta, so that at
// height z' the curvature -mu''/mu(0) is mu0 kappa / (mu0 + g (z' - H/2)).
// With blocks > 0 the window is K time blocks, each with Gaussian noise of the given standard
// deviations on mu_eff and on the flow (in units of the driving): independent from block to
// block, or with `memory` > 0 each cell's noise an AR(1) series over the blocks, whose lag-k
// correlation is memory^k (a flow that remembers its last blocks).
#include <cmath>
#include <numbers>
#include <random>

#include "analysis/estimate.hpp"
#include "analysis/sfs_basis.hpp"
#include "core/fields.hpp"
#include "core/preset.hpp"
#include "core/units.hpp"
#include "cg/coarse_grainer.hpp"

namespace sfs::test {

struct SfsFlow {
  double W0 = 8.0;     ///< width at the surface, z' = H [d]
  double alpha = 0.4;  ///< W ~ z'^alpha
  double mu0 = 0.35, kappa = 1.6;
  double mu_height_slope = 0.0;  ///< d mu_eff / dz' at fixed theta [1/d], about z' = H/2
  double H = 0.0;         ///< filling height above the origin [d]; 0: from the preset's grains
  double mu_noise = 0.0;  ///< standard deviation of mu_eff per cell and block
  double v_noise = 0.0;   ///< standard deviation of the flow per cell and block / driving
  int blocks = 0;         ///< time blocks (0: a schema-1 window without blocks)
  double memory = 0.0;    ///< lag-1 correlation of each cell's noise from block to block
  unsigned seed = 1;
};

/// The filling height a preset's grains reach at packing fraction 0.6.
inline double filling_height(const Preset& p) {
  const double n = static_cast<double>(p.geometry.grains) * std::numbers::pi / 6.0;  // grain volume
  const double area = p.geometry.type == GeometryType::linear
                          ? p.geometry.linear.length_y * p.geometry.linear.width_x
                          : std::numbers::pi * std::pow(p.geometry.cylindrical.outer_radius, 2);
  return n / (0.6 * area);
}

/// The exact sheet angle of the synthetic flow at (u, z).
struct SyntheticSheets {
  bool linear = true;
  double W0, H, alpha, Rs, origin;
  [[nodiscard]] double zr(double z) const { return z - origin; }
  [[nodiscard]] double W(double z) const { return W0 * std::pow(zr(z) / H, alpha); }
  [[nodiscard]] double x0(double z) const { return linear ? 0.0 : Rs * (1.0 - std::pow(zr(z) / Rs, 2.5)); }
  [[nodiscard]] double dx0(double z) const { return linear ? 0.0 : -2.5 * std::pow(zr(z) / Rs, 1.5); }
  [[nodiscard]] double theta(double u, double z) const {
    const double s = (u - x0(z)) / W(z);
    return std::atan(dx0(z) + s * alpha * W(z) / zr(z));
  }
};

inline SyntheticSheets synthetic_sheets(const SfsFlow& s, const Preset& p) {
  const bool linear = p.geometry.type == GeometryType::linear;
  return {linear, s.W0, s.H > 0 ? s.H : filling_height(p), s.alpha, p.geometry.cylindrical.split_radius,
          analysis::height_origin(p)};
}

inline Fields sfs_flow_fields(const SfsFlow& s, const Preset& p) {
  const auto sh = synthetic_sheets(s, p);
  const bool linear = sh.linear;
  const auto grainer = cg::CoarseGrainer::for_preset(p, sh.origin + sh.H + p.sampling.bin);
  Fields f = grainer.fields();  // the preset's grid, all arrays zero
  f.arrays.clear();
  f.blocks.clear();
  f.samples = 400;
  f.t_start = p.sampling.t_start, f.t_end = p.sampling.t_end;
  f.preset = p.to_json();
  f.provenance = {{"tool", "test"}};
  const int K = std::max(1, s.blocks);
  const double V = linear ? p.driving.velocity : p.driving.omega;
  const bool disc = p.geometry.cylindrical.rotating == "disc";
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> eps(0.0, 1.0);
  std::vector<FieldBlock> blocks(static_cast<std::size_t>(K));
  // Each cell's noise in the block before (AR(1) state): the flow's, then mu_eff's. The first
  // block draws it whole, so that every block's noise has the same variance.
  std::vector<double> flow_noise(f.grid.nz() * f.grid.nx(), 0.0), mu_noise(flow_noise.size(), 0.0);
  int block = 0;
  const auto remembered = [&](double& previous) {
    const double fresh = eps(rng);
    previous = block == 0 ? fresh : s.memory * previous + std::sqrt(1.0 - s.memory * s.memory) * fresh;
    return previous;
  };
  for (int b = 0; b < K; ++b) {
    block = b;
    auto& fb = blocks[static_cast<std::size_t>(b)];
    fb.samples = f.samples / K;
    fb.t_start = f.t_start + (f.t_end - f.t_start) * b / K;
    fb.t_end = f.t_start + (f.t_end - f.t_start) * (b + 1) / K;
    for (const char* name : {"grain_samples", "packing_fraction", "velocity", "stress_contact", "stress_kinetic"})
      fb.arrays.emplace(name, CellArray(f.grid.nz(), f.grid.nx(), field_spec(name).ncomp));
    if (!linear) fb.arrays.emplace("omega", CellArray(f.grid.nz(), f.grid.nx(), 1));
    for (std::size_t k = 0; k < f.grid.nz(); ++k)
      for (std::size_t i = 0; i < f.grid.nx(); ++i) {
        const double u = f.grid.x[i], z = f.grid.z[k];
        if (sh.zr(z) > sh.H) continue;  // above the surface: empty cells
        fb.arrays.at("grain_samples")(k, i) = 400.0 / K;
        fb.arrays.at("packing_fraction")(k, i) = 0.6;
        const double P = 1.0 + 0.6 * units::grain_density * (sh.H + sh.origin - z);
        double flow = 0.0, theta = 0.0, g = 0.0, sign = 1.0;
        if (sh.zr(z) <= 0.0) {  // below the origin: the plates' own motion, no shear
          flow = linear ? 0.5 * V * (u < 0 ? -1.0 : 1.0) : (u < sh.Rs ? V : 0.0);
        } else {
          const double W = sh.W(z), e = (u - sh.x0(z)) / W;
          const double A = linear ? 0.5 * V : (disc ? -0.5 : 0.5) * V, B = linear ? 0.0 : 0.5 * V;
          flow = A * std::erf(e) + B;
          theta = sh.theta(u, z);
          g = std::fabs(A) * 2.0 / std::sqrt(std::numbers::pi) * std::exp(-e * e) / W / std::cos(theta);
          sign = A < 0 ? -1.0 : 1.0;
        }
        const std::size_t cell = k * f.grid.nx() + i;
        flow += s.v_noise * std::fabs(V) * remembered(flow_noise[cell]);
        if (linear) {
          fb.arrays.at("velocity")(k, i, 1) = flow;
        } else {
          fb.arrays.at("omega")(k, i) = flow;
          fb.arrays.at("velocity")(k, i, 1) = flow * u;
        }
        const auto basis = analysis::sfs_basis_at(theta, sign, (linear ? 1.0 : u) * g);
        const double mu = s.mu0 * (1.0 - 0.5 * s.kappa * theta * theta) + s.mu_height_slope * (sh.zr(z) - 0.5 * sh.H) +
                          s.mu_noise * remembered(mu_noise[cell]);
        const auto sigma = analysis::from_sfs(basis, {0.9 * P, P, P, 0.0, 0.0, mu * P});
        for (int q = 0; q < 6; ++q) fb.arrays.at("stress_contact")(k, i, q) = sigma[q];
      }
  }
  // The window: the blocks' mean (counts summed).
  for (const auto& [name, a] : blocks.front().arrays) {
    CellArray m(a.nz(), a.nx(), a.ncomp());
    for (const auto& b : blocks)
      for (std::size_t n = 0; n < m.values().size(); ++n)
        m.values()[n] += b.at(name).values()[n] * (name == "grain_samples" ? 1.0 : 1.0 / K);
    f.arrays.emplace(name, std::move(m));
  }
  if (s.blocks > 0) f.blocks = std::move(blocks);
  return f;
}

/// `s.blocks` blocks of the flow whose zone grows through the first `growing` of them (W0 = 4 d,
/// then 0.8 d more a block) and stays at 8 d after: a run whose window opened before the flow
/// was steady. The whole window's fields are left as sfs_flow_fields makes them.
inline Fields growing_zone_fields(const SfsFlow& s, const Preset& p, std::size_t growing) {
  Fields f = sfs_flow_fields(s, p);
  for (std::size_t b = 0; b < f.blocks.size(); ++b) {
    SfsFlow g = s;
    g.blocks = 0, g.W0 = b < growing ? 4.0 + 0.8 * static_cast<double>(b) : 8.0;
    const auto fb = sfs_flow_fields(g, p);
    for (const auto& [name, a] : fb.arrays)
      if (name != "grain_samples") f.blocks[b].arrays.at(name) = a;
  }
  return f;
}

/// A preset for synthetic fields: a bundled one with the analysis looking at every sheared
/// cell (I_cut low, the flow's own driving).
inline Preset sfs_flow_preset(const std::string& name = "quick", std::vector<std::string> extra = {}) {
  extra.insert(extra.begin(), {"analysis.min_samples=10", "analysis.I_cut=1e-6", "analysis.I_cut_scan=[5e-7,1e-6,2e-6]"});
  return parse_preset(load_preset_json(name, extra));
}

}  // namespace sfs::test
