// The team of threads a run goes on (sim/team_governor.hpp): the faster of the full team and
// one thread, chosen from measured times, and never a change of a single bit.
#include <gtest/gtest.h>

#include <cstring>
#include <omp.h>

#include "core/preset.hpp"
#include "sim/cell_builder.hpp"
#include "sim/preset_checks.hpp"
#include "sim/team_governor.hpp"
#include "system_compare.hpp"

namespace {

using sfs::sim::System;
using sfs::test::identical;
using sfs::test::Threads;

/// The ci cell poured and run into a pile on one thread.
System pile() {
  const Threads scope(1);
  System s = sfs::sim::build_cell(sfs::sim::validated_preset(sfs::load_preset_json("ci", {"integration.sort_every=300"})));
  s.setup();
  s.run(6000);
  return s;
}

/// A machine that does not say how much of its CPU time is spare.
sfs::sim::CpuReading no_spare_reading() { return {}; }

}  // namespace

TEST(TeamGovernor, ChoosesTheFasterTeamAndProbesLessWhileOneTeamWinsWide) {
  using sfs::sim::TeamChoice;
  TeamChoice c(2);
  // Probe one thread, then the full team, then run on the faster.
  auto s = c.next();
  EXPECT_EQ(s.threads, 1);
  EXPECT_EQ(s.steps, TeamChoice::probe_steps);
  c.measured(1.5e-3);
  s = c.next();
  EXPECT_EQ(s.threads, 2);
  EXPECT_EQ(s.steps, TeamChoice::probe_steps);
  c.measured(1.0e-3);  // two threads 1.5x as fast: a wide margin
  s = c.next();
  EXPECT_EQ(s.threads, 2);
  EXPECT_EQ(s.steps, 2 * TeamChoice::probe_steps * TeamChoice::exploit_probes);
  // Winning wide every time: the stretches between probes double, up to the limit.
  std::int64_t longest = 0;
  for (int k = 0; k < 10; ++k) {
    c.measured(1.0e-3), c.measured(2.0e-3), c.measured(1.0e-3);
    longest = c.next().steps;
  }
  EXPECT_EQ(longest, TeamChoice::probe_steps * TeamChoice::exploit_probes << TeamChoice::max_backoff);
  // Another process takes a core: one thread now wins, and the probes come often again.
  c.measured(1.0e-3);  // the long stretch ends
  EXPECT_EQ(c.next().threads, 1);
  c.measured(2.0e-3);
  EXPECT_EQ(c.next().threads, 2);
  c.measured(5.0e-3);
  s = c.next();
  EXPECT_EQ(s.threads, 1);
  EXPECT_EQ(c.chosen(), 1);
  EXPECT_EQ(s.steps, TeamChoice::probe_steps * TeamChoice::exploit_probes);
  // On the chosen team, a run much slower than its probe ends the stretch: probe again.
  EXPECT_FALSE(c.machine_changed(2.9e-3));  // within 1.5 of the single thread's 2e-3
  EXPECT_TRUE(c.machine_changed(3.1e-3));
  c.end_stretch(3.1e-3);
  // That window is one thread's latest time, as fresh as a probe of it: the full team next.
  EXPECT_TRUE(c.probing());
  EXPECT_EQ(c.next().threads, 2);
  // The other process stays: one thread keeps winning wide, and the probes come less and
  // less often again (each probe of two threads on the shared core costs), though not as
  // rarely as the full team's (nothing on one thread shows the other process leaving). After
  // each of one thread's stretches only the full team is probed.
  for (int k = 0; k < 10; ++k) {
    c.measured(5.0e-3);
    EXPECT_EQ(c.next().threads, 1);
    longest = c.next().steps;
    c.measured(2.0e-3);
    EXPECT_EQ(c.next().threads, 2);
  }
  EXPECT_EQ(longest, TeamChoice::probe_steps * TeamChoice::exploit_probes << TeamChoice::max_single_backoff);
  EXPECT_LT(TeamChoice::max_single_backoff, TeamChoice::max_backoff);
  // The other process leaves: the full team wins wide, and its stretches start short again.
  c.measured(1.0e-3);
  EXPECT_EQ(c.next().threads, 2);
  EXPECT_EQ(c.next().steps, TeamChoice::probe_steps * TeamChoice::exploit_probes);
  c.measured(1.0e-3);
  // A close race: back to frequent probes.
  c.measured(2.1e-3), c.measured(2.0e-3);
  EXPECT_EQ(c.next().threads, 2);
  EXPECT_EQ(c.next().steps, TeamChoice::probe_steps * TeamChoice::exploit_probes);
  c.measured(2.0e-3);
  EXPECT_EQ(c.next().threads, 1);
  EXPECT_EQ(c.next().steps, TeamChoice::probe_steps);
  EXPECT_FALSE(c.machine_changed(1.0));  // a probe runs whole unless it loses wide
  // A tie goes to the full team.
  TeamChoice tie(2);
  tie.measured(1.0e-3), tie.measured(1.0e-3);
  EXPECT_EQ(tie.chosen(), 2);
  // A full team of one only runs.
  TeamChoice one(1);
  EXPECT_EQ(one.next().threads, 1);
  EXPECT_FALSE(one.probe_lost(1.0, 1000));
}

