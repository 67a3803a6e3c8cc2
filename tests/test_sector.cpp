// The angular periodic boundary of a cylindrical sector (sim/sector.hpp, docs/design.md §17):
// a pair across the seam is the interior pair of its owner and its partner's image, a grain
// carried through the seam keeps its springs and its motion, a sector cell gives the same
// bits on any thread count and through a checkpoint, and presets that cannot work are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <numbers>
#include <omp.h>

#include "core/errors.hpp"
#include "core/preset.hpp"
#include "sim/cell_builder.hpp"
#include "sim/preset_checks.hpp"
#include "sim/sampler.hpp"
#include "sim/system.hpp"
#include "system_compare.hpp"
#include "test_util.hpp"

namespace {

using sfs::sim::Sector;
using sfs::sim::System;
using sfs::test::identical;
using sfs::test::Threads;
using sfs::sim::SystemConfig;
using sfs::sim::WallMotion;

constexpr double pi = std::numbers::pi;

/// Rotates (x, y) of v about the z axis by angle a (a test's own rotation, independent of
/// Sector's tables).
void turn(double a, double& x, double& y) {
  const double c = std::cos(a), s = std::sin(a);
  const double rx = c * x - s * y, ry = s * x + c * y;
  x = rx, y = ry;
}

/// A grain's state to place: position, velocity, angular velocity, radius and its wall part.
struct Grain {
  double x[3], v[3], w[3];
  double radius = 0.5;
  std::uint8_t part = 0;
};
Grain turned(Grain g, double a) {
  turn(a, g.x[0], g.x[1]), turn(a, g.v[0], g.v[1]), turn(a, g.w[0], g.w[1]);
  return g;
}

SystemConfig config(double sector_degrees, double gravity, std::int64_t sort_every = 0) {
  SystemConfig c;
  c.domain.lo[0] = c.domain.lo[1] = -40.0, c.domain.hi[0] = c.domain.hi[1] = 40.0;
  c.domain.lo[2] = -10.0, c.domain.hi[2] = 40.0;
  c.domain.sector = Sector(sector_degrees);
  c.law = {2.0e4, 2.0e4 * 2.0 / 7.0, 0.0, 0.0, 0.5, 1.0};  // no damping: nothing dissipates but sliding
  c.dt = 2.5e-4;
  c.gravity = gravity;
  c.sort_every = sort_every;  // 0: grains keep their indices
  c.max_overlap = 0.2;
  return c;
}

System system_of(const std::vector<Grain>& grains, double sector_degrees, const std::vector<WallMotion>& walls = {},
                 std::int64_t sort_every = 0) {
  System s(config(sector_degrees, 0.0, sort_every));
  auto& p = s.particles();
  const double density = 6.0 / pi;
  for (const Grain& g : grains) {
    const double m = density * pi / 6.0 * 8.0 * g.radius * g.radius * g.radius;
    const auto i = p.add(g.x[0], g.x[1], g.x[2], g.radius, m, g.part);
    p.vx[i] = g.v[0], p.vy[i] = g.v[1], p.vz[i] = g.v[2];
    p.wx[i] = g.w[0], p.wy[i] = g.w[1], p.wz[i] = g.w[2];
  }
  s.reset_time();
  if (!walls.empty()) s.walls() = walls;
  s.setup();
  return s;
}

/// Grain i's position, velocity, angular velocity, force and torque, turned by angle a.
std::array<double, 15> state_of(const System& s, std::size_t i, double a) {
  const auto& p = s.particles();
  std::array<double, 15> q = {p.x[i], p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i],
                              p.fx[i], p.fy[i], p.fz[i], p.tx[i], p.ty[i], p.tz[i]};
  for (int v = 0; v < 5; ++v) turn(a, q[3 * v], q[3 * v + 1]);
  return q;
}

/// Tolerances of the five vectors of state_of (position, velocity, angular velocity, force,
/// torque), relative to each vector's largest component, and a floor for each [its units].
struct Tolerances {
  std::array<double, 5> relative, floor = {0, 0, 0, 0, 0};
};

/// |a - b| within tol of b's scale, component by component, for each of the five vectors.
::testing::AssertionResult close(const std::array<double, 15>& a, const std::array<double, 15>& b, const Tolerances& tol) {
  for (int v = 0; v < 5; ++v) {
    double scale = 0.0;
    for (int c = 0; c < 3; ++c) scale = std::max(scale, std::fabs(b[3 * v + c]));
    for (int c = 0; c < 3; ++c)
      if (std::fabs(a[3 * v + c] - b[3 * v + c]) > std::max(tol.relative[v] * scale, tol.floor[v]))
        return ::testing::AssertionFailure() << "vector " << v << " component " << c << ": " << a[3 * v + c]
                                             << " against " << b[3 * v + c] << " (scale " << scale << ")";
  }
  return ::testing::AssertionSuccess();
}

