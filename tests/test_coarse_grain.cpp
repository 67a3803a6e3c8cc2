// Coarse-graining against exact identities: bin sums equal pair sums for every kernel,
// hydrostatics of a settled layer, no kinetic stress in rigid motion, the cylindrical
// local basis, and the packing fraction of a lattice.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <omp.h>
#include <cmath>
#include <numbers>
#include <random>

#include "core/errors.hpp"
#include "core/preset.hpp"
#include "sim/cell_builder.hpp"
#include "cg/geometry.hpp"
#include "sim/simulation.hpp"
#include "cg/coarse_grainer.hpp"
#include "cg/row_balance.hpp"
#include "sim/sampler.hpp"
#include "sim/system.hpp"

using namespace sfs::sim;
using namespace sfs::cg;
using sfs::GeometryType;
using sfs::KernelType;

namespace {

CoarseGrainer linear_grid(KernelType k, double width = 0.9) {
  Axis u{-4.5, 0.9, 10}, z{0.0, 0.9, 8};
  return {GeometryType::linear, u, z, 6.0, k, width};
}

CoarseGrainer cylinder_grid(KernelType k, double width = 0.9) {
  Axis u{0.0, 0.9, 10}, z{0.0, 0.9, 8};
  return {GeometryType::cylindrical, u, z, 2.0 * std::numbers::pi, k, width};
}

std::vector<ContactSegment> random_segments(int n, double radial_extent, bool cylinder, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(-radial_extent, radial_extent), h(-0.5, 7.7), dir(-1, 1),
      force(-3, 3);
  std::vector<ContactSegment> out;
  for (int k = 0; k < n; ++k) {
    ContactSegment s{};
    s.a[0] = pos(rng), s.a[1] = cylinder ? pos(rng) : 0.3 * pos(rng), s.a[2] = h(rng);
    for (int c = 0; c < 3; ++c) s.b[c] = s.a[c] + 1.2 * dir(rng);  // crosses bin edges
    for (int c = 0; c < 3; ++c) s.c[c] = 0.5 * (s.a[c] + s.b[c]), s.f[c] = force(rng);
    out.push_back(s);
  }
  return out;
}

/// sum over bins of (value x bin volume x samples) for a 6-component array.
std::array<double, 6> bin_total(const CoarseGrainer& grainer, const sfs::Fields& f, const char* name) {
  std::array<double, 6> t{};
  const auto& a = f.at(name);
  for (std::size_t iz = 0; iz < a.nz(); ++iz)
    for (std::size_t iu = 0; iu < a.nx(); ++iu)
      for (int q = 0; q < 6; ++q)
        t[q] += a(iz, iu, q) * grainer.bin_volume(iu, iz) * static_cast<double>(f.samples);
  return t;
}

std::array<double, 6> pair_total(const std::vector<ContactSegment>& segs) {
  std::array<double, 6> t{};
  for (const auto& s : segs) {
    const double d[3] = {s.a[0] - s.b[0], s.a[1] - s.b[1], s.a[2] - s.b[2]};
    t[0] += s.f[0] * d[0], t[1] += s.f[1] * d[1], t[2] += s.f[2] * d[2];
    t[3] += 0.5 * (s.f[0] * d[1] + s.f[1] * d[0]);
    t[4] += 0.5 * (s.f[0] * d[2] + s.f[2] * d[0]);
    t[5] += 0.5 * (s.f[1] * d[2] + s.f[2] * d[1]);
  }
  return t;
}

}  // namespace

class Exactness : public ::testing::TestWithParam<KernelType> {};

TEST_P(Exactness, BinSumsEqualPairSumsLinear) {
  auto grainer = linear_grid(GetParam());
  const auto segs = random_segments(400, 5.0, false, 11);  // some reach beyond the grid
  grainer.add_sample({}, segs);
  const auto f = grainer.fields();
  const auto bins = bin_total(grainer, f, "stress_contact");
  const auto pairs = pair_total(segs);
  for (int q = 0; q < 6; ++q) EXPECT_NEAR(bins[q], pairs[q], 1e-11 * (1.0 + std::fabs(pairs[q]))) << q;
  // Each branch is shared out completely.
  double n = 0;
  for (double v : f.at("contacts").values()) n += v;
  EXPECT_NEAR(n, 400.0, 1e-10);
}

TEST_P(Exactness, BinSumsKeepInvariantsCylindrical) {
  auto grainer = cylinder_grid(GetParam());
  const auto segs = random_segments(400, 6.0, true, 12);
  grainer.add_sample({}, segs);
  const auto f = grainer.fields();
  const auto bins = bin_total(grainer, f, "stress_contact");
  const auto pairs = pair_total(segs);
  // The local basis turns each contribution about z: trace and zz are unchanged.
  EXPECT_NEAR(bins[0] + bins[1] + bins[2], pairs[0] + pairs[1] + pairs[2], 1e-10);
  EXPECT_NEAR(bins[2], pairs[2], 1e-10);
}

INSTANTIATE_TEST_SUITE_P(Kernels, Exactness,
                         ::testing::Values(KernelType::heaviside, KernelType::lucy, KernelType::gaussian));

TEST(CoarseGrain, HeavisideSplitsABranchByLength) {
  Axis u{0.0, 1.0, 4}, z{0.0, 1.0, 1};
  std::vector<BranchPiece> pieces;
  const double a[3] = {2.5, 0, 0.5}, b[3] = {0.25, 0, 0.5};
  clip_branch(GeometryType::linear, u, z, a, b, pieces);
  ASSERT_EQ(pieces.size(), 3u);
  EXPECT_NEAR(pieces[0].fraction, 0.75 / 2.25, 1e-15);
  EXPECT_NEAR(pieces[1].fraction, 1.0 / 2.25, 1e-15);
  EXPECT_NEAR(pieces[2].fraction, 0.5 / 2.25, 1e-15);
}