TEST(TeamGovernor, AProbeThatLosesWideToTheOtherTeamIsCutShort) {
  using sfs::sim::TeamChoice;
  TeamChoice c(2);
  // The first probe, of one thread, has no other time to lose against.
  EXPECT_TRUE(c.probing());
  EXPECT_FALSE(c.probe_lost(1.0, 1000));
  c.measured(2.0e-3);
  // The full team's probe: cut once it has run cut_steps and is more than 1.3x slower than
  // the thread's 2e-3 (on a busy machine, where each step of it costs).
  EXPECT_FALSE(c.probe_lost(5.0e-3, TeamChoice::cut_steps - 1));
  EXPECT_FALSE(c.probe_lost(2.5e-3, TeamChoice::cut_steps));
  EXPECT_TRUE(c.probe_lost(2.7e-3, TeamChoice::cut_steps));
  EXPECT_TRUE(c.probe_lost(5.0e-3, 10 * TeamChoice::cut_steps));
  c.measured(5.0e-3);
  EXPECT_EQ(c.chosen(), 1);
  // A stretch on the chosen team is no probe: nothing cuts it.
  EXPECT_FALSE(c.probing());
  EXPECT_FALSE(c.probe_lost(1.0, 1000));
  // After one thread's stretch (2e-3), the full team's probe is cut against that stretch.
  c.measured(2.0e-3);
  EXPECT_EQ(c.next().threads, 2);
  EXPECT_FALSE(c.probe_lost(2.5e-3, TeamChoice::cut_steps));
  EXPECT_TRUE(c.probe_lost(2.7e-3, TeamChoice::cut_steps));
  // The other process leaves; after the full team's stretch at 0.8e-3 (faster than its probe),
  // one thread's probe is cut against the stretch: 1.1e-3 loses wide to it, not to 1e-3.
  c.measured(1.0e-3);
  EXPECT_EQ(c.chosen(), 2);
  c.measured(0.8e-3);
  EXPECT_EQ(c.next().threads, 1);
  EXPECT_FALSE(c.probe_lost(1.0e-3, TeamChoice::cut_steps));
  EXPECT_TRUE(c.probe_lost(1.1e-3, TeamChoice::cut_steps));
  // A stretch ended early: the window that ended it is the chosen team's latest time.
  c.measured(2.0e-3), c.measured(1.0e-3);
  EXPECT_EQ(c.chosen(), 2);
  c.end_stretch(2.5e-3);
  EXPECT_EQ(c.next().threads, 1);
  EXPECT_FALSE(c.probe_lost(3.0e-3, TeamChoice::cut_steps));
  EXPECT_TRUE(c.probe_lost(3.5e-3, TeamChoice::cut_steps));
}

