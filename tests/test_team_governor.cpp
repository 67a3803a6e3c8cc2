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
    sfs::sim::TeamGovernor team([&] {
      now += static_cast<double>(s.steps() - counted) * per_step[omp_get_max_threads()];
      counted = s.steps();
      return now;
    });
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
  sfs::sim::TeamGovernor team;
  team.run(s, 250), team.step(s), team.run(s, 449);
  // One thread's probe first, then at least cut_steps on the full team.
  EXPECT_EQ(team.steps(), 700);
  EXPECT_GE(team.single_thread_steps(), 200);
  EXPECT_LE(team.single_thread_steps(), 700 - sfs::sim::TeamChoice::cut_steps);
  EXPECT_TRUE(identical(plain, s));
}
