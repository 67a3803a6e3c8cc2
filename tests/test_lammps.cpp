// Against LAMMPS (Debian's lmp, gran/hertz/history + fix nve/sphere + fix freeze/move):
// a dense, sheared split-bottom packing with wall grains and contacts at the Coulomb
// cap, run for a few hundred steps in both engines from the same state.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "core/preset.hpp"
#include "lammps/export.hpp"
#include "lammps_runner.hpp"
#include "sim/full_cell.hpp"
#include "sim/cell_builder.hpp"
#include "sim/preset_checks.hpp"
#include "test_util.hpp"

namespace {

using sfs::sim::System;

/// A ci-preset cell poured, quenched into a pile, then sheared for a while.
System sheared_pile(const sfs::Preset& p) {
  System s = sfs::sim::build_cell(p);
  s.setup();
  for (int n = 0; n < static_cast<int>(3.0 / p.integration.dt); ++n) s.step();  // fall
  s.set_damping(2.0);
  for (int n = 0; n < static_cast<int>(2.0 / p.integration.dt); ++n) s.step();  // quench
  s.set_damping(0.0);
  s.reset_time();
  sfs::sim::set_driving(s, p);
  s.setup();
  for (int n = 0; n < static_cast<int>(1.0 / p.integration.dt); ++n) s.step();
  return s;
}

/// A fresh System with the same grains and walls (history starts at zero, as in LAMMPS).
System restart_from(const System& s, const sfs::Preset& p) {
  System fresh(s.config());
  fresh.particles() = s.particles();
  fresh.reset_time();
  sfs::sim::set_driving(fresh, p);
  return fresh;
}

}  // namespace

struct LammpsCase {
  const char* name;
  std::vector<std::string> overrides;
};

class Lammps : public ::testing::TestWithParam<LammpsCase> {};

TEST_P(Lammps, ShearedPackingMatchesToRoundOff) {
  if (!sfs::test::have_lammps()) GTEST_SKIP() << "lmp (Debian package lammps) not installed";
  const auto p = sfs::sim::validated_preset(sfs::load_preset_json("ci", GetParam().overrides));
  const System pile = sheared_pile(p);
  System ours = restart_from(pile, p);
  sfs::test::TempDir dir;
  std::string err;
  constexpr std::int64_t steps = 300;
  const auto ref = sfs::test::run_lammps(ours, dir.path(), steps, &err);
  ASSERT_FALSE(ref.empty()) << err;

  ours.setup();
  std::int64_t sliding = 0;
  for (std::int64_t n = 0; n < steps; ++n) {
    ours.step();
    sliding = std::max(sliding, ours.last_stats().sliding);
  }
  EXPECT_GT(sliding, 0) << "no contact reached the Coulomb cap: the test would not cover it";
  EXPECT_GT(ours.last_stats().contacts, static_cast<std::int64_t>(ours.free_grains()));

  const auto& P = ours.particles();
  double dx = 0, dv = 0, dw = 0, df = 0, dt = 0, fscale = 0, wscale = 0;
  std::size_t matched = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    auto it = ref.find(P.id[i]);
    ASSERT_NE(it, ref.end()) << "LAMMPS lost grain " << P.id[i];
    const auto& a = it->second;
    double ddy = P.y[i] - a.x[1];
    ddy -= ours.domain().ly * std::round(ddy / ours.domain().ly);
    dx = std::max({dx, std::fabs(P.x[i] - a.x[0]), std::fabs(ddy), std::fabs(P.z[i] - a.x[2])});
    if (P.part[i] != 0) continue;  // fix freeze zeroes wall forces in LAMMPS's output
    ++matched;
    dv = std::max({dv, std::fabs(P.vx[i] - a.v[0]), std::fabs(P.vy[i] - a.v[1]), std::fabs(P.vz[i] - a.v[2])});
    dw = std::max({dw, std::fabs(P.wx[i] - a.w[0]), std::fabs(P.wy[i] - a.w[1]), std::fabs(P.wz[i] - a.w[2])});
    df = std::max({df, std::fabs(P.fx[i] - a.f[0]), std::fabs(P.fy[i] - a.f[1]), std::fabs(P.fz[i] - a.f[2])});
    dt = std::max({dt, std::fabs(P.tx[i] - a.t[0]), std::fabs(P.ty[i] - a.t[1]), std::fabs(P.tz[i] - a.t[2])});
    fscale = std::max({fscale, std::fabs(a.f[0]), std::fabs(a.f[1]), std::fabs(a.f[2])});
    wscale = std::max({wscale, std::fabs(a.w[0]), std::fabs(a.w[1]), std::fabs(a.w[2])});
  }
  EXPECT_EQ(matched, ours.free_grains());
  std::cout << "max |diff| after " << steps << " steps: x " << dx << "  v " << dv << "  omega " << dw
            << "  f " << df << " (max |f| " << fscale << ")  torque " << dt << "\n";
  // Tolerances: the two engines differ only in summation order and periodic-image
  // arithmetic (one ulp per operation); through the contact network that grows to
  // ~1e-15 in x, ~1e-13 in v and omega, ~1e-13 |f| in forces and torques after 300
  // steps (measured). The bounds are 100x that: a wrong sign, factor or lever arm
  // anywhere gives differences of order 1e-4 or more.
  EXPECT_LT(dx, 1e-12);
  EXPECT_LT(dv, 1e-10);
  EXPECT_LT(dw, 1e-10);
  EXPECT_LT(df, 1e-10 * fscale);
  EXPECT_LT(dt, 1e-10 * fscale);
}