TEST(TeamGovernor, RunsOneThreadFirstAndCutsTheLosingProbeInARun) {
  // TeamGovernor::run on a clock that charges each step by the team it ran on, so that the
  // steps on each team are known exactly: a busy machine (the full team five times slower
  // than one thread) and an idle one (twice as fast).
  const Threads scope(2);
  for (const bool busy : {true, false}) {
    System s = pile();
    std::int64_t counted = s.steps();
    double now = 0.0;
    const double per_step[3] = {0.0, busy ? 1.0e-3 : 2.0e-3, busy ? 5.0e-3 : 1.0e-3};
    sfs::sim::TeamGovernor team(
        [&] {
          now += static_cast<double>(s.steps() - counted) * per_step[omp_get_max_threads()];
          counted = s.steps();
          return now;
        },
        no_spare_reading);
    // One thread's probe first, whole (there is nothing to lose against yet).
    team.run(s, 200);
    EXPECT_EQ(team.single_thread_steps(), 200);
    if (busy) {
      // The full team's probe is cut after 50 steps; one thread runs its stretch of 4000, and
      // then only the full team is probed, and cut again.
      team.run(s, 500);
      EXPECT_EQ(team.single_thread_steps(), 650);
      team.run(s, 3700);
      EXPECT_EQ(team.single_thread_steps(), 4300);
      EXPECT_EQ(team.choice().chosen(), 1);
    } else {
      // The full team's probe runs whole and wins; after its stretch of 8000 steps, one
      // thread's probe is cut after 50 steps.
      team.run(s, 8550);
      EXPECT_EQ(team.single_thread_steps(), 250);
      EXPECT_EQ(team.choice().chosen(), 2);
    }
  }
}

TEST(TeamGovernor, JudgesTheMachineOverWindowsOfTwoProbesHoweverTheRunsFall) {
  using sfs::sim::JudgedWindow;
  JudgedWindow w;
  // Runs shorter than the window add up; the window's time per step comes once it is full.
  EXPECT_LT(w.add(0.15, 150), 0.0);
  EXPECT_LT(w.add(0.15, 150), 0.0);
  EXPECT_DOUBLE_EQ(w.add(0.30, 150), 0.6 / 450.0);
  // Then a new window: one long run fills it at once.
  EXPECT_DOUBLE_EQ(w.add(0.8, JudgedWindow::steps), 0.8 / JudgedWindow::steps);
  // A new stretch starts an empty window: nothing carries over.
  EXPECT_LT(w.add(5.0, 300), 0.0);
  w.restart();
  EXPECT_LT(w.add(0.1, 300), 0.0);
  EXPECT_DOUBLE_EQ(w.add(0.1, 100), 0.2 / 400.0);
}

TEST(TeamGovernor, ChangingTheTeamBetweenStepsKeepsTheBits) {
  // The governor's first probes run 200 steps on one thread and then up to 200 on the full
  // team, then whichever was faster: the trajectory must be the one thread's, bit for bit.
  const auto plain = [] {
    const Threads scope(1);
    System s = pile();
    s.run(700);
    return s;
  }();
  const Threads scope(2);
  System s = pile();
  // Without spare-core readings, so that the full team is probed whatever else runs.
  sfs::sim::TeamGovernor team(sfs::sim::steady_seconds, no_spare_reading);
  team.run(s, 250), team.step(s), team.run(s, 449);
  // One thread's probe first, then at least cut_steps on the full team.
  EXPECT_EQ(team.steps(), 700);
  EXPECT_GE(team.single_thread_steps(), 200);
  EXPECT_LE(team.single_thread_steps(), 700 - sfs::sim::TeamChoice::cut_steps);
  EXPECT_TRUE(identical(plain, s));
}