/// The spring of the pair (i, j) oriented for i, in i's frame, wherever the list holds it.
std::array<double, 3> spring_of(const System& s, std::size_t i, std::size_t j) {
  const auto& nl = s.neighbors();
  const auto h = nl.current_history();
  const std::size_t o = std::min(i, j), q = std::max(i, j);
  const double sign = i == o ? 1.0 : -1.0;
  for (auto k = nl.offset[o]; k < nl.offset[o + 1]; ++k)
    if (nl.partner[k] == q) return {sign * h[3 * k], sign * h[3 * k + 1], sign * h[3 * k + 2]};
  const auto& seam = nl.seam;
  for (std::size_t k = 0; k < seam.size(); ++k)
    if (seam.owner[k] == o && seam.partner[k] == q) {
      std::array<double, 3> xi = {seam.history[3 * k], seam.history[3 * k + 1], seam.history[3 * k + 2]};
      if (i == o) return xi;
      // In the partner's frame, oriented for it: -R(-image) xi.
      s.domain().sector.rotation(-seam.image[k]).apply(xi[0], xi[1]);
      return {-xi[0], -xi[1], -xi[2]};
    }
  return {0.0, 0.0, 0.0};
}

/// The angle by which grain i's stored state in s must turn to be that of the same grain in
/// the reference ref (which stores it turned by `offset` from the true state): the multiple
/// of s's sector angle that its folds amount to, plus offset.
double frame_turn_of(const System& s, std::size_t i, const System& ref, std::size_t i_ref, double offset = 0.0) {
  const auto& p = s.particles();
  const auto& q = ref.particles();
  const double d = std::atan2(q.y[i_ref], q.x[i_ref]) - offset - std::atan2(p.y[i], p.x[i]);
  const double a = s.domain().sector.angle();
  return offset + a * std::round(d / a);
}
double frame_turn(const System& s, const System& ref, std::size_t i, double offset) {
  return frame_turn_of(s, i, ref, i, offset);
}

}  // namespace

TEST(Sector, RotationsAndFoldsBringEveryPointInside) {
  const Sector s(45.0);
  EXPECT_EQ(s.copies(), 8);
  EXPECT_TRUE(s.rotation(0).identity);
  EXPECT_TRUE(s.rotation(8).identity);
  EXPECT_TRUE(s.rotation(-16).identity);
  EXPECT_FALSE(s.rotation(1).identity);
  for (int k = -20; k <= 20; ++k) {
    const double phi = 0.013 + 0.41 * k;  // all round the axis, several times
    double x = 7.0 * std::cos(phi), y = 7.0 * std::sin(phi);
    const int m = s.fold_steps(x, y);
    s.rotation(m).apply(x, y);
    const double back = std::atan2(y, x);
    EXPECT_GE(back, 0.0) << phi;
    EXPECT_LT(back, pi / 4) << phi;
    EXPECT_NEAR(std::hypot(x, y), 7.0, 1e-12);
    EXPECT_LE(std::abs(m), 4);
    EXPECT_EQ(s.fold_steps(x, y), 0);
  }
  // The rule of the inner radius: a grain's two images at least two cutoffs apart.
  const double r = Sector::smallest_interaction_radius(45.0, 1.3);
  EXPECT_NEAR(2.0 * r * std::sin(pi / 8), 2.0 * 1.3, 1e-12);
  EXPECT_EQ(Sector::smallest_interaction_radius(360.0, 1.3), 0.0);
  EXPECT_THROW(Sector(50.0), std::invalid_argument);
  EXPECT_FALSE(sfs::sector_divides_full_turn(7.0));
  EXPECT_TRUE(sfs::sector_divides_full_turn(22.5));
}

