// Whole-system checks of the engine: the weight of a settled pile rests on the walls,
// neither the thread count nor restarts change a single bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <array>
#include <map>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <omp.h>

#include "core/atomic_file.hpp"
#include "core/preset.hpp"
#include "sim/cell_builder.hpp"
#include "sim/force_loop.hpp"
#include "sim/preset_checks.hpp"
#include "sim/simulation.hpp"
#include "system_compare.hpp"
#include "test_util.hpp"

namespace {

using sfs::sim::System;
using sfs::test::identical;
using sfs::test::same_bits;
using sfs::test::Threads;

sfs::Preset ci(std::vector<std::string> overrides = {}) {
  return sfs::sim::validated_preset(sfs::load_preset_json("ci", overrides));
}

/// Poured ci cell, run n steps with the given thread count.
System run_with_threads(int threads, int steps) {
  const Threads scope(threads);
  System s = sfs::sim::build_cell(ci({"integration.sort_every=300"}));
  s.setup();
  for (int n = 0; n < steps; ++n) s.step();
  return s;
}

/// A ci cell poured and run `steps` steps (a sort every 200), and a copy of it through a
/// checkpoint with the given metadata (checked on loading).
struct SavedAndLoaded {
  System a, b;
};
SavedAndLoaded saved_and_loaded(const sfs::Preset& p, int steps, const std::string& metadata) {
  System a = sfs::sim::build_cell(p);
  a.setup();
  a.run(steps);
  sfs::test::TempDir dir;
  a.save(dir / "state.ckpt", metadata);
  System b(sfs::sim::system_config(p));
  EXPECT_EQ(b.load(dir / "state.ckpt"), metadata);
  b.walls() = a.walls();
  return {std::move(a), std::move(b)};
}

/// Every column of p starts on a cache line (sim/cache_aligned.hpp).
::testing::AssertionResult columns_on_cache_lines(const sfs::sim::Particles& p) {
  const auto on_line = [](const void* data) { return std::bit_cast<std::uintptr_t>(data) % sfs::sim::cache_line_bytes == 0; };
  const sfs::sim::GrainColumn* columns[] = {&p.x,  &p.y,  &p.z,  &p.vx,     &p.vy,   &p.vz, &p.wx, &p.wy,
                                            &p.wz, &p.fx, &p.fy, &p.fz,     &p.tx,   &p.ty, &p.tz, &p.radius,
                                            &p.mass, &p.x0, &p.y0, &p.z0};
  for (std::size_t k = 0; k < std::size(columns); ++k)
    if (!on_line(columns[k]->data())) return ::testing::AssertionFailure() << "column " << k << " is not on a cache line";
  if (!on_line(p.id.data()) || !on_line(p.part.data())) return ::testing::AssertionFailure() << "id or part is not on a cache line";
  return ::testing::AssertionSuccess();
}

}  // namespace

TEST(Particles, ColumnsStartOnCacheLinesHoweverTheyAreMade) {
  // Grown one grain at a time (each reallocation), permuted (the sort swaps in new columns),
  // copied, and loaded from a checkpoint: each way of making the columns keeps them aligned.
  sfs::sim::Particles p;
  for (int i = 0; i < 37; ++i) {
    p.add(i, 0.5 * i, 0.25 * i, 0.5, 1.0, 0);
    ASSERT_TRUE(columns_on_cache_lines(p)) << "after grain " << i;
  }
  std::vector<std::size_t> reversed(p.size());
  for (std::size_t k = 0; k < reversed.size(); ++k) reversed[k] = reversed.size() - 1 - k;
  p.permute(reversed);
  EXPECT_TRUE(columns_on_cache_lines(p));
  EXPECT_EQ(p.x.front(), 36.0);
  const sfs::sim::Particles copy = p;
  EXPECT_TRUE(columns_on_cache_lines(copy));
  const auto [a, b] = saved_and_loaded(ci(), 10, "aligned");
  EXPECT_TRUE(columns_on_cache_lines(b.particles()));
  EXPECT_TRUE(identical(a, b));
}

TEST(System, TwoThreadsGiveTheSameBitsEveryRun) {
  const System a = run_with_threads(2, 3000);
  const System b = run_with_threads(2, 3000);
  EXPECT_GT(a.neighbors().builds(), 2);  // rebuilds and sorts happened in between
  EXPECT_TRUE(identical(a, b));
}