INSTANTIATE_TEST_SUITE_P(
    Cells, Lammps,
    ::testing::Values(
        LammpsCase{"linear", {}},
        LammpsCase{"cylindrical_polydisperse",
                   {"geometry.type=cylindrical", "geometry.cylindrical.split_radius=4",
                    "geometry.cylindrical.outer_radius=6.5", "geometry.grains=500",
                    "geometry.box_height=14", "material.polydispersity=0.15", "driving.omega=0.1"}},
        LammpsCase{"linear_tangential_damping", {"material.gamma_t=5", "material.kt_over_kn=0.4"}}),
    [](const ::testing::TestParamInfo<LammpsCase>& param_info) { return std::string(param_info.param.name); });

TEST(LammpsPlaneWall, GrainsOnASlidingFlatFloorMatch) {
  if (!sfs::test::have_lammps()) GTEST_SKIP() << "lmp (Debian package lammps) not installed";
  // A box periodic in x and y on a flat floor that slides along x (LAMMPS fix wall/gran
  // hertz/history zplane ... shear x V): grains poured, then both engines run 300 steps.
  sfs::sim::SystemConfig c;
  c.law = {2.0e4, 2.0e4 * 2.0 / 7.0, 12.56, 0.0, 0.5, 1.0};
  c.dt = 2.5e-4;
  c.skin = 0.3;
  c.sort_every = 0;
  c.domain.periodic_x = true, c.domain.lx = 6.0;
  c.domain.periodic_y = true, c.domain.ly = 6.0;
  c.domain.lo[2] = -1.0, c.domain.hi[2] = 30.0;
  System pile(c);
  auto& P = pile.particles();
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j) {
        const auto n = P.add(i * 1.2 + 0.6 + 0.05 * u(rng), j * 1.2 + 0.6 + 0.05 * u(rng), 0.7 + 1.15 * k,
                             0.5 * (1.0 + 0.1 * u(rng)), 1.0, 0);
        P.vx[n] = 0.2 * u(rng), P.vy[n] = 0.2 * u(rng);
      }
  sfs::sim::PlaneWall floor;
  floor.name = "floor", floor.axis = 2, floor.position = 0.0, floor.side = 1, floor.velocity[0] = 0.3;
  pile.planes().push_back(floor);
  pile.setup();
  for (int n = 0; n < 8000; ++n) pile.step();  // 2 t0: the grains land and are dragged along

  System ours(c);
  ours.particles() = pile.particles();
  ours.planes() = pile.planes();
  ours.reset_time();
  sfs::test::TempDir dir;
  std::string err;
  const auto ref = sfs::test::run_lammps(ours, dir.path(), 300, &err);
  ASSERT_FALSE(ref.empty()) << err;
  ours.setup();
  std::int64_t sliding = 0;
  for (int n = 0; n < 300; ++n) {
    ours.step();
    sliding = std::max(sliding, ours.last_stats().sliding);
  }
  EXPECT_GT(sliding, 0);
  const auto d = ours.diagnostics();
  ASSERT_EQ(d.plane_force.size(), 1u);
  EXPECT_LT(d.plane_force[0].z, -10.0);  // the floor carries the grains
  double dv = 0, df = 0, fscale = 0;
  for (std::size_t i = 0; i < ours.particles().size(); ++i) {
    const auto& a = ref.at(ours.particles().id[i]);
    const auto& Q = ours.particles();
    dv = std::max({dv, std::fabs(Q.vx[i] - a.v[0]), std::fabs(Q.vy[i] - a.v[1]), std::fabs(Q.vz[i] - a.v[2]),
                   std::fabs(Q.wx[i] - a.w[0]), std::fabs(Q.wy[i] - a.w[1]), std::fabs(Q.wz[i] - a.w[2])});
    df = std::max({df, std::fabs(Q.fx[i] - a.f[0]), std::fabs(Q.fy[i] - a.f[1]), std::fabs(Q.fz[i] - a.f[2])});
    fscale = std::max(fscale, std::fabs(a.f[2]));
  }
  std::cout << "plane wall: max |diff| v, omega " << dv << "  f " << df << " (max |f| " << fscale << ")\n";
  EXPECT_LT(dv, 1e-10);
  EXPECT_LT(df, 1e-10 * fscale);
}