TEST(Sector, PairAcrossTheSeamGivesTheForcesTorquesAndSpringOfTheSamePairRotatedInside) {
  // Two free grains in contact astride face 0 of a 90-degree sector (the one at a negative
  // angle is folded onto the far face at setup), against the same pair turned 45 degrees
  // into the interior, in the same sector and in a full cell. Their relative motion loads the
  // spring, which must follow too.
  const double r = 10.0, gap = 0.98;  // centre distance: they just touch (radii 0.5 and 0.48)
  const double half = std::asin(0.5 * gap / r);
  Grain a{{r * std::cos(half), r * std::sin(half), 5.0}, {0.01, -0.05, 0.004}, {0.4, 0.2, -0.8}};
  Grain b{{r * std::cos(-half), r * std::sin(-half), 5.0}, {-0.02, 0.03, -0.003}, {-0.1, 0.7, 0.3}};
  a.radius = 0.5, b.radius = 0.48;
  for (const double sector : {90.0, 180.0, 45.0}) {
    System seam = system_of({a, b}, sector);
    ASSERT_EQ(seam.neighbors().seam.size(), 1u) << sector;
    ASSERT_EQ(seam.neighbors().pairs(), 0u) << sector;
    const double inside = 0.5 * Sector(sector).angle();
    System interior = system_of({turned(a, inside), turned(b, inside)}, sector);
    System full = system_of({a, b}, 360.0);
    ASSERT_EQ(interior.neighbors().seam.size(), 0u);
    ASSERT_EQ(interior.neighbors().pairs(), 1u);
    // They approach, collide and part: compared step by step while they touch. Round-off:
    // the rotations move positions by ~1e-15 of r = 10 d, hence the overlap by ~1e-14 d and
    // the forces by up to dF/d(delta) 1e-14 < 1e-11 m g (far more than 1e-9 of the tiny forces
    // at first touch).
    const Tolerances tol = {{1e-13, 1e-11, 1e-11, 1e-9, 1e-9}, {0, 0, 0, 1e-11, 1e-11}};
    int touching = 0;
    for (int step = 0; step < 4000; ++step) {
      seam.run(1), interior.run(1), full.run(1);
      ASSERT_EQ(seam.last_stats().contacts, interior.last_stats().contacts);
      ASSERT_EQ(seam.last_stats().contacts, full.last_stats().contacts);
      if (seam.last_stats().contacts == 0) {
        if (touching > 0) break;
        continue;
      }
      ++touching;
      for (std::size_t i = 0; i < 2; ++i) {
        const double to_interior = frame_turn(seam, interior, i, inside);
        const double to_full = frame_turn(seam, full, i, 0.0);
        ASSERT_TRUE(close(state_of(seam, i, to_interior), state_of(interior, i, 0.0), tol)) << sector << " grain " << i;
        ASSERT_TRUE(close(state_of(seam, i, to_full), state_of(full, i, 0.0), tol)) << sector << " grain " << i;
        auto xi = spring_of(seam, i, 1 - i);
        const auto xi_ref = spring_of(interior, i, 1 - i);
        turn(to_interior, xi[0], xi[1]);
        const double size = std::hypot(xi_ref[0], xi_ref[1], xi_ref[2]);
        if (touching > 2) {
          ASSERT_GT(size, 1e-9) << "the spring is loaded";
        }
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(xi[c], xi_ref[c], 1e-9 * size + 1e-13) << sector << " grain " << i;
      }
    }
    EXPECT_GT(touching, 40) << "the collision is resolved over many steps";
  }
}

