// The contact law alone, against closed forms (no engine): force magnitudes, the
// Coulomb cap, torque signs, and that evaluating never advances history unless asked.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/hertz_mindlin.hpp"

using sfs::sim::ContactInput;
using sfs::sim::HertzMindlin;
using sfs::sim::HertzMindlinParams;

namespace {
HertzMindlinParams paper() { return {2.0e5, 2.0e5 * 2.0 / 7.0, 50.0, 0.0, 0.5, 1.0}; }
}  // namespace

TEST(HertzMindlin, StaticNormalForceIsKnDeltaToTheThreeHalves) {
  HertzMindlin law(paper());
  const double delta = 1e-3;
  ContactInput c{{0, 0, 1.0 - delta}, (1.0 - delta) * (1.0 - delta), {0, 0, 0}, {0, 0, 0}, 0.5, 0.5, 0.5};
  double xi[3] = {0, 0, 0};
  const auto out = law.evaluate(c, xi, 1e-4, true);
  // equal grains: h = sqrt(delta/d), F = k_n delta^{3/2}, pushing i (above) up.
  EXPECT_NEAR(out.f.z, 2.0e5 * std::pow(delta, 1.5), 1e-9);
  EXPECT_NEAR(out.f.x, 0.0, 1e-15);
  EXPECT_NEAR(out.overlap, delta, 1e-15);
}

TEST(HertzMindlin, PolydisperseHertzFactorUsesReff) {
  HertzMindlin law(paper());
  const double ri = 0.7, rj = 0.4, delta = 2e-3;
  const double r = ri + rj - delta;
  ContactInput c{{r, 0, 0}, r * r, {0, 0, 0}, {0, 0, 0}, ri, rj, 0.3};
  double xi[3] = {0, 0, 0};
  const auto out = law.evaluate(c, xi, 1e-4, false);
  const double reff = ri * rj / (ri + rj);
  EXPECT_NEAR(out.f.x, std::sqrt(delta * reff / 0.25) * 2.0e5 * delta, 1e-9);
}

TEST(HertzMindlin, NormalDampingOpposesApproach) {
  HertzMindlin law(paper());
  const double delta = 1e-3, vn = -0.1;  // approaching along z
  ContactInput c{{0, 0, 1.0 - delta}, (1 - delta) * (1 - delta), {0, 0, vn}, {0, 0, 0}, 0.5, 0.5, 0.5};
  double xi[3] = {0, 0, 0};
  const auto out = law.evaluate(c, xi, 1e-4, false);
  const double h = std::sqrt(delta);
  EXPECT_NEAR(out.f.z, h * (2.0e5 * delta - 0.5 * 50.0 * vn), 1e-9);
}

TEST(HertzMindlin, TangentialSpringCappedAtCoulombAndHistoryRescaled) {
  HertzMindlin law(paper());
  const double delta = 1e-3;
  ContactInput c{{0, 0, 1.0 - delta}, (1 - delta) * (1 - delta), {0.5, 0, 0}, {0, 0, 0}, 0.5, 0.5, 0.5};
  double xi[3] = {0, 0, 0};
  const double dt = 1e-4;
  sfs::sim::ContactOutput out{};
  for (int s = 0; s < 200; ++s) out = law.evaluate(c, xi, dt, true);
  const double fn = 2.0e5 * std::pow(delta, 1.5);
  // Sliding: |F_t| = mu |F_n|, opposing the relative motion (+x), and xi gives that force.
  EXPECT_NEAR(out.f.x, -0.5 * fn, 1e-9);
  EXPECT_NEAR(std::sqrt(delta) * (2.0e5 * 2.0 / 7.0) * xi[0], 0.5 * fn, 1e-9);
}

TEST(HertzMindlin, TorqueSignsFollowMinusRnCrossFt) {
  HertzMindlin law(paper());
  const double delta = 1e-3;
  // i above j, i moving +x: F_t on i is -x; n = +z; T_i = -R_i n x F_t = -R_i (z x -x) = +R_i (z x x) = +R_i y.
  ContactInput c{{0, 0, 1.0 - delta}, (1 - delta) * (1 - delta), {1e-3, 0, 0}, {0, 0, 0}, 0.5, 0.5, 0.5};
  double xi[3] = {0, 0, 0};
  const auto out = law.evaluate(c, xi, 1e-4, true);
  ASSERT_LT(out.f.x, 0.0);
  const double torque_i_y = -0.5 * out.tor.y;
  EXPECT_GT(torque_i_y, 0.0);
  EXPECT_NEAR(torque_i_y, -0.5 * out.f.x, 1e-12);  // |T| = R |F_t| for F_t perpendicular to n
}

TEST(HertzMindlin, EvaluatingWithoutUpdateLeavesHistoryAlone) {
  HertzMindlin law(paper());
  ContactInput c{{0.1, 0.2, 0.95}, 0.1 * 0.1 + 0.2 * 0.2 + 0.95 * 0.95, {0.3, -0.1, 0.05}, {0.1, 0.2, 0.3}, 0.5, 0.5, 0.5};
  double xi[3] = {1e-4, -2e-4, 3e-5};
  const double before[3] = {xi[0], xi[1], xi[2]};
  const auto a = law.evaluate(c, xi, 1e-4, false);
  const auto b = law.evaluate(c, xi, 1e-4, false);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(xi[k], before[k]);
  EXPECT_EQ(a.f.x, b.f.x);
  EXPECT_EQ(a.tor.z, b.tor.z);
}

TEST(HertzMindlin, CollisionTimeOfLinearisedLaw) {
  HertzMindlin law(paper());
  const double delta = 1e-3;
  const double w0sq = std::sqrt(delta) * 2.0e5 / 0.5;
  const double beta = 0.5 * std::sqrt(delta) * 50.0;
  EXPECT_NEAR(law.collision_time(1.0, 0.5, delta), M_PI / std::sqrt(w0sq - beta * beta), 1e-12);
}