/// clip_branch as it was before it tried only the edges a branch can reach: every edge of
/// both axes, the same cut formulae. The limited search must give the same pieces, bit for bit.
std::vector<BranchPiece> clip_branch_all_edges(GeometryType g, const Axis& au, const Axis& az, const double a[3],
                                               const double b[3]) {
  const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  std::vector<double> cuts = {0.0, 1.0};
  for (std::size_t i = 1; i < az.n && d[2] != 0.0; ++i) {
    const double s = (az.edge(i) - b[2]) / d[2];
    if (s > 0.0 && s < 1.0) cuts.push_back(s);
  }
  const double A = d[0] * d[0] + d[1] * d[1], B = b[0] * d[0] + b[1] * d[1], C = b[0] * b[0] + b[1] * b[1];
  for (std::size_t i = 1; i < au.n; ++i) {
    if (g == GeometryType::linear) {
      const double s = d[0] != 0.0 ? (au.edge(i) - b[0]) / d[0] : -1.0;
      if (s > 0.0 && s < 1.0) cuts.push_back(s);
    } else if (A > 0.0) {
      const double e = au.edge(i), disc = B * B - A * (C - e * e);
      if (disc <= 0.0) continue;
      for (double s : {(-B - std::sqrt(disc)) / A, (-B + std::sqrt(disc)) / A})
        if (s > 0.0 && s < 1.0) cuts.push_back(s);
    }
  }
  std::sort(cuts.begin(), cuts.end());
  std::vector<BranchPiece> out;
  for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
    const double len = cuts[c + 1] - cuts[c];
    if (!(len > 0.0)) continue;
    const double s = 0.5 * (cuts[c] + cuts[c + 1]);
    const double p[3] = {b[0] + s * d[0], b[1] + s * d[1], b[2] + s * d[2]};
    const BranchPiece piece{au.bin(g == GeometryType::linear ? p[0] : std::hypot(p[0], p[1])), az.bin(p[2]), len};
    if (!out.empty() && out.back().iu == piece.iu && out.back().iz == piece.iz)
      out.back().fraction += len;
    else
      out.push_back(piece);
  }
  return out;
}

/// Random branches of both cells: short and long, inside and beyond the grid, vertical,
/// horizontal, through or next to the cylinder's axis, and with ends on bin edges.
TEST(CoarseGrain, BranchClippingTriesEveryEdgeItCanReach) {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (GeometryType g : {GeometryType::linear, GeometryType::cylindrical}) {
    const bool cyl = g == GeometryType::cylindrical;
    const Axis au{cyl ? 0.0 : -9.0, 0.9, 20}, az{0.0, 0.9, 16};
    std::vector<BranchPiece> pieces;
    int compared = 0;
    for (int n = 0; n < 20000; ++n) {
      const int kind = n % 6;
      // Ends up to 3 bins beyond the grid on every side.
      const auto coordinate = [&](const Axis& ax) { return ax.origin - 2.7 + unit(rng) * (ax.spacing * static_cast<double>(ax.n) + 5.4); };
      double a[3], b[3];
      const double r_max = au.spacing * static_cast<double>(au.n) + 2.7;
      b[0] = cyl ? (unit(rng) - 0.5) * 2.0 * r_max : coordinate(au);
      b[1] = cyl ? (unit(rng) - 0.5) * 2.0 * r_max : (unit(rng) - 0.5) * 6.0;
      b[2] = coordinate(az);
      const double length = kind == 0 ? 1e-9 * unit(rng) : kind == 1 ? 30.0 * unit(rng) : 1.5 * unit(rng);
      double dir[3] = {unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5};
      if (kind == 2) dir[0] = dir[1] = 0.0;  // vertical
      if (kind == 3) dir[2] = 0.0;           // horizontal
      if (kind == 4 && cyl) {                // through (or within 1e-12 of) the axis
        b[0] = 0.3 * (unit(rng) - 0.5), b[1] = 0.3 * (unit(rng) - 0.5);
        dir[0] = -b[0] + 1e-12 * unit(rng), dir[1] = -b[1];
      }
      if (kind == 5) {  // an end on a z edge and on an x (or radial: y = 0) edge
        b[2] = az.edge(static_cast<std::size_t>(unit(rng) * static_cast<double>(az.n)));
        b[0] = cyl ? au.edge(3) : au.edge(7);
        if (cyl) b[1] = 0.0;
      }
      const double norm = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
      if (!(norm > 0.0)) continue;
      for (int k = 0; k < 3; ++k) a[k] = b[k] + (kind == 4 && cyl && k < 2 ? 2.0 * dir[k] : length * dir[k] / norm);
      clip_branch(g, au, az, a, b, pieces);
      const auto reference = clip_branch_all_edges(g, au, az, a, b);
      ASSERT_EQ(pieces.size(), reference.size()) << "branch " << n << (cyl ? " (cylinder)" : " (linear)");
      for (std::size_t i = 0; i < pieces.size(); ++i) {
        ASSERT_EQ(pieces[i].iu, reference[i].iu) << "branch " << n;
        ASSERT_EQ(pieces[i].iz, reference[i].iz) << "branch " << n;
        ASSERT_EQ(std::memcmp(&pieces[i].fraction, &reference[i].fraction, sizeof(double)), 0) << "branch " << n;
      }
      ++compared;
    }
    EXPECT_GT(compared, 19000);
  }
}

/// An independent reference for the cylinder: the bins of 200 001 points along the branch.
TEST(CoarseGrain, CylindricalBranchPiecesMatchPointSampling) {
  const Axis au{0.0, 0.9, 10}, az{0.0, 0.9, 8};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> c(-9.5, 9.5), h(-0.5, 7.7);
  std::vector<BranchPiece> pieces;
  for (int n = 0; n < 40; ++n) {
    const double b[3] = {c(rng), c(rng), h(rng)};
    const double a[3] = {n % 2 ? -b[0] + 0.2 : c(rng), n % 2 ? -b[1] : c(rng), h(rng)};
    clip_branch(GeometryType::cylindrical, au, az, a, b, pieces);
    std::vector<double> exact(au.n * az.n, 0.0), sampled(au.n * az.n, 0.0);
    for (const auto& p : pieces) exact[p.iu * az.n + p.iz] += p.fraction;
    constexpr int points = 200001;
    for (int k = 0; k < points; ++k) {
      const double s = (k + 0.5) / points;
      const double p[3] = {b[0] + s * (a[0] - b[0]), b[1] + s * (a[1] - b[1]), b[2] + s * (a[2] - b[2])};
      sampled[au.bin(std::hypot(p[0], p[1])) * az.n + az.bin(p[2])] += 1.0 / points;
    }
    // A bin's share from points is off by at most one point per crossing of its edges, and a
    // straight branch crosses an annulus's edges at most four times: 4 / 200001 < 5e-5.
    for (std::size_t i = 0; i < exact.size(); ++i) EXPECT_NEAR(exact[i], sampled[i], 5e-5) << "branch " << n << " bin " << i;
  }
}