namespace {

/// The index of the grain of id `id` (spatial sorts move grains in memory).
std::size_t index_of(const System& s, std::int64_t id) {
  const auto& ids = s.particles().id;
  return static_cast<std::size_t>(std::find(ids.begin(), ids.end(), id) - ids.begin());
}

void carry_through_the_seam(bool free_grain_first, std::int64_t sort_every) {
  // A free grain held in a cage of glued grains that turns about the axis, no gravity and no
  // damping: the cage carries it through the seam of a 90-degree sector every quarter turn,
  // folding it, the cage and their springs each time. The same cage in the full cell, where
  // nothing crosses a seam, is the reference: the grain's motion, its contacts' springs and
  // its energy must be the same, turned by the folds, to round-off. With the free grain made
  // last, or sorted in memory, pairs are owned by either grain and either id.
  const double rc = 8.0, zc = 4.0, omega = 0.5;
  const double arm = 0.99;  // cage grains 0.99 d from the grain: each contact pressed 0.01 d
  std::vector<Grain> grains;
  Grain free_grain{{rc, 0.3, zc}, {0.0, 0.0, 0.0}, {0.0, 0.0, omega}};
  free_grain.v[0] = -omega * free_grain.x[1] + 0.004, free_grain.v[1] = omega * free_grain.x[0] - 0.006;
  free_grain.v[2] = 0.003, free_grain.w[0] = 0.05;  // off the co-rotating state: the springs work
  if (free_grain_first) grains.push_back(free_grain);
  const double dirs[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const auto& d : dirs) {
    Grain w{{free_grain.x[0] + arm * d[0], free_grain.x[1] + arm * d[1], zc + arm * d[2]}, {0, 0, 0}, {0, 0, 0}};
    w.part = 1;
    grains.push_back(w);
  }
  if (!free_grain_first) grains.push_back(free_grain);
  const std::int64_t free_id = free_grain_first ? 0 : 6;
  std::vector<WallMotion> walls(2);
  walls[1].kind = WallMotion::Kind::rotate, walls[1].omega = omega;
  System sector = system_of(grains, 90.0, walls, sort_every);
  System full = system_of(grains, 360.0, walls, sort_every);
  const auto ke = [free_id](const System& s) {
    const auto& p = s.particles();
    const std::size_t i = index_of(s, free_id);
    const double inertia = 0.4 * p.mass[i] * p.radius[i] * p.radius[i];
    return 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]) +
           0.5 * inertia * (p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i]);
  };
  int crossings = 0;
  double last_turn = 0.0, spring_seen = 0.0, worst = 0.0;
  // Round-off grows over the 200 000 steps (measured: the springs agree to ~1e-8 of
  // themselves after a turn); a fold or a spring turned the wrong way is off by O(1).
  const Tolerances tol = {{1e-9, 1e-7, 1e-7, 1e-6, 1e-6}};
  const auto builds = sector.neighbors().builds();
  for (int block = 0; block < 200; ++block) {  // 50 t0: four turns
    sector.run(1000), full.run(1000);
    ASSERT_EQ(full.last_stats().contacts, 6) << "the grain stays in its cage";
    ASSERT_EQ(sector.last_stats().contacts, 6);
    const std::size_t fs = index_of(sector, free_id), ff = index_of(full, free_id);
    // The reference's indices of the sector's grains (both sort by position: they may differ).
    const double a = frame_turn_of(sector, fs, full, ff);
    crossings += a != last_turn;
    last_turn = a;
    ASSERT_TRUE(close(state_of(sector, fs, a), state_of(full, ff, 0.0), tol)) << "after " << block + 1 << " blocks";
    EXPECT_NEAR(ke(sector), ke(full), 1e-10 * ke(full));
    for (std::int64_t id = 0; id < 7; ++id) {
      if (id == free_id) continue;
      auto xi = spring_of(sector, fs, index_of(sector, id));
      const auto xi_ref = spring_of(full, ff, index_of(full, id));
      turn(a, xi[0], xi[1]);
      const double size = std::hypot(xi_ref[0], xi_ref[1], xi_ref[2]);
      spring_seen = std::max(spring_seen, size);
      for (int c = 0; c < 3; ++c) {
        worst = std::max(worst, std::fabs(xi[c] - xi_ref[c]) / size);
        ASSERT_NEAR(xi[c], xi_ref[c], 1e-7 * size) << "contact with grain " << id << ", block " << block;
      }
    }
  }
  EXPECT_GE(crossings, 15) << "four turns cross the seam of a quarter sector 16 times";
  std::cout << "springs agree to " << worst << " of themselves\n";
  EXPECT_GT(spring_seen, 1e-5);
  EXPECT_GT(sector.neighbors().builds(), builds + 100);
  // And the grain stayed inside the sector, the reference went round.
  const auto& p = sector.particles();
  const std::size_t i = index_of(sector, free_id);
  const double phi = std::atan2(p.y[i], p.x[i]);
  EXPECT_GT(phi, -0.2);
  EXPECT_LT(phi, 0.5 * pi + 0.2);
}

}  // namespace

TEST(Sector, GrainCarriedThroughTheSeamManyTimesKeepsItsSpringsAndEnergy) { carry_through_the_seam(true, 0); }
TEST(Sector, GrainCarriedThroughTheSeamKeepsItsSpringsWhicheverGrainOwnsThePair) { carry_through_the_seam(false, 0); }
TEST(Sector, GrainCarriedThroughTheSeamKeepsItsSpringsWhenSortedInMemory) { carry_through_the_seam(false, 70); }