TEST(System, OneTwoAndThreeThreadsGiveTheSameBits) {
  // No sum depends on the thread ranges (force_loop.hpp), which follow the threads'
  // measured speeds: any thread count gives the same bits. Three threads on this
  // machine's two cores also exercise a range that waits for one and is waited for.
  // From a pile in contact, saved and continued through re-filters and a rebuild.
  const auto pr = ci({"integration.sort_every=300"});
  const System pile = run_with_threads(1, 12000);
  sfs::test::TempDir dir;
  pile.save(dir / "pile.ckpt", "{}");
  const auto continue_with = [&](int threads) {
    const Threads scope(threads);
    System s(sfs::sim::system_config(pr));
    (void)s.load(dir / "pile.ckpt");
    s.walls() = pile.walls();
    s.run(600);
    return s;
  };
  const System one = continue_with(1);
  EXPECT_GT(one.last_stats().contacts, 300);
  EXPECT_GT(one.neighbors().builds(), pile.neighbors().builds());
  EXPECT_TRUE(identical(one, continue_with(2)));
  EXPECT_TRUE(identical(one, continue_with(3)));
}

void run_equals_single_steps(int threads) {
  // System::run does each step's second half kick and the next step's first half in the
  // force loop's region, thread range by thread range; the bits must be those of step().
  // From a pile in contact, with the settling drag on (also applied there) and enough
  // steps for re-filters and a rebuild with a sort in between.
  const Threads scope(threads);
  auto [a, b] = saved_and_loaded(ci({"integration.sort_every=200"}), 1500, "{}");
  const auto builds = a.neighbors().builds(), filters = a.neighbors().active.filters;
  a.set_damping(0.5), b.set_damping(0.5);
  for (int n = 0; n < 700; ++n) a.step();
  b.run(700);
  a.set_damping(0.0), b.set_damping(0.0);
  for (int n = 0; n < 800; ++n) a.step();
  b.run(300), b.run(1), b.run(499);
  EXPECT_GT(a.neighbors().builds(), builds);
  EXPECT_GT(a.neighbors().active.filters, filters + 2);
  EXPECT_EQ(a.steps(), b.steps());
  EXPECT_TRUE(identical(a, b));
}

TEST(Simulation, NextSampledStepIsTheFirstSampledOneAfter) {
  // The drive runs straight through to the step before the next sample: a step skipped
  // here would be a sample lost.
  for (const sfs::sim::SamplingSteps sampled : {sfs::sim::SamplingSteps{0, 95, 7, 100},
                                                sfs::sim::SamplingSteps{30, 60, 10, 100},
                                                sfs::sim::SamplingSteps{5, 4, 1, 100}}) {
    for (std::int64_t n = 0; n < 100; ++n) {
      std::int64_t expect = std::numeric_limits<std::int64_t>::max();
      for (std::int64_t k = n + 1; k <= 100; ++k)
        if (sampled.sampled(k)) {
          expect = k;
          break;
        }
      EXPECT_EQ(sampled.next_after(n), expect) << "after step " << n << ", every " << sampled.every;
    }
  }
}

TEST(System, RunOfManyStepsGivesTheBitsOfSingleSteps) { run_equals_single_steps(1); }
TEST(System, RunOfManyStepsOnTwoThreadsGivesTheBitsOfSingleSteps) { run_equals_single_steps(2); }

void restart_continues_bit_identically(int threads) {
  const Threads scope(threads);
  auto [a, b] = saved_and_loaded(ci({"integration.sort_every=200"}), 2000, "{\"note\":\"test\"}");
  // The thread ranges start from the same split: the work they split is restored.
  EXPECT_EQ(a.neighbors().active.work, b.neighbors().active.work);
  for (int n = 0; n < 3000; ++n) a.step();
  for (int n = 0; n < 3000; ++n) b.step();
  EXPECT_EQ(a.steps(), b.steps());
  EXPECT_TRUE(identical(a, b));
}

TEST(System, CheckpointRestartContinuesBitIdentically) { restart_continues_bit_identically(1); }

// The thread ranges start from the work recorded with the active list, which the
// checkpoint carries (the results do not depend on it, the speed does).
TEST(System, CheckpointRestartOnTwoThreadsContinuesBitIdentically) { restart_continues_bit_identically(2); }