TEST(CoarseGrain, RigidTranslationHasNoKineticStress) {
  for (auto k : {KernelType::heaviside, KernelType::lucy}) {
    auto grainer = linear_grid(k);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> x(-4, 4), z(0.5, 6.5);
    for (int s = 0; s < 3; ++s) {
      std::vector<GrainPoint> g;
      for (int n = 0; n < 300; ++n) g.push_back({x(rng), 0.0, z(rng), 0.3, -1.7, 0.2, 1.0, 0.5});
      grainer.add_sample(g, {});
    }
    const auto f = grainer.fields();
    double kmax = 0;
    for (double v : f.at("stress_kinetic").values()) kmax = std::max(kmax, std::fabs(v));
    EXPECT_LT(kmax, 1e-13);
    EXPECT_NEAR(f.at("velocity")(3, 4, 1), -1.7, 1e-13);
  }
}

TEST(CoarseGrain, RigidRotationHasNoKineticStressInTheCylinder) {
  auto grainer = cylinder_grid(KernelType::heaviside);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> xy(-8, 8), z(0.5, 6.5);
  const double omega = 0.015;
  std::vector<GrainPoint> g;
  for (int n = 0; n < 2000; ++n) {
    const double x = xy(rng), y = xy(rng);
    g.push_back({x, y, z(rng), -omega * y, omega * x, 0.0, 1.0, 0.5});
  }
  grainer.add_sample(g, {});
  const auto f = grainer.fields();
  double kmax = 0, vmax = 0;
  for (double v : f.at("stress_kinetic").values()) kmax = std::max(kmax, std::fabs(v));
  for (double v : f.at("velocity").values()) vmax = std::max(vmax, std::fabs(v));
  EXPECT_LT(kmax, 1e-14 * vmax * vmax + 1e-18);
  for (std::size_t iz = 0; iz < 7; ++iz)
    for (std::size_t iu = 1; iu < 8; ++iu)
      if (f.at("grain_samples")(iz, iu) > 0) {
        EXPECT_NEAR(f.at("omega")(iz, iu), omega, 1e-15);
      }
}

TEST(CoarseGrain, CylindricalLocalBasis) {
  // Radial compression only: in the local basis sigma_phiphi = sigma_rphi = 0 everywhere; a
  // Cartesian average over the ring would give sigma_xx = sigma_yy = sigma_rr / 2 instead.
  auto grainer = cylinder_grid(KernelType::heaviside);
  std::vector<ContactSegment> segs;
  for (int k = 0; k < 360; ++k) {
    const double a = 2 * std::numbers::pi * k / 360.0, c = std::cos(a), s = std::sin(a);
    for (double r = 2.0; r < 8.0; r += 1.0) {
      ContactSegment seg{};
      seg.a[0] = (r + 0.5) * c, seg.a[1] = (r + 0.5) * s, seg.a[2] = 3.1;
      seg.b[0] = (r - 0.5) * c, seg.b[1] = (r - 0.5) * s, seg.b[2] = 3.1;
      for (int q = 0; q < 3; ++q) seg.c[q] = 0.5 * (seg.a[q] + seg.b[q]);
      seg.f[0] = 2.0 * c, seg.f[1] = 2.0 * s, seg.f[2] = 0.0;  // repulsive, along the branch
      segs.push_back(seg);
    }
  }
  grainer.add_sample({}, segs);
  const auto f = grainer.fields();
  const auto& s = f.at("stress_contact");
  for (std::size_t iu = 3; iu < 8; ++iu) {
    EXPECT_GT(s(3, iu, 0), 0.0);
    EXPECT_NEAR(s(3, iu, 1), 0.0, 1e-12 * s(3, iu, 0));  // phi phi
    EXPECT_NEAR(s(3, iu, 3), 0.0, 1e-12 * s(3, iu, 0));  // r phi
  }
  // Isotropic: unit branches at uniform random places with isotropic random directions,
  // each pushed apart along itself: sigma_rr = sigma_phiphi = sigma_zz up to sampling noise.
  auto iso = cylinder_grid(KernelType::heaviside);
  segs.clear();
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> xy(-9.0, 9.0), zz(0.9, 6.3), un(-1.0, 1.0);
  while (segs.size() < 300000) {
    const double x = xy(rng), y = xy(rng);
    if (x * x + y * y > 81.0) continue;
    double n[3] = {un(rng), un(rng), un(rng)};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (len > 1.0 || len < 1e-3) continue;
    ContactSegment seg{};
    const double z = zz(rng);
    for (int q = 0; q < 3; ++q) n[q] /= len;
    seg.c[0] = x, seg.c[1] = y, seg.c[2] = z;
    for (int q = 0; q < 3; ++q) seg.a[q] = seg.c[q] + 0.5 * n[q], seg.b[q] = seg.c[q] - 0.5 * n[q], seg.f[q] = n[q];
    segs.push_back(seg);
  }
  iso.add_sample({}, segs);
  const auto fi = iso.fields();
  const auto& si = fi.at("stress_contact");
  for (std::size_t iu = 3; iu < 9; ++iu)
    for (std::size_t iz = 2; iz < 6; ++iz) {
      const double p = si(iz, iu, 2);
      EXPECT_GT(p, 0.0);
      EXPECT_NEAR(si(iz, iu, 0), p, 0.06 * p) << "r " << iu;
      EXPECT_NEAR(si(iz, iu, 1), p, 0.06 * p) << "phi " << iu;
      EXPECT_NEAR(si(iz, iu, 3), 0.0, 0.04 * p);
    }
}

TEST(CoarseGrain, PackingFractionOfASimpleCubicLattice) {
  // Spheres of diameter 0.9 on a simple cubic lattice of spacing 0.9 = the bin size:
  // every interior bin holds phi = pi/6 exactly.
  auto grainer = linear_grid(KernelType::heaviside);
  std::vector<GrainPoint> g;
  for (double x = -4.5 + 0.2; x < 4.5; x += 0.9)
    for (double y = 0.1; y < 6.0 - 1e-9; y += 6.0 / 7.0)
      for (double z = 0.3; z < 7.2; z += 0.9) g.push_back({x, y, z, 0, 0, 0, 1.0, 0.45});
  grainer.add_sample(g, {});
  const auto f = grainer.fields();
  // Seven grains per 6 d of y, a 0.9 x 0.9 cross-section: phi = 7 (pi/6) 0.9^3 / (0.81 * 6).
  const double expected = 7.0 * std::numbers::pi / 6.0 * 0.729 / (0.81 * 6.0);
  for (std::size_t iz = 1; iz < 7; ++iz)
    for (std::size_t iu = 1; iu < 9; ++iu)
      EXPECT_NEAR(f.at("packing_fraction")(iz, iu), expected, 1e-10) << iz << " " << iu;
  // And the grains' total volume is conserved over the whole grid, edges included.
  double vol = 0;
  for (std::size_t iz = 0; iz < 8; ++iz)
    for (std::size_t iu = 0; iu < 10; ++iu) vol += f.at("packing_fraction")(iz, iu) * grainer.bin_volume(iu, iz);
  EXPECT_NEAR(vol, static_cast<double>(g.size()) * std::numbers::pi / 6.0 * 0.729, 1e-9);
}