TEST(TeamGovernor, ReadsTheSpareCoresFromTheKernelsCount) {
  using sfs::sim::parse_proc_stat;
  // nice + idle + iowait over the first line, which sums every core, in ticks; the total is
  // user to steal (guest and guest_nice are inside user and nice).
  const auto r = parse_proc_stat("cpu  100 20 30 400 5 0 1 2 7 9\ncpu0 50 10 15 200 2 0 0 1 0 0\n", 100);
  EXPECT_DOUBLE_EQ(r.spare, 4.25);
  EXPECT_DOUBLE_EQ(r.total, 5.58);
  EXPECT_LT(r.own, 0.0);
  EXPECT_DOUBLE_EQ(parse_proc_stat("cpu 7 0 3 1000 0", 250).spare, 4.0);
  EXPECT_DOUBLE_EQ(parse_proc_stat("cpu 7 0 3 1000 0", 250).total, 4.04);
  for (const char* text : {"", "cpu0 1 2 3 4 5\n", "cpu  1 2 3 4\n", "cpu  1 2 x 4 5\n", "intr 1 2 3 4 5\n", "cpu  \n1 2 3 4 5"})
    EXPECT_LT(parse_proc_stat(text, 100).spare, 0.0) << text;
  EXPECT_LT(parse_proc_stat("cpu  1 2 3 4 5\n", 0).spare, 0.0);
  // This machine's, where it has a /proc/stat: Linux counts from boot, and never back.
  const auto first = sfs::sim::read_cpu();
  ASSERT_GE(first.own, 0.0);
  if (first.spare < 0.0) GTEST_SKIP() << "no /proc/stat here";
  const auto then = sfs::sim::read_cpu();
  EXPECT_GE(then.spare, first.spare);
  EXPECT_GE(then.total, first.total);
  EXPECT_GE(then.own, first.own);
}

TEST(TeamGovernor, TellsSpareCoresOnlyFromCountsThatShowTheRunItself) {
  using sfs::sim::CpuReading;
  using sfs::sim::spare_cores_between;
  const CpuReading before{10.0, 100.0, 5.0};
  // A quarter second on one thread: 0.2 s spare is 0.8 cores.
  EXPECT_NEAR(spare_cores_between(before, {10.2, 100.5, 5.25}, 0.25), 0.8, 1e-12);
  // The run's own idle workers spinning (its CPU time beyond its one thread's) are spare.
  EXPECT_NEAR(spare_cores_between(before, {10.0, 100.5, 5.5}, 0.25), 1.0, 1e-12);
  // One thread that did not get its whole core adds nothing, and takes nothing off.
  EXPECT_NEAR(spare_cores_between(before, {10.0, 100.5, 5.1}, 0.25), 0.0, 1e-12);
  // A total that does not grow by this run's own thread is no count (a sandbox's zeros).
  EXPECT_LT(spare_cores_between({0.0, 0.0, 5.0}, {0.0, 0.0, 5.25}, 0.25), 0.0);
  EXPECT_LT(spare_cores_between(before, {10.1, 100.1, 5.25}, 0.25), 0.0);
  // The limit is half a core over the span: 0.125 s in a quarter second.
  EXPECT_LT(spare_cores_between(before, {10.1, 100.124, 5.25}, 0.25), 0.0);
  EXPECT_NEAR(spare_cores_between(before, {10.1, 100.126, 5.25}, 0.25), 0.4, 1e-12);
  // Unknown, going back, or no span: no reading.
  for (const CpuReading after : {CpuReading{}, CpuReading{9.0, 100.5, 5.25}, CpuReading{10.2, 99.0, 5.25},
                                 CpuReading{10.2, 100.5, 4.0}})
    EXPECT_LT(spare_cores_between(before, after, 0.25), 0.0);
  EXPECT_LT(spare_cores_between(CpuReading{}, {10.2, 100.5, 5.25}, 0.25), 0.0);
  EXPECT_LT(spare_cores_between(before, {10.2, 100.5, 5.25}, 0.0), 0.0);
}