TEST(System, TruncatedCheckpointIsRejected) {
  const auto p = ci();
  System a = sfs::sim::build_cell(p);
  a.setup();
  sfs::test::TempDir dir;
  a.save(dir / "c.ckpt", "{}");
  std::filesystem::resize_file(dir / "c.ckpt", std::filesystem::file_size(dir / "c.ckpt") / 2);
  System b(sfs::sim::system_config(p));
  try {
    (void)b.load(dir / "c.ckpt");
    FAIL() << "a truncated checkpoint was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("c.ckpt"), std::string::npos) << e.what();
  }
}

TEST(System, CheckpointOfAnotherVersionIsRefusedSayingSo) {
  // A version-4 checkpoint (before the seam pairs of sectors) is read as nothing else.
  const auto p = ci();
  System a = sfs::sim::build_cell(p);
  a.setup();
  sfs::test::TempDir dir;
  a.save(dir / "c.ckpt", "{}");
  std::string bytes = sfs::read_text(dir / "c.ckpt");
  bytes[7] = '4';
  { std::ofstream(dir / "c.ckpt", std::ios::binary) << bytes; }
  System b(sfs::sim::system_config(p));
  try {
    (void)b.load(dir / "c.ckpt");
    FAIL() << "a checkpoint of version 4 was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("another checkpoint version (4)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("without --resume"), std::string::npos) << e.what();
  }
}

TEST(System, SettledPileRestsItsWeightOnTheWalls) {
  const auto p = ci();
  System s = sfs::sim::build_cell(p);
  sfs::sim::SimulationSummary summary;
  sfs::sim::settle(s, p, summary);
  double weight = 0.0;
  for (std::size_t i = 0; i < s.particles().size(); ++i)
    if (s.particles().part[i] == 0) weight += s.particles().mass[i] * s.config().gravity;
  // Average the wall load over 1 t0 (the pile still rings faintly after the quench).
  const int steps = static_cast<int>(1.0 / p.integration.dt);
  double load = 0.0;
  for (int n = 0; n < steps; ++n) {
    s.step();
    const auto d = s.diagnostics();
    for (const auto& f : d.wall_force) load -= f.z;
  }
  load /= steps;
  EXPECT_NEAR(load / weight, 1.0, 1e-3) << "load " << load << " weight " << weight;
}

TEST(Simulation, ResumeAfterInterruptionEqualsUninterruptedRun) {
  const auto p = ci({"run.duration=0.5", "sampling.t_start=0.1", "sampling.t_end=0.5",
                     "preparation.max_settle_time=2",
                     "preparation.settle_ke=1e3", "run.checkpoint_every=400"});
  sfs::test::TempDir dir;
  sfs::sim::SimulationOptions whole;
  whole.checkpoint_dir = dir / "whole";
  const auto a = sfs::sim::run_simulation(p, whole);
  EXPECT_TRUE(a.completed);

  sfs::sim::SimulationOptions cut;
  cut.checkpoint_dir = dir / "cut";
  cut.stop_at_step = 1000;
  EXPECT_FALSE(sfs::sim::run_simulation(p, cut).completed);
  cut.stop_at_step = -1;
  cut.resume = true;
  const auto b = sfs::sim::run_simulation(p, cut);
  EXPECT_TRUE(b.completed);
  EXPECT_TRUE(b.resumed);

  System fa(sfs::sim::system_config(p)), fb(sfs::sim::system_config(p));
  (void)fa.load(dir / "whole" / "final.ckpt");
  (void)fb.load(dir / "cut" / "final.ckpt");
  EXPECT_EQ(fa.steps(), fb.steps());
  EXPECT_TRUE(identical(fa, fb));
}

TEST(System, GrainLeavingTheDomainAbortsWithItsId) {
  const auto p = ci();
  System s = sfs::sim::build_cell(p);
  s.setup();
  auto& P = s.particles();
  std::size_t i = 0;
  while (P.part[i] != 0) ++i;
  P.vx[i] = 1e5;  // shot through the side wall within a step
  try {
    for (int n = 0; n < 10; ++n) s.step();
    FAIL() << "no abort";
  } catch (const std::exception& e) {
    const std::string m = e.what();
    EXPECT_TRUE(m.find("grain id " + std::to_string(P.id[i])) != std::string::npos ||
                m.find("overlap") != std::string::npos)
        << m;
  }
}