namespace {
/// Reference for a sphere's volume in a strip bin, computed independently of the closed
/// form: the z-integral of the disc-in-strip area, with z = zc - R cos(phi) and the phi
/// range split at every kink (where the section radius R sin(phi) meets an edge distance),
/// each piece graded towards its ends and integrated by 32 panels of 16-point Gauss-Legendre.
double strip_bin_volume_by_quadrature(double u, double zc, double R, double u0, double u1, double z0, double z1) {
  const auto area = [&](double rho) {
    const auto F = [&](double t) {
      const double c = std::clamp(t, -rho, rho);
      return rho * rho * std::asin(rho > 0 ? c / rho : 0.0) + c * std::sqrt(std::max(0.0, rho * rho - c * c));
    };
    return F(u1 - u) - F(u0 - u);
  };
  const double lo = std::acos(std::clamp((zc - z0) / R, -1.0, 1.0)), hi = std::acos(std::clamp((zc - z1) / R, -1.0, 1.0));
  std::vector<double> cut = {lo, hi};
  for (double q : {std::fabs(u0 - u), std::fabs(u1 - u)})
    if (q < R)
      for (double phi : {std::asin(q / R), std::numbers::pi - std::asin(q / R)})
        if (phi > lo && phi < hi) cut.push_back(phi);
  std::sort(cut.begin(), cut.end());
  // On each piece phi = lo + (hi - lo) s(t), s = 3t^2 - 2t^3: the area's (rho - q)^(3/2)
  // at a kink becomes smooth in t.
  double vol = 0;
  for (std::size_t c = 0; c + 1 < cut.size(); ++c)
    for (int panel = 0; panel < 32; ++panel)
      for (int k = 0; k < 16; ++k) {
        const double t = (panel + GaussLegendre16::node[k]) / 32.0;
        const double phi = cut[c] + (cut[c + 1] - cut[c]) * t * t * (3.0 - 2.0 * t);
        const double dphi = (cut[c + 1] - cut[c]) * 6.0 * t * (1.0 - t) / 32.0;
        vol += GaussLegendre16::weight[k] * dphi * area(R * std::sin(phi)) * R * std::sin(phi);
      }
  return vol;
}
}  // namespace

TEST(CoarseGrain, SphereVolumeInAStripBinIsExact) {
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double R = 0.25 + 0.5 * unit(rng), u = 2.0 * unit(rng) - 1.0, zc = 2.0 * unit(rng) - 1.0;
    const double w = 0.2 + 1.2 * unit(rng), h = 0.2 + 1.2 * unit(rng);
    // Bins placed anywhere the sphere can reach, edges through it included.
    const double u0 = u - R - w + (2.0 * R + w) * unit(rng), z0 = zc - R - h + (2.0 * R + h) * unit(rng);
    const double closed = sphere_volume_in_bin(GeometryType::linear, u, zc, R, u0, u0 + w, z0, z0 + h);
    const double ref = strip_bin_volume_by_quadrature(u, zc, R, u0, u0 + w, z0, z0 + h);
    // Not through std::max alone: it would pass a NaN over.
    ASSERT_TRUE(std::isfinite(closed)) << trial;
    worst = std::max(worst, std::fabs(closed - ref) / (R * R * R));
  }
  EXPECT_LT(worst, 1e-13);  // the quadrature this replaced was good to ~1e-10 relative
  // Exact by symmetry: a quadrant about the centre holds a quarter of the ball.
  const double R = 0.45, ball = 4.0 / 3.0 * std::numbers::pi * R * R * R;
  EXPECT_NEAR(sphere_volume_in_bin(GeometryType::linear, 0.3, 0.7, R, 0.3, 1e300, 0.7, 1e300), ball / 4.0, 1e-15);
  EXPECT_NEAR(sphere_volume_in_bin(GeometryType::linear, 0.3, 0.7, R, -1e300, 0.3, -1e300, 1e300), ball / 2.0, 1e-15);
  // A corner within an ulp of the sphere's surface is empty, not NaN (found by review: the
  // outside test and the square root used to round differently).
  const double q = ball_quadrant(0.25422406668785086, 0.11075984436080615, 0.27730419976289367);
  EXPECT_TRUE(std::isfinite(q));
  EXPECT_NEAR(q, 0.0, 1e-15);
  // Conserved over a grid of bins, to round-off. The sum telescopes to the outer corners, so
  // this checks the grid's edge handling (the +-1e300 outer bins), not the quarter formula,
  // which the quadrature comparison above checks.
  double total = 0;
  for (int i = -1; i < 8; ++i)
    for (int k = -1; k < 5; ++k)
      total += sphere_volume_in_bin(GeometryType::linear, 1.3, 1.1, 0.5, i < 0 ? -1e300 : i * 0.4, i == 7 ? 1e300 : (i + 1) * 0.4,
                                    k < 0 ? -1e300 : k * 0.6, k == 4 ? 1e300 : (k + 1) * 0.6);
  EXPECT_NEAR(total, 4.0 / 3.0 * std::numbers::pi * 0.125, 1e-15);
}