TEST(TeamGovernor, WithNoCoreSpareRunsOneThreadWithoutProbingTheFullTeam) {
  using sfs::sim::TeamChoice;
  const std::int64_t stretch = TeamChoice::probe_steps * TeamChoice::exploit_probes;
  // Only the first probe of one thread waits for a reading.
  TeamChoice c(2);
  EXPECT_TRUE(c.wants_spare());
  c.spare_seen(0.02);  // every other core taken
  c.measured(1.0e-3);
  EXPECT_FALSE(c.probing());
  EXPECT_EQ(c.chosen(), 1);
  EXPECT_EQ(c.next().threads, 1);
  EXPECT_EQ(c.next().steps, stretch);
  EXPECT_FALSE(c.wants_spare());
  // Stretch after stretch, while no core is spare: never a probe of the full team.
  for (int k = 0; k < 5; ++k) {
    c.spare_seen(0.1);
    EXPECT_FALSE(c.core_freed());
    c.measured(1.1e-3);
    EXPECT_FALSE(c.probing());
    EXPECT_EQ(c.next().threads, 1);
    EXPECT_EQ(c.next().steps, stretch);
  }
  // The stretch's own time is now one thread's: a window 1.5x slower than it is a change.
  EXPECT_FALSE(c.machine_changed(1.6e-3));
  EXPECT_TRUE(c.machine_changed(1.7e-3));
  // The other process leaves: half a core more than at the choice ends the stretch, and the
  // full team is probed next (one thread's time is the stretch's, as fresh as a probe).
  c.spare_seen(0.55);
  EXPECT_FALSE(c.core_freed());  // 0.45 more than the 0.1 it was chosen at
  c.spare_seen(0.65);
  EXPECT_TRUE(c.core_freed());
  c.end_stretch(1.0e-3);
  EXPECT_TRUE(c.probing());
  EXPECT_EQ(c.next().threads, 2);
  c.measured(0.6e-3);
  EXPECT_EQ(c.chosen(), 2);
  // On the full team nothing reads spare cores: core_freed never ends its stretch.
  c.spare_seen(2.0);
  EXPECT_FALSE(c.core_freed());
}

TEST(TeamGovernor, WithSomeCoreSpareProbesAsWithoutAReading) {
  using sfs::sim::TeamChoice;
  for (const double spare : {-1.0, TeamChoice::busy_spare, 0.4, 0.7}) {
    TeamChoice c(2);
    c.spare_seen(spare);
    c.measured(1.0e-3);
    EXPECT_TRUE(c.probing()) << spare;
    EXPECT_EQ(c.next().threads, 2) << spare;
    // The full team loses wide (half a core is not enough): one thread, chosen at that reading.
    c.measured(2.0e-3);
    EXPECT_EQ(c.chosen(), 1);
    // Only half a core more than at the choice (or than the stretch's first reading, when
    // there was none) frees the machine.
    const double base = spare < 0.0 ? 0.3 : spare;
    c.spare_seen(base);
    c.spare_seen(base + 0.45);
    EXPECT_FALSE(c.core_freed()) << spare;
    c.spare_seen(base + 0.55);
    EXPECT_TRUE(c.core_freed()) << spare;
    // A stretch that ends with a reading above busy_spare probes the full team again.
    c.measured(1.0e-3);
    EXPECT_EQ(c.next().threads, 2) << spare;
  }
  // A stretch of one thread with no reading of its own does not keep an old one: after a busy
  // reading, an unknown one probes the full team.
  TeamChoice c(2);
  c.spare_seen(0.1), c.measured(1.0e-3);
  EXPECT_EQ(c.chosen(), 1);
  EXPECT_FALSE(c.probing());
  c.spare_seen(-1.0), c.measured(1.0e-3);
  EXPECT_EQ(c.next().threads, 2);
  // Only the first probe of one thread waits for a reading, not one after a full team's stretch.
  c.measured(0.5e-3);
  EXPECT_EQ(c.chosen(), 2);
  c.measured(0.5e-3);
  EXPECT_EQ(c.next().threads, 1);
  EXPECT_TRUE(c.probing());
  EXPECT_FALSE(c.wants_spare());
  // A full team of one reads nothing.
  TeamChoice one(1);
  EXPECT_FALSE(one.wants_spare());
  one.spare_seen(0.0);
  EXPECT_FALSE(one.core_freed());
}