TEST(System, ExcessiveOverlapAborts) {
  const auto p = ci();
  System s = sfs::sim::build_cell(p);
  auto& P = s.particles();
  std::size_t i = 0;
  while (P.part[i] != 0) ++i;
  P.z[i] = P.z[i + 1], P.x[i] = P.x[i + 1] + 0.8, P.y[i] = P.y[i + 1];  // 0.2 d overlap
  s.setup();
  try {
    s.step();
    FAIL() << "no abort";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("integration.max_overlap"), std::string::npos) << e.what();
  }
}

TEST(System, FlatSideWallsCarryTheirShareOfTheLoadAndSlideWithThePlates) {
  // geometry.side_walls = "flat": no glued side-wall grains, two frictional planes that
  // slide with their plates once driving starts; a settled pile's weight still rests on the
  // floor (the planes carry only horizontal load and friction).
  const auto p = ci({"geometry.side_walls=flat"});
  System s = sfs::sim::build_cell(p);
  ASSERT_EQ(s.planes().size(), 2u);
  int glued_high = 0;  // glued grains of parts other than the two floor halves
  for (std::size_t i = 0; i < s.particles().size(); ++i) glued_high += s.particles().part[i] > 2;
  EXPECT_EQ(glued_high, 0) << "only floor grains are glued";
  sfs::sim::SimulationSummary summary;
  sfs::sim::settle(s, p, summary);
  double weight = 0.0, fx_left = 0.0;
  for (std::size_t i = 0; i < s.particles().size(); ++i)
    if (s.particles().part[i] == 0) weight += s.particles().mass[i] * s.config().gravity;
  const int steps = static_cast<int>(1.0 / p.integration.dt);
  double load = 0.0;
  for (int n = 0; n < steps; ++n) {
    s.step();
    const auto d = s.diagnostics();
    for (const auto& f : d.wall_force) load -= f.z;
    for (const auto& f : d.plane_force) load -= f.z;
    fx_left += d.plane_force[0].x;
  }
  EXPECT_NEAR(load / steps / weight, 1.0, 1e-3);
  EXPECT_LT(fx_left / steps, 0.0) << "the pile pushes the left wall outwards (-x)";
  sfs::sim::set_driving(s, p);
  EXPECT_EQ(s.planes()[0].velocity[1], -0.5 * p.driving.velocity);
  EXPECT_EQ(s.planes()[1].velocity[1], 0.5 * p.driving.velocity);
}

TEST(System, BaseLatticeAndJitterFollowThePreset) {
  const auto quick = [](std::vector<std::string> o) { return sfs::sim::validated_preset(sfs::load_preset_json("quick", o)); };
  const auto tri = sfs::sim::build_cell(quick({}));
  const auto sq = sfs::sim::build_cell(quick({"geometry.base_lattice=square", "geometry.wall_jitter=0.25"}));
  const auto floor_grains = [](const System& s, double& zmax) {
    int n = 0;
    zmax = 0;
    for (std::size_t i = 0; i < s.particles().size(); ++i)
      if (s.particles().part[i] == 1 || s.particles().part[i] == 2) ++n, zmax = std::max(zmax, std::fabs(s.particles().z[i]));
    return n;
  };
  double zt = 0, zs = 0;
  const int nt = floor_grains(tri, zt), ns = floor_grains(sq, zs);
  // Rows sqrt(3)/2 apart against 1 apart across the 40 d floor: about 2/sqrt(3) more rows.
  EXPECT_NEAR(static_cast<double>(nt) / ns, 2.0 / std::sqrt(3.0), 0.1);
  EXPECT_LE(zt, 0.1 + 1e-12);
  EXPECT_LE(zs, 0.25 + 1e-12);
  EXPECT_GT(zs, 0.15);
}