TEST(CoarseGrain, SampledSphereVolumesAreThoseOfEachBin) {
  // The sampler shares each corner's quadrant (linear cell), or each annulus edge's part of
  // the ball (cylinder), between neighbouring bins: the volume it puts in a bin must be
  // sphere_volume_in_bin's for that bin, bit for bit, edge bins included. On 1 thread and
  // on 3 (each owning a range of z rows, so rows from r0 > 0 are covered).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> x(-5.0, 5.0), z(-0.6, 7.8), r(0.2, 0.8);
  const int threads_before = omp_get_max_threads();
  for (int trial = 0; trial < 400; ++trial) {
    omp_set_num_threads(trial % 2 == 0 ? 1 : 3);
    const bool cyl = trial >= 300;
    const GeometryType geometry = cyl ? GeometryType::cylindrical : GeometryType::linear;
    auto grainer = cyl ? cylinder_grid(KernelType::heaviside) : linear_grid(KernelType::heaviside);
    // In the cylinder (radial edges 0 to 9): centres on the axis, across it (u < R), and out
    // to beyond the grid.
    const double along = x(rng), height = z(rng), radius = r(rng);
    const double radial = trial % 10 == 0 ? 0.0 : trial % 10 < 3 ? 0.8 * radius * std::fabs(along) / 5.0
                                                                 : 0.95 * (along + 5.0);
    const GrainPoint g{cyl ? radial : along, cyl ? 0.0 : 1.0, height, 0, 0, 0, 1.0, radius};
    grainer.add_sample(std::vector<GrainPoint>{g}, {});
    const auto f = grainer.fields();
    const Axis& au = grainer.axis_u();
    const Axis& az = grainer.axis_z();
    for (std::size_t iz = 0; iz < az.n; ++iz)
      for (std::size_t iu = 0; iu < au.n; ++iu) {
        const double u0 = iu == 0 ? -1e300 : au.edge(iu), u1 = iu + 1 == au.n ? 1e300 : au.edge(iu + 1);
        const double z0 = iz == 0 ? -1e300 : az.edge(iz), z1 = iz + 1 == az.n ? 1e300 : az.edge(iz + 1);
        const double expected = (0.0 + sphere_volume_in_bin(geometry, g.x, g.z, g.r, u0, u1, z0, z1)) /
                                grainer.bin_volume(iu, iz);
        // A bin the sphere does not reach is not visited: its value is 0, where the closed
        // form gives 0 to round-off.
        if (f.at("packing_fraction")(iz, iu) == 0.0)
          ASSERT_NEAR(expected, 0.0, 1e-15) << trial << ": bin " << iz << " " << iu;
        else
          ASSERT_EQ(f.at("packing_fraction")(iz, iu), expected) << trial << ": bin " << iz << " " << iu;
      }
  }
  omp_set_num_threads(threads_before);
}

TEST(CoarseGrain, BallWithinRadiusOnTheAxisIsExact) {
  // A ball centred on the axis: its section within e is pi min(e^2, rho^2), integrable in
  // closed form. ball_within_radius takes the quadrature's path for every e < R here.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double R = 0.2 + 0.6 * unit(rng), zc = 2.0 * unit(rng), e = 1.2 * R * unit(rng);
    const double z0 = zc - 1.2 * R + 1.4 * R * unit(rng), z1 = z0 + 1.4 * R * unit(rng);
    // The slab of the ball between a and b (relative to the centre) within radius e.
    const auto primitive = [&](double w) {  // integral of pi min(e^2, R^2 - w^2) dw from 0 to w
      const double h = e < R ? std::sqrt(R * R - e * e) : 0.0;
      const double sgn = w < 0 ? -1.0 : 1.0, aw = std::min(std::fabs(w), R);
      const double inner = std::min(aw, h);
      double v = std::numbers::pi * e * e * inner;
      if (aw > h) v += std::numbers::pi * (R * R * (aw - h) - (aw * aw * aw - h * h * h) / 3.0);
      return sgn * v;
    };
    const double expected = primitive(z1 - zc) - primitive(z0 - zc);
    EXPECT_NEAR(ball_within_radius(0.0, zc, R, e, z0, z1), expected, 1e-12 * R * R * R) << trial;
  }
}

TEST(CoarseGrain, BallWithinRadiusMatchesAPolarIntegration) {
  // Off the axis: against a direct integration of the ball's indicator in (z, r, phi), as
  // sum over z and r of 2 r * (the angle of the circle of radius r inside the section),
  // with the midpoint rule on a fine grid (an independent, slowly converging reference).
  const struct {
    double u, zc, R, e, z0, z1;
  } cases[] = {{1.3, 1.1, 0.5, 1.2, 0.7, 1.4}, {0.3, 0.0, 0.5, 0.4, -1.0, 1.0}, {2.0, 0.5, 0.45, 2.1, 0.3, 0.9},
               {0.2, 0.0, 0.5, 0.15, -0.2, 0.4}};
  for (const auto& c : cases) {
    const int nz = 800, nr = 800;
    double reference = 0.0;
    const double lo = std::max(c.z0, c.zc - c.R), hi = std::min(c.z1, c.zc + c.R);
    for (int i = 0; i < nz; ++i) {
      const double z = lo + (hi - lo) * (i + 0.5) / nz;
      const double rho2 = c.R * c.R - (z - c.zc) * (z - c.zc);
      if (rho2 <= 0) continue;
      for (int j = 0; j < nr; ++j) {
        const double r = c.e * (j + 0.5) / nr;
        // The circle of radius r about the axis inside the disc of radius rho about (u, 0).
        const double cosine = (r * r + c.u * c.u - rho2) / (2.0 * r * c.u);
        const double angle = cosine <= -1.0 ? std::numbers::pi : cosine >= 1.0 ? 0.0 : std::acos(cosine);
        reference += 2.0 * angle * r * (c.e / nr) * ((hi - lo) / nz);
      }
    }
    const double v = ball_within_radius(c.u, c.zc, c.R, c.e, c.z0, c.z1);
    EXPECT_NEAR(v, reference, 2e-4 * reference) << c.u << " " << c.e;
    EXPECT_GT(v, 0.0);
  }
}

TEST(CoarseGrain, BallWithinRadiusIsContinuousWhereItsFormChanges) {
  // Past u + R the slice is taken in closed form, below u - R it is zero: the quadrature
  // must meet both there.
  const double u = 1.3, zc = 1.1, R = 0.5;
  for (const auto& [z0, z1] : {std::pair{-1e300, 1e300}, std::pair{0.9, 1.3}, std::pair{1.2, 2.0}}) {
    const double outside = ball_within_radius(u, zc, R, u + R + 1e-9, z0, z1);
    const double inside = ball_within_radius(u, zc, R, u + R - 1e-9, z0, z1);
    EXPECT_NEAR(inside, outside, 1e-9 * R * R * R) << z0;
    EXPECT_NEAR(ball_within_radius(u, zc, R, u - R + 1e-9, z0, z1), 0.0, 1e-9 * R * R * R) << z0;
    EXPECT_EQ(ball_within_radius(u, zc, R, u - R - 1e-9, z0, z1), 0.0);
  }
  EXPECT_NEAR(ball_within_radius(u, zc, R, 1e300, -1e300, 1e300), 4.0 / 3.0 * std::numbers::pi * R * R * R, 1e-15);
}