TEST(LammpsSector, SectorCellMatchesLammpsOnItsFullCell) {
  if (!sfs::test::have_lammps()) GTEST_SKIP() << "lmp (Debian package lammps) not installed";
  // A quarter sector of a cylinder with an inner wall, settled and sheared in the engine, then
  // run on from the same state (springs relaxed) by the engine as the sector and by LAMMPS as
  // its full cell, the sector and its three turned copies (sim/full_cell.hpp), which has no
  // seam: every grain of the sector must follow its copy-0 twin in LAMMPS, turned by the folds
  // it took through the faces, to round-off.
  const auto p = sfs::sim::validated_preset(sfs::load_preset_json(
      "ci", {"geometry.type=cylindrical", "geometry.cylindrical.split_radius=5", "geometry.cylindrical.outer_radius=7.5",
             "geometry.cylindrical.sector=90", "geometry.cylindrical.inner_radius=2.5", "geometry.grains=300",
             "geometry.box_height=24", "driving.omega=0.6", "integration.sort_every=200"}));
  const System pile = sheared_pile(p);
  System ours = restart_from(pile, p);
  System full(sfs::sim::system_config(sfs::lammps::exported_preset(p)));
  full.particles() = sfs::sim::full_cell_of(ours.particles(), ours.domain().sector);
  full.walls() = ours.walls();
  ASSERT_EQ(full.free_grains(), 4 * ours.free_grains());
  sfs::test::TempDir dir;
  std::string err;
  constexpr std::int64_t steps = 2500;  // the disc turns 0.375 rad: its grains cross the seam
  const auto ref = sfs::test::run_lammps(full, dir.path(), steps, &err);
  ASSERT_FALSE(ref.empty()) << err;

  ours.setup();
  std::int64_t sliding = 0, seam = 0;
  for (std::int64_t n = 0; n < steps; ++n) {
    ours.step();
    sliding = std::max(sliding, ours.last_stats().sliding);
    seam = std::max<std::int64_t>(seam, static_cast<std::int64_t>(ours.neighbors().seam.size()));
  }
  EXPECT_GT(sliding, 0) << "no contact reached the Coulomb cap: the test would not cover it";
  EXPECT_GT(seam, 20) << "pairs across the seam";

  const auto& P = ours.particles();
  const double angle = ours.domain().sector.angle();
  double dx = 0, dv = 0, dw = 0, df = 0, dt = 0, fscale = 0;
  int folded = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    auto it = ref.find(P.id[i]);
    ASSERT_NE(it, ref.end()) << "LAMMPS lost grain " << P.id[i];
    const auto& a = it->second;
    // The sector angles by which this grain's folds turned it away from its twin.
    const int m = static_cast<int>(std::lround((std::atan2(a.x[1], a.x[0]) - std::atan2(P.y[i], P.x[i])) / angle));
    folded += m % 4 != 0;
    double v[5][3] = {{P.x[i], P.y[i], P.z[i]}, {P.vx[i], P.vy[i], P.vz[i]}, {P.wx[i], P.wy[i], P.wz[i]},
                      {P.fx[i], P.fy[i], P.fz[i]}, {P.tx[i], P.ty[i], P.tz[i]}};
    for (auto& q : v) ours.domain().sector.rotation(m).apply(q);
    dx = std::max({dx, std::fabs(v[0][0] - a.x[0]), std::fabs(v[0][1] - a.x[1]), std::fabs(v[0][2] - a.x[2])});
    if (P.part[i] != 0) continue;  // fix freeze zeroes wall forces in LAMMPS's output
    for (int c = 0; c < 3; ++c) {
      dv = std::max(dv, std::fabs(v[1][c] - a.v[c]));
      dw = std::max(dw, std::fabs(v[2][c] - a.w[c]));
      df = std::max(df, std::fabs(v[3][c] - a.f[c]));
      dt = std::max(dt, std::fabs(v[4][c] - a.t[c]));
      fscale = std::max(fscale, std::fabs(a.f[c]));
    }
  }
  std::cout << "sector against its full cell in LAMMPS after " << steps << " steps: x " << dx << "  v " << dv << "  omega "
            << dw << "  f " << df << " (max |f| " << fscale << ")  torque " << dt << "; " << folded
            << " grains folded through a face\n";
  EXPECT_GT(folded, 0) << "no grain crossed the seam: the test would not cover the folds";
  // The interior cross-check's tolerances: over these 2500 steps round-off grows through the
  // sheared contact network to ~1e-12 in x, ~3e-11 in v and omega, ~1e-11 |f| in forces and
  // ~1e-12 |f| in torques (measured); a seam pair turned the wrong way is off by O(1).
  EXPECT_LT(dx, 1e-11);
  EXPECT_LT(dv, 1e-10);
  EXPECT_LT(dw, 1e-10);
  EXPECT_LT(df, 1e-10 * fscale);
  EXPECT_LT(dt, 1e-10 * fscale);
}