TEST(NeighborList, ActiveHistoryIsWrittenBackAndSurvivesAFilterABuildAndACheckpoint) {
  // While a filter lasts the active pairs' springs live in the active list's order
  // (Active::history); a filter, a build and a checkpoint must all see them, not the list
  // proper's stale copy. Mid-filter, on a pile in contact.
  System s = run_with_threads(1, 8000);
  sfs::sim::NeighborList& nl = s.neighbors();
  const auto& a = nl.active;
  ASSERT_GT(s.last_stats().contacts, 100);
  const std::vector<double> now = nl.current_history();
  ASSERT_EQ(now.size(), 3 * nl.pairs());
  ASSERT_EQ(a.history.size(), 3 * a.pair.size());
  std::size_t springs = 0;
  std::vector<bool> active_pair(nl.pairs(), false);
  for (std::size_t k = 0; k < a.pair.size(); ++k) {
    active_pair[a.pair[k]] = true;
    for (int c = 0; c < 3; ++c) EXPECT_EQ(now[3 * a.pair[k] + c], a.history[3 * k + c]) << "active pair " << k;
    springs += a.history[3 * k] != 0.0;
  }
  EXPECT_GT(springs, 100u);
  // The invariant the write-back relies on: a listed pair that is not active carries none.
  for (std::size_t k = 0; k < nl.pairs(); ++k)
    if (!active_pair[k]) {
      EXPECT_TRUE(now[3 * k] == 0.0 && now[3 * k + 1] == 0.0 && now[3 * k + 2] == 0.0) << "listed pair " << k;
    }

  // A checkpoint's state, restored into a fresh list.
  sfs::sim::NeighborList restored;
  restored.restore(nl.state(), s.particles());
  EXPECT_TRUE(same_bits(restored.current_history(), now));
  EXPECT_TRUE(same_bits(restored.active.history, a.history));

  // A re-filter (the grains have not moved) and then a build keep every spring.
  const auto& cfg = s.config();
  nl.refilter(s.particles(), cfg.domain, cfg.dt);
  EXPECT_TRUE(same_bits(nl.current_history(), now));
  // The build lists the pairs of the grains' present places (not quite the old list): each
  // spring must follow its pair, found by the grains' ids.
  const auto& id = s.particles().id;
  std::map<std::pair<std::int64_t, std::int64_t>, std::array<double, 3>> before;
  for (std::size_t i = 0; i + 1 < nl.offset.size(); ++i)
    for (auto k = nl.offset[i]; k < nl.offset[i + 1]; ++k)
      if (now[3 * k] != 0.0 || now[3 * k + 1] != 0.0 || now[3 * k + 2] != 0.0)
        before[{id[i], id[nl.partner[k]]}] = {now[3 * k], now[3 * k + 1], now[3 * k + 2]};
  nl.build(s.particles(), cfg.domain, cfg.skin, cfg.dt);
  const std::vector<double> after = nl.current_history();
  std::size_t carried = 0;
  for (std::size_t i = 0; i + 1 < nl.offset.size(); ++i)
    for (auto k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const auto it = before.find({id[i], id[nl.partner[k]]});
      const std::array<double, 3> expect = it == before.end() ? std::array<double, 3>{} : it->second;
      carried += it != before.end();
      for (int c = 0; c < 3; ++c) EXPECT_EQ(after[3 * k + c], expect[c]) << "pair " << id[i] << "-" << id[nl.partner[k]];
    }
  EXPECT_EQ(carried, before.size()) << "a spring's pair left the list";
}

TEST(NeighborList, RefilterFromPackedRecordsGivesTheSameActiveList) {
  // The engine re-filters from the force loop's packed records, eight pairs at a time with
  // AVX-512; the list must be the one the portable test of each pair gives. On a sheared pile
  // in contact (the ci preset, periodic along y): many pairs near the cut-off and across the
  // periodic boundary, and pairs with springs.
#ifndef SFS_AVX512_KERNELS
  GTEST_SKIP() << "built without AVX-512: the re-filter has one path only";
#endif
  System s = run_with_threads(1, 8000);
  const auto& cfg = s.config();
  const sfs::sim::Particles& p = s.particles();
  // Springs on listed pairs far apart, each with one component set (x, y or z; one NaN):
  // every one must count as carrying history, so that the filter keeps it.
  sfs::sim::NeighborList::State state = s.neighbors().state();
  std::vector<bool> active_pair(s.neighbors().pairs(), false);
  for (const auto k : state.active.pair) active_pair[k] = true;
  std::vector<std::uint32_t> planted;
  for (std::uint32_t k = 0; k < active_pair.size() && planted.size() < 24; k += 7)
    if (!active_pair[k]) {
      const auto c = planted.size() % 3;
      state.history[3 * k + c] = planted.size() == 5 ? std::numeric_limits<double>::quiet_NaN() : 1e-3;
      planted.push_back(k);
    }
  ASSERT_EQ(planted.size(), 24u);
  sfs::sim::NeighborList portable, packed;
  portable.restore(state, p);
  packed.restore(state, p);
  sfs::sim::ForceScratch scratch;
  sfs::sim::size_packing(p, scratch);
  sfs::sim::pack_grains(p, sfs::sim::GrainRange{0, static_cast<std::int64_t>(p.size())}, scratch);
  portable.refilter(p, cfg.domain, cfg.dt);
  packed.refilter(p, cfg.domain, cfg.dt, scratch.pos.data());
  const auto& a = portable.active;
  const auto& b = packed.active;
  ASSERT_GT(a.pair.size(), 500u);
  ASSERT_LT(a.pair.size(), portable.pairs());  // the filter drops pairs
  EXPECT_EQ(a.skin, b.skin);
  EXPECT_EQ(a.offset, b.offset);
  EXPECT_EQ(a.partner, b.partner);
  EXPECT_EQ(a.pair, b.pair);
  EXPECT_EQ(a.owner, b.owner);
  EXPECT_EQ(a.work, b.work);
  EXPECT_EQ(a.rev_pos, b.rev_pos);
  EXPECT_TRUE(same_bits(a.history, b.history));
  for (const auto k : planted) {
    EXPECT_NE(std::find(b.pair.begin(), b.pair.end(), k), b.pair.end()) << "listed pair " << k << " lost its spring";
  }
}