TEST(CoarseGrain, BallWithinRadiusConvergesOffTheAxis) {
  // Off the axis, with the kinks of the section area inside the slab (|u - e| < R or
  // u + e < R): against itself on the slab split into 256 panels, where each panel's
  // quadrature error is far smaller. A kink left out costs ~1e-5 R^3; the measured worst
  // case of the quadrature (a kink near a pole) is 8e-8 R^3.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double R = 0.3 + 0.3 * unit(rng);
    const double u = trial % 4 == 0 ? R * unit(rng) : 3.0 * unit(rng);  // a quarter across the axis
    const double e = std::max(1e-3, u + R * (2.0 * unit(rng) - 1.0));
    const double zc = 1.0, z0 = zc - 1.2 * R + 1.2 * R * unit(rng), z1 = z0 + 1.2 * R * unit(rng);
    const double v = ball_within_radius(u, zc, R, e, z0, z1);
    double refined = 0.0;
    for (int k = 0; k < 256; ++k)
      refined += ball_within_radius(u, zc, R, e, z0 + (z1 - z0) * k / 256.0, z0 + (z1 - z0) * (k + 1) / 256.0);
    worst = std::max(worst, std::fabs(v - refined) / (R * R * R));
  }
  EXPECT_LT(worst, 2e-7);
}

TEST(CoarseGrain, HydrostaticsOfASettledLayer) {
  // A box periodic in x and y on a rough floor: sigma_zz(z) = int_z^H rho_s phi g dz'.
  SystemConfig c;
  c.law = {2.0e4, 2.0e4 * 2.0 / 7.0, 12.56, 0.0, 0.5, 1.0};
  c.dt = 2.5e-4;
  c.skin = 0.3;
  c.domain.periodic_x = true, c.domain.lx = 8.0;
  c.domain.periodic_y = true, c.domain.ly = 8.0;
  c.domain.lo[2] = -2, c.domain.hi[2] = 40;
  System s(c);
  auto& P = s.particles();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> jit(-0.1, 0.1), u(-1, 1);
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) P.add(i + 0.5, j + 0.5, jit(rng), 0.5, 1.0, 1);
  s.walls().resize(2);
  int n = 0;
  for (int k = 0; k < 9; ++k)
    for (int i = 0; i < 7; ++i)
      for (int j = 0; j < 7; ++j, ++n) {
        const auto id = P.add(i * 8.0 / 7 + 0.5 + 0.02 * u(rng), j * 8.0 / 7 + 0.5 + 0.02 * u(rng),
                              1.15 + 1.1 * k, 0.5, 1.0, 0);
        (void)id;
      }
  s.setup();
  s.set_damping(1.0);
  for (int t = 0; t < 80000; ++t) {
    s.step();
    if (t % 1000 == 0 && t > 20000 && s.kinetic_energy_per_grain() < 1e-6) break;
  }
  // A few surface grains may still roll (the law has no rolling resistance); the pile's
  // accelerations are far below g all the same.
  ASSERT_LT(s.kinetic_energy_per_grain(), 1e-4);
  s.set_damping(0.0);

  Axis ax{0.0, 1.0, 8}, az{0.0, 0.9, 20};
  CoarseGrainer grainer(GeometryType::linear, ax, az, 8.0, KernelType::heaviside, 0.9);
  std::vector<GrainPoint> grains;
  std::vector<ContactSegment> contacts;
  for (int t = 0; t < 4000; ++t) {
    s.step();
    if (t % 200 == 0) {
      collect_sample(s, grains, contacts);
      grainer.add_sample(grains, contacts);
    }
  }
  const auto f = grainer.fields();
  const double rho_s = 6.0 / std::numbers::pi;
  std::vector<double> phi(az.n, 0.0), szz(az.n, 0.0);
  for (std::size_t iz = 0; iz < az.n; ++iz)
    for (std::size_t ix = 0; ix < ax.n; ++ix) {
      phi[iz] += f.at("packing_fraction")(iz, ix) / static_cast<double>(ax.n);
      szz[iz] += (f.at("stress_contact")(iz, ix, 2) + f.at("stress_kinetic")(iz, ix, 2)) / static_cast<double>(ax.n);
    }
  // Weight above each bin's centre, integrated over the bins (midpoint for its own half).
  std::size_t top = 0;
  for (std::size_t iz = 0; iz < az.n; ++iz)
    if (phi[iz] > 0.3) top = iz;
  int checked = 0;
  for (std::size_t iz = 2; iz + 2 <= top; ++iz) {
    double w = 0.5 * phi[iz] * az.spacing;
    for (std::size_t k = iz + 1; k < az.n; ++k) w += phi[k] * az.spacing;
    w *= rho_s;
    EXPECT_NEAR(szz[iz] / w, 1.0, 0.02) << "z = " << az.centre(iz);
    std::cout << "z " << az.centre(iz) << "  sigma_zz " << szz[iz] << "  weight above " << w << "\n";
    ++checked;
  }
  EXPECT_GE(checked, 3);
}

TEST(CoarseGrain, RealPileBinSumsAndNearSymmetryAtRest) {
  // A settled ci pile (wall contacts, pairs across the periodic boundary): the bin sums
  // equal the pair sums, and the raw contact tensor is symmetric up to the lever-arm
  // convention of the law (torques act at R_i, not at R_i - delta/2, as in LAMMPS): its
  // antisymmetric part is bounded by delta_max sum |f_t|, i.e. of order delta/d.
  auto p = sfs::parse_preset(sfs::load_preset_json("ci", {}));
  System s = build_cell(p);
  SimulationSummary summary;
  settle(s, p, summary);
  std::vector<GrainPoint> grains;
  std::vector<ContactSegment> contacts;
  collect_sample(s, grains, contacts);
  ASSERT_GT(contacts.size(), grains.size());
  auto grainer = CoarseGrainer::for_preset(p, pile_top(s) + 1.0);
  grainer.add_sample(grains, contacts);
  const auto f = grainer.fields();
  const auto bins = bin_total(grainer, f, "stress_contact");
  const auto pairs = pair_total(contacts);
  for (int q = 0; q < 6; ++q) EXPECT_NEAR(bins[q], pairs[q], 1e-10 * std::fabs(pairs[2])) << q;
  double asym[3] = {0, 0, 0}, bound = 0, trace = 0;
  for (const auto& c : contacts) {
    const double d[3] = {c.a[0] - c.b[0], c.a[1] - c.b[1], c.a[2] - c.b[2]};
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const double fn = (c.f[0] * d[0] + c.f[1] * d[1] + c.f[2] * d[2]) / len;
    const double ft[3] = {c.f[0] - fn * d[0] / len, c.f[1] - fn * d[1] / len, c.f[2] - fn * d[2] / len};
    asym[0] += d[1] * c.f[2] - d[2] * c.f[1];
    asym[1] += d[2] * c.f[0] - d[0] * c.f[2];
    asym[2] += d[0] * c.f[1] - d[1] * c.f[0];
    bound += s.last_stats().max_overlap * std::sqrt(ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2]);
    trace += c.f[0] * d[0] + c.f[1] * d[1] + c.f[2] * d[2];
  }
  // The residual torques of grains still creeping add to the bound.
  double torque = 0;
  const auto& P = s.particles();
  for (std::size_t i = 0; i < P.size(); ++i)
    if (P.part[i] == 0) torque += std::sqrt(P.tx[i] * P.tx[i] + P.ty[i] * P.ty[i] + P.tz[i] * P.tz[i]);
  for (int c = 0; c < 3; ++c) EXPECT_LE(std::fabs(asym[c]), bound + torque) << c;
  EXPECT_LT(bound + torque, 0.02 * trace);  // the bound itself is small: near-symmetric
}