namespace {

/// A small sector cell: a quarter of a cylinder with an inner wall, 600 grains (about 5 d deep).
sfs::Preset small_sector(std::vector<std::string> more = {}) {
  std::vector<std::string> set = {"geometry.grains=600",
                                  "geometry.box_height=20",
                                  "geometry.cylindrical.split_radius=7",
                                  "geometry.cylindrical.outer_radius=10",
                                  "geometry.cylindrical.sector=90",
                                  "geometry.cylindrical.inner_radius=3",
                                  "integration.sort_every=300",
                                  "driving.omega=0.2"};
  set.insert(set.end(), more.begin(), more.end());
  return sfs::sim::validated_preset(sfs::load_preset_json("cylindrical-small", set));
}

/// The small sector poured, settled for a while and then driven, on one thread, saved.
struct Pile {
  sfs::Preset preset = small_sector();
  sfs::test::TempDir dir;
  std::vector<WallMotion> walls;
  Pile() {
    const Threads scope(1);
    System s = sfs::sim::build_cell(preset);
    s.set_damping(1.0);
    s.setup();
    s.run(40000);
    s.set_damping(0.0);
    s.reset_time();
    sfs::sim::set_driving(s, preset);
    s.run(4000);
    walls = s.walls();
    s.save(dir / "pile.ckpt", "{}");
  }
  [[nodiscard]] System load() const {
    System s(sfs::sim::system_config(preset));
    (void)s.load(dir / "pile.ckpt");
    s.walls() = walls;
    return s;
  }
};

const Pile& pile() {
  static const Pile p;
  return p;
}

}  // namespace

TEST(Sector, SectorCellGivesTheSameBitsOnOneTwoAndThreeThreads) {
  const auto continue_with = [](int threads) {
    const Threads scope(threads);
    System s = pile().load();
    s.run(1500);
    return s;
  };
  const System one = continue_with(1);
  // Enough seam pairs that three threads share the seam pass (sim/seam_forces.hpp).
  EXPECT_GE(one.neighbors().seam.size(), 3 * sfs::sim::seam_pairs_per_thread);
  EXPECT_GT(one.seam_contacts().size() + 0u, 0u);
  EXPECT_GT(one.last_stats().contacts, 800);  // a settled, sheared pile
  EXPECT_TRUE(identical(one, continue_with(2)));
  EXPECT_TRUE(identical(one, continue_with(3)));
}

TEST(Sector, SectorCellContinuesBitIdenticallyThroughACheckpoint) {
  const Threads scope(2);
  System a = pile().load();
  a.run(700);
  sfs::test::TempDir dir;
  a.save(dir / "mid.ckpt", "{}");
  System b(sfs::sim::system_config(pile().preset));
  (void)b.load(dir / "mid.ckpt");
  b.walls() = a.walls();
  const auto builds = a.neighbors().builds();
  a.run(900), b.run(900);
  EXPECT_GT(a.neighbors().builds(), builds) << "folds and rebuilds happened after the restart";
  EXPECT_TRUE(identical(a, b));
}

TEST(Sector, GrainsStayInsideTheSectorAndTouchTheirNeighboursAcrossTheSeam) {
  System s = pile().load();
  s.run(500);
  const auto& p = s.particles();
  const Sector& sec = s.domain().sector;
  std::size_t outside = 0;
  for (std::size_t i = 0; i < p.size(); ++i) outside += sec.fold_steps(p.x[i], p.y[i]) != 0;
  // Between rebuilds a grain may have drifted over a face by less than the skin; no further.
  EXPECT_LT(outside, p.size() / 20);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = std::hypot(p.x[i], p.y[i]);
    EXPECT_GT(sfs::sim::Sector::above_face_0(p.x[i], p.y[i]), -0.2) << i;
    EXPECT_GT(sec.below_far_face(p.x[i], p.y[i]), -0.2) << i;
    EXPECT_LT(r, 10.6);
    if (!p.is_wall(i)) {
      EXPECT_GT(r, 3.4);
    }
  }
  // The sampler sees the seam's contacts: as many branches as the evaluation had contacts.
  std::vector<sfs::cg::GrainPoint> grains;
  std::vector<sfs::cg::ContactSegment> contacts;
  sfs::sim::collect_sample(s, grains, contacts);
  EXPECT_EQ(static_cast<std::int64_t>(contacts.size()), s.last_stats().contacts);
  EXPECT_GT(s.seam_contacts().size(), 20u);
}