TEST(System, RecordsPackedInTheKickAreThoseOfTheGrainsAfterTheStep) {
  // The integrator packs the force loop's records in its kick-and-drift pass (eight grains
  // at a time from its registers with AVX-512) and packs the wall grains again once they
  // have moved: after a run, every record must be pack_grain's of the grain as it is, the
  // driven walls' included. (A swapped register or a missed re-pack would pass the
  // thread-count and run-against-step tests: both sides would share it.)
  const auto p = ci({"integration.sort_every=200"});
  System s = sfs::sim::build_cell(p);
  s.setup();
  s.run(2000);
  s.reset_time();
  sfs::sim::set_driving(s, p);
  s.run(701);  // an odd count: the tails of the eight-grain loop
  const sfs::sim::Particles& g = s.particles();
  std::size_t moved_walls = 0;  // the linear cell's plates slide along y
  for (std::size_t i = 0; i < g.size(); ++i) moved_walls += g.is_wall(i) && g.y[i] != g.y0[i];
  ASSERT_GT(moved_walls, 100u);
  sfs::sim::ForceScratch fresh;
  sfs::sim::size_packing(g, fresh);
  sfs::sim::pack_grains(g, sfs::sim::GrainRange{0, static_cast<std::int64_t>(g.size())}, fresh);
  const auto& packed = s.packed_positions();
  ASSERT_EQ(packed.size(), g.size());
  const auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const auto &a = packed[i], &b = fresh.pos[i];
    wrong += bits(a.x) != bits(b.x) || bits(a.y) != bits(b.y) || bits(a.z) != bits(b.z) || bits(a.r) != bits(b.r);
  }
  EXPECT_EQ(wrong, 0u) << "of " << g.size() << " records";
  EXPECT_GT(g.size() % 8, 0u) << "the grain count has no tail: choose another preset";
}

TEST(System, RunOfManyStepsGivesTheBitsOfSingleStepsWithFlatWallsWhileDriven) {
  // The same as RunOfManyStepsGivesTheBitsOfSingleSteps on the path with flat side walls
  // (plane forces between the pair forces and the kicks, a completion region of its own)
  // and moving walls: the fused kicks of run() must give step()'s bits there too.
  const auto p = ci({"geometry.side_walls=flat", "integration.sort_every=200"});
  System a = sfs::sim::build_cell(p);
  a.setup();
  a.run(8000);  // a pile in contact
  a.reset_time();  // driving starts at t = 0, as the simulate stage starts it
  sfs::sim::set_driving(a, p);
  ASSERT_EQ(a.planes().size(), 2u);
  System b = a;
  const auto builds = a.neighbors().builds();
  for (int n = 0; n < 1200; ++n) a.step();
  b.run(700), b.run(1), b.run(499);
  EXPECT_GT(a.neighbors().builds(), builds);
  EXPECT_GT(a.last_stats().contacts, 100);
  EXPECT_EQ(a.steps(), b.steps());
  EXPECT_TRUE(identical(a, b));
}