TEST(CoarseGrain, TimeBlocksSplitTheWindowAndSumToIt) {
  // 10 samples in 4 blocks: samples 0-2, 3-4, 5-7, 8-9 (floor(i K / N)). Each block's
  // contact stress is its own samples' mean, and the window's is the mean over all.
  Axis u{-4.5, 0.9, 10}, z{0.0, 0.9, 8};
  CoarseGrainer grainer(GeometryType::linear, u, z, 6.0, KernelType::heaviside, 0.9, BlockPlan{10, 4});
  std::vector<std::array<double, 6>> totals;
  for (int i = 0; i < 10; ++i) {
    const auto segs = random_segments(30, 4.0, false, 100 + static_cast<unsigned>(i));
    totals.push_back(pair_total(segs));
    grainer.add_sample({}, segs, 0.5 * i);
  }
  const auto f = grainer.fields();
  ASSERT_EQ(f.blocks.size(), 4u);
  const std::int64_t counts[4] = {3, 2, 3, 2};
  int first = 0;
  for (std::size_t b = 0; b < 4; ++b) {
    EXPECT_EQ(f.blocks[b].samples, counts[b]) << b;
    EXPECT_EQ(f.blocks[b].t_start, 0.5 * first) << b;
    EXPECT_EQ(f.blocks[b].t_end, 0.5 * static_cast<double>(first + counts[b] - 1)) << b;
    // The block's bin sums are its samples' pair sums.
    sfs::Fields one;
    one.samples = f.blocks[b].samples;
    one.arrays = f.blocks[b].arrays;
    const auto bins = bin_total(grainer, one, "stress_contact");
    std::array<double, 6> want{};
    for (int i = first; i < first + counts[b]; ++i)
      for (int q = 0; q < 6; ++q) want[q] += totals[static_cast<std::size_t>(i)][q];
    for (int q = 0; q < 6; ++q) EXPECT_NEAR(bins[q], want[q], 1e-12 * (1 + std::fabs(want[q]))) << b << " " << q;
    first += static_cast<int>(counts[b]);
  }
  // The window is the sample-weighted mean of its blocks.
  const auto& w = f.at("stress_contact").values();
  for (std::size_t n = 0; n < w.size(); ++n) {
    double m = 0;
    for (const auto& b : f.blocks) m += b.at("stress_contact").values()[n] * static_cast<double>(b.samples);
    EXPECT_NEAR(w[n], m / 10.0, 1e-12 * (1 + std::fabs(w[n])));
  }
}

TEST(CoarseGrain, CheckpointKeepsTheBlocks) {
  Axis u{-4.5, 0.9, 10}, z{0.0, 0.9, 8};
  CoarseGrainer a(GeometryType::linear, u, z, 6.0, KernelType::heaviside, 0.9, BlockPlan{6, 3});
  CoarseGrainer b(GeometryType::linear, u, z, 6.0, KernelType::heaviside, 0.9, BlockPlan{6, 3});
  for (int i = 0; i < 6; ++i) {
    const auto segs = random_segments(20, 4.0, false, 7 + static_cast<unsigned>(i));
    a.add_sample({}, segs, i);
    if (i == 2) b.restore_state(a.save_state());  // b continues from a's state after 3 samples
    if (i > 2) b.add_sample({}, segs, i);
  }
  const auto fa = a.fields(), fb = b.fields();
  ASSERT_EQ(fb.blocks.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(fa.blocks[k].samples, fb.blocks[k].samples);
    EXPECT_EQ(fa.blocks[k].t_start, fb.blocks[k].t_start);
    EXPECT_EQ(fa.blocks[k].at("stress_contact").values(), fb.blocks[k].at("stress_contact").values());
  }
  EXPECT_EQ(fa.at("stress_contact").values(), fb.at("stress_contact").values());
  // A sampler state of another block count is refused.
  CoarseGrainer c(GeometryType::linear, u, z, 6.0, KernelType::heaviside, 0.9, BlockPlan{6, 2});
  EXPECT_THROW(c.restore_state(a.save_state()), sfs::RuntimeError);
}

TEST(CoarseGrain, FlatWallContactsEnterTheStress) {
  // With flat side walls, a grain's contact with a plane is a branch from its centre to the
  // plane: the bin sums of the contact stress equal the virial of all contacts, planes
  // included, and the planes' part is the (negative) horizontal push the pile exerts.
  auto p = sfs::parse_preset(sfs::load_preset_json("ci", {"geometry.side_walls=flat"}));
  System s = build_cell(p);
  SimulationSummary summary;
  settle(s, p, summary);
  std::vector<GrainPoint> grains;
  std::vector<ContactSegment> contacts;
  collect_sample(s, grains, contacts);
  ASSERT_FALSE(s.plane_contacts().empty());
  double plane_xx = 0;
  for (const auto& c : s.plane_contacts()) {
    const auto& w = s.planes()[c.plane];
    plane_xx += c.f[0] * (s.particles().x[c.grain] - w.position);
  }
  EXPECT_GT(plane_xx, 0.0);  // compression positive: the wall pushes each grain away from it
  auto grainer = CoarseGrainer::for_preset(p, pile_top(s) + 1.0);
  grainer.add_sample(grains, contacts);
  const auto bins = bin_total(grainer, grainer.fields(), "stress_contact");
  const auto pairs = pair_total(contacts);
  for (int q = 0; q < 6; ++q) EXPECT_NEAR(bins[q], pairs[q], 1e-10 * std::fabs(pairs[2])) << q;
  // The planes' segments (the last ones) hold exactly the planes' virial.
  const std::vector<ContactSegment> planes(contacts.end() - static_cast<std::ptrdiff_t>(s.plane_contacts().size()), contacts.end());
  EXPECT_NEAR(pair_total(planes)[0], plane_xx, 1e-12 * plane_xx);
}