TEST(TeamGovernor, OnABusyMachineRunsOnlyOneThreadUntilACoreFrees) {
  // TeamGovernor::run on clocks of its own: each step costs by the team it ran on, and the
  // machine's spare CPU time grows at `spare` cores, 0 while another process takes the other
  // core, 1 once it has left.
  const Threads scope(2);
  System s = pile();
  std::int64_t counted = s.steps();
  double now = 0.0, spare_seconds = 0.0, spare = 0.0;
  // The machine's count: its total grows by two cores, this process's by the one thread.
  const auto cpu = [&] { return sfs::sim::CpuReading{spare_seconds, 2.0 * now, now}; };
  const double per_step[3] = {0.0, 1.0e-3, 0.6e-3};
  const auto clock = [&] {
    const double dt = static_cast<double>(s.steps() - counted) * per_step[omp_get_max_threads()];
    now += dt, spare_seconds += dt * spare;
    counted = s.steps();
    return now;
  };
  sfs::sim::TeamGovernor team(clock, cpu);
  // The first probe runs on to 250 steps, a quarter of a second, for its reading: no core
  // spare, so the full team is never run, however long.
  team.run(s, 200);
  EXPECT_EQ(team.single_thread_steps(), 200);
  team.run(s, 9000);
  EXPECT_EQ(team.single_thread_steps(), 9200);
  EXPECT_EQ(team.choice().chosen(), 1);
  // The other process leaves: within two readings' spans (each at least 250 steps, ending
  // at a piece's end, so 400 here; the first may straddle the change) the stretch ends, the
  // full team's probe wins, and the run goes on two threads.
  spare = 1.0;
  team.run(s, 1000);
  EXPECT_EQ(team.choice().chosen(), 2);
  EXPECT_LE(team.single_thread_steps(), 9200 + 2 * 400);
}

TEST(TeamGovernor, ProbesTheFullTeamNowAndThenHoweverBusyTheCoresRead) {
  using sfs::sim::TeamChoice;
  const std::int64_t stretch = TeamChoice::probe_steps * TeamChoice::exploit_probes;
  // The backstop's probe of the full team loses, wins narrowly, or wins wide (1.3x).
  for (const double full : {2.0e-3, 0.9e-3, 0.6e-3}) {
    TeamChoice c(2);
    c.spare_seen(0.0);
    c.measured(1.0e-3);
    // Unprobed stretches of one thread, up to the backstop; then a probe of the full team.
    std::int64_t unprobed = 0;
    while (!c.probing()) {
      ASSERT_EQ(c.next().threads, 1);
      unprobed += c.next().steps;
      ASSERT_LE(unprobed, TeamChoice::backstop_steps + stretch);
      c.spare_seen(0.0);
      c.measured(1.0e-3);
    }
    EXPECT_GE(unprobed, TeamChoice::backstop_steps);
    EXPECT_EQ(c.next().threads, 2);
    c.measured(full);
    if (full > 1.0e-3) {
      // It loses: one thread, and unprobed stretches again, the count started afresh.
      EXPECT_EQ(c.chosen(), 1);
      c.spare_seen(0.0), c.measured(1.0e-3);
      EXPECT_FALSE(c.probing());
      EXPECT_EQ(c.next().threads, 1);
      continue;
    }
    // It wins: after the full team's stretch, one thread's probe reads as busy as ever.
    EXPECT_EQ(c.chosen(), 2);
    c.measured(full);
    EXPECT_EQ(c.next().threads, 1);
    c.spare_seen(0.0), c.measured(1.0e-3);
    if (full * TeamChoice::wide_margin < 1.0e-3) {
      // A wide win where the reading said busy: readings are not trusted any more, and the
      // full team is probed.
      EXPECT_TRUE(c.probing());
      EXPECT_EQ(c.next().threads, 2);
    } else {
      // A narrow one is no proof: the reading still keeps one thread unprobed.
      EXPECT_FALSE(c.probing());
      EXPECT_EQ(c.next().threads, 1);
    }
  }
}