TEST(Sector, PresetsThatCannotWorkAreRefusedNamingTheKey) {
  const auto refused = [](std::vector<std::string> set, const std::string& key, const std::string& words) {
    try {
      (void)sfs::sim::validated_preset(sfs::load_preset_json("cylindrical-small", set));
    } catch (const sfs::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(key), std::string::npos) << what;
      EXPECT_NE(what.find(words), std::string::npos) << what;
      return;
    }
    ADD_FAILURE() << "accepted: " << set.front();
  };
  refused({"geometry.cylindrical.sector=50"}, "geometry.cylindrical.sector", "divide 360");
  refused({"geometry.cylindrical.sector=0"}, "geometry.cylindrical.sector", "");
  refused({"geometry.cylindrical.sector=400"}, "geometry.cylindrical.sector", "");
  refused({"geometry.cylindrical.sector=45", "geometry.grains=1000"}, "geometry.cylindrical.inner_radius", "at least");
  refused({"geometry.cylindrical.sector=45", "geometry.grains=1000", "geometry.cylindrical.inner_radius=2"},
          "geometry.cylindrical.inner_radius", "at least 3.");
  refused({"geometry.cylindrical.inner_radius=12"}, "geometry.cylindrical.inner_radius", "smaller than");
  refused({"geometry.cylindrical.inner_radius=-1"}, "geometry.cylindrical.inner_radius", "");
  // The smallest radius allowed is accepted; a full cell with an inner wall needs no minimum.
  const double cutoff = 1.0 + 0.3, jitter = 0.1;
  const double smallest = Sector::smallest_interaction_radius(45.0, cutoff) + jitter;
  EXPECT_NO_THROW((void)sfs::sim::validated_preset(sfs::load_preset_json(
      "cylindrical-small", {"geometry.cylindrical.sector=45", "geometry.grains=1000",
                      "geometry.cylindrical.inner_radius=" + std::to_string(smallest + 1e-6)})));
  refused({"geometry.cylindrical.sector=45", "geometry.grains=1000",
           "geometry.cylindrical.inner_radius=" + std::to_string(smallest - 1e-6)},
          "geometry.cylindrical.inner_radius", "at least");
  EXPECT_NO_THROW((void)sfs::sim::validated_preset(
      sfs::load_preset_json("cylindrical-small", {"geometry.cylindrical.inner_radius=0.5"})));
}

TEST(Sector, CoarseGrainingOverTheSectorKeepsTheGrainsVolumeAndTheStressTrace) {
  // The (r, z) annuli of a sector hold the sector's share of each ring: summed over the grid,
  // packing fraction x bin volume is the free grains' volume, and the stress trace x bin
  // volume the contacts' sum of f . branch, the seam's contacts (through the partner's
  // image) included. Both are exact with the Heaviside kernel.
  System s = pile().load();
  s.run(200);
  std::vector<sfs::cg::GrainPoint> grains;
  std::vector<sfs::cg::ContactSegment> contacts;
  sfs::sim::collect_sample(s, grains, contacts);
  ASSERT_GT(s.seam_contacts().size(), 10u);
  const auto& p = pile().preset;
  auto grainer = sfs::cg::CoarseGrainer::for_preset(p, sfs::sim::pile_top(s) + 1.0);
  grainer.add_sample(grains, contacts);
  const auto f = grainer.fields();
  EXPECT_DOUBLE_EQ(f.grid.extent_y, 0.5 * pi);
  double volume = 0.0, trace = 0.0, pairs = 0.0, grains_volume = 0.0;
  const auto& phi = f.at("packing_fraction");
  const auto& sc = f.at("stress_contact");
  for (std::size_t iz = 0; iz < phi.nz(); ++iz)
    for (std::size_t iu = 0; iu < phi.nx(); ++iu) {
      const double v = grainer.bin_volume(iu, iz);
      volume += phi(iz, iu) * v;
      trace += (sc(iz, iu, 0) + sc(iz, iu, 1) + sc(iz, iu, 2)) * v;
    }
  for (const auto& g : grains) grains_volume += 4.0 / 3.0 * pi * g.r * g.r * g.r;
  for (const auto& c : contacts)
    pairs += c.f[0] * (c.a[0] - c.b[0]) + c.f[1] * (c.a[1] - c.b[1]) + c.f[2] * (c.a[2] - c.b[2]);
  EXPECT_NEAR(volume, grains_volume, 1e-9 * grains_volume);
  EXPECT_NEAR(trace, pairs, 1e-9 * std::fabs(pairs));
  // The bulk's packing fraction, at mid-depth between the walls: a dense pile.
  const std::size_t iz = static_cast<std::size_t>(2.5 / p.sampling.bin), iu = static_cast<std::size_t>(6.5 / p.sampling.bin);
  EXPECT_GT(phi(iz, iu), 0.5);
  EXPECT_LT(phi(iz, iu), 0.7);
}