TEST(CoarseGrain, AnyThreadCountGivesTheSameBits) {
  // The sampler runs in parallel by rows of bins; each bin still sums its terms in item
  // order, so 1, 2 and 3 threads give the same bits for every kernel.
  auto p = sfs::parse_preset(sfs::load_preset_json("ci", {}));
  System s = build_cell(p);
  SimulationSummary summary;
  settle(s, p, summary);  // a pile: contacts with each other and with the walls
  std::vector<GrainPoint> grains;
  std::vector<ContactSegment> contacts;
  collect_sample(s, grains, contacts);
  ASSERT_GT(contacts.size(), grains.size());
  // collect_sample too fills its vectors in parallel: element for element the same, also
  // with flat side walls (their contacts appended after the pairs').
  for (const char* walls : {"glued", "flat"}) {
    auto pw = sfs::parse_preset(sfs::load_preset_json("ci", {std::string("geometry.side_walls=") + walls}));
    System sw = build_cell(pw);
    SimulationSummary sum_w;
    settle(sw, pw, sum_w);
    std::vector<GrainPoint> g1;
    std::vector<ContactSegment> c1;
    const int before = omp_get_max_threads();
    omp_set_num_threads(1);
    collect_sample(sw, g1, c1);
    omp_set_num_threads(before);
    if (std::string(walls) == "flat") {
      ASSERT_FALSE(sw.plane_contacts().empty());
    }
    for (int threads : {2, 3}) {
      omp_set_num_threads(threads);
      std::vector<GrainPoint> g2(3);  // kept vectors of another size, as between samples
      std::vector<ContactSegment> c2(c1.size() + 5);
      collect_sample(sw, g2, c2);
      omp_set_num_threads(before);
      ASSERT_EQ(g2.size(), g1.size());
      ASSERT_EQ(c2.size(), c1.size());
      EXPECT_EQ(std::memcmp(g2.data(), g1.data(), g1.size() * sizeof(GrainPoint)), 0) << threads << " threads, " << walls;
      EXPECT_EQ(std::memcmp(c2.data(), c1.data(), c1.size() * sizeof(ContactSegment)), 0) << threads << " threads, " << walls;
    }
  }
  for (const auto kernel : {KernelType::heaviside, KernelType::lucy, KernelType::gaussian}) {
    std::vector<sfs::Fields> out;
    for (int threads : {1, 2, 3}) {
      const int before = omp_get_max_threads();
      omp_set_num_threads(threads);
      p.sampling.kernel = kernel;
      auto grainer = CoarseGrainer::for_preset(p, pile_top(s) + 1.0);
      // The first sample splits the rows evenly, the later ones by the last one's work.
      grainer.add_sample(grains, contacts);
      grainer.add_sample(grains, contacts);
      grainer.add_sample(grains, contacts);
      out.push_back(grainer.fields());
      omp_set_num_threads(before);
    }
    for (std::size_t t = 1; t < out.size(); ++t)
      for (const auto& [name, a] : out[0].arrays) {
        const auto& b = out[t].at(name).values();
        ASSERT_EQ(a.values().size(), b.size());
        EXPECT_EQ(std::memcmp(a.values().data(), b.data(), b.size() * sizeof(double)), 0) << name << " with " << t + 1 << " threads";
      }
  }
}

TEST(RowBalance, BordersFollowTheRowsWork) {
  sfs::cg::RowBalance balance(10);
  EXPECT_EQ(balance.borders(2), (std::vector<std::size_t>{0, 5, 10}));  // even before a tally
  // All the work in rows 0-3: one grain per row, and three contacts in row 0.
  std::vector<sfs::cg::RowBalance::Tally> tallies(2);
  tallies[0].start(0, 5), tallies[1].start(5, 10);
  for (std::size_t r = 0; r < 4; ++r) tallies[0].count_grain(r);
  for (int k = 0; k < 3; ++k) tallies[0].count_contact(0);
  tallies[0].grain_seconds = 4e-3, tallies[0].contact_seconds = 3e-3 / 2.0;
  balance.update(tallies);
  // A grain 1 ms, a contact 0.5 ms: row 0 holds 2.5 ms, rows 1-3 1 ms each, 5.5 ms in all.
  // The border nearest half of it is row 1's (2.5 ms below it; row 2's has 3.5 ms).
  EXPECT_EQ(balance.borders(2), (std::vector<std::size_t>{0, 1, 10}));
  // Thirds: 1.83 ms and 3.67 ms, nearest the borders of rows 1 (2.5 ms) and 2 (3.5 ms).
  EXPECT_EQ(balance.borders(3), (std::vector<std::size_t>{0, 1, 2, 10}));
  // Two rows holding nearly all the work still leave every thread a row of its own: an empty
  // range would meet the items that span it.
  std::vector<sfs::cg::RowBalance::Tally> heavy(1);
  heavy[0].start(0, 10);
  for (std::size_t r = 0; r < 10; ++r)
    for (int k = 0; k < (r < 2 ? 10 : 1); ++k) heavy[0].count_grain(r);
  heavy[0].grain_seconds = 1.0;
  balance.update(heavy);
  EXPECT_EQ(balance.borders(4), (std::vector<std::size_t>{0, 1, 2, 3, 10}));
  EXPECT_EQ(balance.borders(10), (std::vector<std::size_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
  EXPECT_EQ(balance.borders(12).size(), 13u);  // more threads than rows: even, some empty
}

TEST(CoarseGrain, SamplingAStepThatKeptNoContactForcesIsAnError) {
  // Checked before the threads share the pairs: a throw inside them would end the program.
  auto p = sfs::parse_preset(sfs::load_preset_json("ci", {}));
  System s = build_cell(p);
  SimulationSummary summary;
  settle(s, p, summary);
  s.keep_contact_forces(false);
  s.step();
  std::vector<GrainPoint> grains;
  std::vector<ContactSegment> contacts;
  EXPECT_THROW(collect_sample(s, grains, contacts), std::logic_error);
  s.keep_contact_forces(true);
  s.step();
  EXPECT_NO_THROW(collect_sample(s, grains, contacts));
  EXPECT_FALSE(contacts.empty());
}