TEST(TeamGovernor, ACoreFreesOnlyWhereTheFullTeamLackedCores) {
  using sfs::sim::TeamChoice;
  // One thread chosen with every core spare (a small cell on an idle machine): readings that
  // drift by more than half a core end nothing, on two cores or on sixteen.
  for (const int cores : {2, 16}) {
    TeamChoice c(cores);
    const double idle = cores - 1.0;
    c.spare_seen(idle), c.measured(1.0e-3), c.measured(2.0e-3);
    ASSERT_EQ(c.chosen(), 1);
    c.spare_seen(idle + 0.9);
    EXPECT_FALSE(c.core_freed()) << cores;
  }
  // Sixteen threads with three cores spare at the choice: four more free the machine.
  TeamChoice c(16);
  c.spare_seen(3.0), c.measured(1.0e-3), c.measured(2.0e-3);
  ASSERT_EQ(c.chosen(), 1);
  c.spare_seen(3.4);
  EXPECT_FALSE(c.core_freed());
  c.spare_seen(3.6);
  EXPECT_TRUE(c.core_freed());
}

TEST(TeamGovernor, AStretchCutShortBeforeItsFirstReadingKeepsTheBusyReadingBeforeIt) {
  // TeamGovernor::run on clocks of its own (as in OnABusyMachineRunsOnlyOneThreadUntilACoreFrees)
  // on a busy machine. A one-thread stretch that the machine cuts short (a window 2x slower
  // than its choice) before it has a reading of its own keeps the busy reading before it: the
  // next stretch is one thread's again, not a probe of the full team, which on a busy machine
  // costs (the `whole` flag of TeamGovernor::end_stretch).
  const Threads scope(2);
  System s = pile();
  std::int64_t counted = s.steps();
  double now = 0.0, spare_seconds = 0.0;
  bool counts_stall = false;  // the kernel's counts stop moving: no span gives a reading
  sfs::sim::CpuReading last{};
  const auto cpu = [&] {
    if (!counts_stall) last = sfs::sim::CpuReading{spare_seconds, 2.0 * now, now};
    return last;
  };
  double per_step[3] = {0.0, 0.2e-3, 0.12e-3};
  const auto clock = [&] {
    now += static_cast<double>(s.steps() - counted) * per_step[omp_get_max_threads()];
    counted = s.steps();
    return now;
  };
  sfs::sim::TeamGovernor team(clock, cpu);
  // The first probe reads no core spare after a quarter of a second (1250 steps here); one
  // thread's stretch follows, which by step 2000 has run under 0.25 s: no reading of its own.
  team.run(s, 2000);
  ASSERT_EQ(team.single_thread_steps(), 2000);
  ASSERT_EQ(team.choice().chosen(), 1);
  // Now its steps take twice as long, and no span gives a reading: within two windows
  // (JudgedWindow, 400 steps) the stretch is cut, and the next one is one thread's again.
  counts_stall = true;
  per_step[1] = 0.4e-3;
  team.run(s, 1200);
  EXPECT_EQ(team.single_thread_steps(), team.steps());
  EXPECT_EQ(team.choice().chosen(), 1);
}
