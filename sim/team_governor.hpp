#pragma once
// The team of threads a run's steps go on, chosen by how fast each team is on this machine now
// (docs/design.md §6): a workstation is rarely idle, and when another process takes a core, a
// team of two waits for its slower thread at every step and can run slower than one thread.
// Any thread count gives the same bits, so the team may change between any two steps. Every so
// often the governor times a stretch of steps on one thread and then one on the full team, and
// runs on with the faster; a probe that already loses wide to the other team's latest time is
// cut short, and while the same team keeps winning by a wide margin it probes less and less
// often, so that neither an idle machine nor a busy one loses much to the probes. While it runs
// on one thread it also reads the machine's spare CPU time (sim/spare_cores.hpp): with no core
// to spare it does not probe the full team (but for a rare backstop), and when a core frees up
// it probes at once.
#include <cstdint>
#include <functional>

#include "sim/spare_cores.hpp"
#include "sim/system.hpp"

namespace sfs::sim {

/// The decision alone, from measured times (so that it can be tested without a clock).
class TeamChoice {
public:
  explicit TeamChoice(int full_team) : full_(full_team) {}

  /// The team for the next stretch and how many steps it lasts.
  struct Stretch {
    int threads;
    std::int64_t steps;
  };
  [[nodiscard]] Stretch next() const;
  /// The seconds the stretch given by next() took per step.
  void measured(double seconds_per_step);
  /// Whether the probe under way, at this many seconds per step over its first `steps` steps,
  /// already loses wide (wide_margin) to the other team's latest time: then it ends there, and
  /// that time is measured() as its result. Only once it has run cut_steps steps, and never on
  /// the first comparison's first probe (there is no other time yet).
  [[nodiscard]] bool probe_lost(double seconds_per_step, std::int64_t steps) const;
  /// Whether a part of the stretch given by next(), at this many seconds per step, ran so much
  /// slower than the chosen team did in its probe that the machine has changed: then the
  /// stretch ends there (end_stretch) and the teams are probed again.
  [[nodiscard]] bool machine_changed(double seconds_per_step) const;
  /// Ends the stretch early; the window that showed the change, at this many seconds per step,
  /// becomes the chosen team's latest time.
  void end_stretch(double seconds_per_step);

  /// The spare cores (spare_core_seconds() per second) over the latest span of at least
  /// spare_span seconds run on one thread, or a negative number when the stretch of one thread
  /// about to be measured() had no such span (or the machine does not say).
  void spare_seen(double cores);
  /// Whether a one-thread stretch (chosen by a comparison, or run unprobed for want of spare
  /// cores) now sees freed_spare more spare cores than when it was chosen (or than in its first
  /// span, when that was not known), where the full team then lacked cores: another process
  /// has left, so the stretch ends (end_stretch) and the full team is probed.
  [[nodiscard]] bool core_freed() const;
  /// Whether the one-thread probe under way should run on until it has a spare-core reading:
  /// only before the first comparison, where that reading spares a busy machine the first probe
  /// of the full team.
  [[nodiscard]] bool wants_spare() const { return full_ > 1 && phase_ == Phase::probe_single && full_time_ == 0.0; }

  [[nodiscard]] int full_team() const { return full_; }
  /// The team the last comparison chose.
  [[nodiscard]] int chosen() const { return chosen_; }

  /// Whether the stretch given by next() is a probe (the governor then runs it in pieces of at
  /// most cut_steps steps and checks probe_lost after each).
  [[nodiscard]] bool probing() const { return phase_ != Phase::run_chosen; }

  /// Steps of each probe (one thread first, then the full team, so that the full team's probe,
  /// the one that costs on a busy machine, can be cut against a fresh time of one thread; after
  /// a stretch on one thread, whose time is as fresh, the full team's alone); the
  /// stretch run on the chosen team between probes starts at
  /// exploit_probes probes' worth and doubles while the same team keeps winning by more than
  /// wide_margin (a first win of the full team counts as such: an idle machine is the usual
  /// case): up to max_backoff times for the full team, max_single_backoff times for one thread.
  /// One thread's stretches stay shorter because nothing in them shows the other process
  /// leaving (one thread does not slow down when a core frees up): a freed machine runs on
  /// one thread for at most 16000 steps.
  static constexpr std::int64_t probe_steps = 200;
  static constexpr std::int64_t exploit_probes = 20;
  static constexpr int max_backoff = 5;
  static constexpr int max_single_backoff = 2;
  static constexpr double wide_margin = 1.3;
  /// A stretch on the chosen team ends early when a window of it (JudgedWindow) is this much
  /// slower than the chosen team's probe (another process took a core meanwhile).
  static constexpr double changed_margin = 1.5;
  /// A probe runs at least this many steps before probe_lost may cut it: on a busy machine the
  /// full team runs at 0.41-0.65 of one thread's speed, and a whole probe of it cost up to
  /// about 290 extra steps' time where a cut one costs about 60. Shorter pieces are noisier: a
  /// false cut on an idle machine (the full team 2.5x slower than usual over its first 50
  /// steps) costs one thread's stretch of 4000 steps; none was seen in a whole `linear` build.
  static constexpr std::int64_t cut_steps = 50;
  /// With fewer spare cores than this after one thread's probe or stretch, the full team is
  /// not probed (until backstop_steps) and one thread runs on (a stretch as after a close
  /// comparison): every other core is taken by other processes, and a team with fixed ranges
  /// that joins at every step runs at the pace of its thread that shares a core (a team of two
  /// at 0.41-0.65 of one thread's speed on this project's machine; a large team might still
  /// win at half speed, which only the backstop finds). Niced processes count as spare (spare_core_seconds), so a
  /// background job at a low priority does not keep a run on one thread.
  static constexpr double busy_spare = 0.25;
  /// A one-thread stretch ends when this many more cores are spare than when it was chosen.
  static constexpr double freed_spare = 0.5;
  /// The shortest span over which spare cores are read: the kernel counts CPU time in ticks of
  /// 10 ms on each core, so that 0.25 s reads to within about 0.1 core on two cores (the error
  /// grows with the count of cores).
  static constexpr double spare_span = 0.25;
  /// The first probe of one thread runs on for at most this many steps to get its reading.
  static constexpr std::int64_t max_first_probe_steps = probe_steps * exploit_probes;
  /// However busy the cores read, the full team is probed after about this many steps on one
  /// thread without a probe (the full team's longest stretch): a reading can be low where a
  /// second thread would still get a core (a job at SCHED_IDLE, or in a cgroup of low weight,
  /// yields its core but counts as busy). A probe that the full team wins wide while the
  /// reading said busy ends the trust in readings for the rest of the run: it probes as
  /// without them. The steps are counted as the stretches were planned, so a stretch cut short
  /// brings the backstop sooner.
  static constexpr std::int64_t backstop_steps = probe_steps * exploit_probes << max_backoff;

private:
  enum class Phase { probe_single, probe_full, run_chosen };
  int full_;
  int chosen_ = full_;
  Phase phase_ = Phase::probe_single;
  /// Each team's latest seconds per step (its probe, or its last whole stretch; 0: none yet).
  double single_time_ = 0.0, full_time_ = 0.0;
  double chosen_time_ = 0.0;  ///< the chosen team's time in the comparison that chose it
  int backoff_ = 0;
  /// The team that won the last comparison by a wide margin (0: it was close); before the
  /// first, the full team, as on an idle machine.
  int last_wide_ = full_;
  double spare_ = -1.0;     ///< spare cores in the latest span of one thread (negative: not known)
  double baseline_ = -1.0;  ///< spare cores when one thread was chosen, or in its stretch's first span
  std::int64_t unprobed_steps_ = 0;  ///< one thread's steps since the full team's last probe, about
  bool trust_spare_ = true;          ///< false once the full team won where the reading said busy

  /// One thread runs on without a probe of the full team: no core is spare.
  void run_single_unprobed();
  [[nodiscard]] bool read_busy() const { return spare_ >= 0.0 && spare_ < busy_spare; }
  [[nodiscard]] bool cores_busy() const { return trust_spare_ && read_busy() && unprobed_steps_ < backstop_steps; }
};

/// The chosen team's time per step over windows of at least two probes' length, whatever the
/// lengths of the runs that make them up: a shorter stretch of time says little on a shared
/// machine, whose speed swings from one second to the next, and each false alarm costs a
/// probe of the losing team.
class JudgedWindow {
public:
  static constexpr std::int64_t steps = 2 * TeamChoice::probe_steps;
  /// Adds a run of n steps in the given seconds; returns the window's seconds per step once
  /// it holds at least `steps` steps (and starts a new window), else a negative number.
  double add(double seconds, std::int64_t n) {
    seconds_ += seconds, steps_ += n;
    if (steps_ < steps) return -1.0;
    const double per_step = seconds_ / static_cast<double>(steps_);
    restart();
    return per_step;
  }
  /// A new stretch starts a new window.
  void restart() { seconds_ = 0.0, steps_ = 0; }

private:
  double seconds_ = 0.0;
  std::int64_t steps_ = 0;
};

/// Seconds on the steady clock: the governor's clock.
[[nodiscard]] double steady_seconds();

/// Runs s's steps on the team TeamChoice picks (a full team of omp_get_max_threads() at
/// construction; with one thread it only runs). Restores that team when it dies.
class TeamGovernor {
public:
  /// clock: seconds, read before and after each piece of steps; cpu: the machine's CPU-time
  /// counts (a test gives its own of each).
  explicit TeamGovernor(std::function<double()> clock = steady_seconds,
                        std::function<CpuReading()> cpu = read_cpu);
  ~TeamGovernor();
  TeamGovernor(const TeamGovernor&) = delete;
  TeamGovernor& operator=(const TeamGovernor&) = delete;

  /// s.run(steps), in stretches on the teams chosen for them; a probe is cut short once it
  /// loses wide (TeamChoice::probe_lost), and a stretch on the chosen team when a window
  /// (JudgedWindow) of it runs much slower than the probe did.
  void run(System& s, std::int64_t steps);
  /// One step (System::step) on the current team.
  void step(System& s) { run(s, 1); }

  /// Steps run on a single thread while a larger team was asked for.
  [[nodiscard]] std::int64_t single_thread_steps() const { return single_steps_; }
  [[nodiscard]] std::int64_t steps() const { return steps_; }
  [[nodiscard]] const TeamChoice& choice() const { return choice_; }

private:
  /// A reading of the spare cores, once the current span of one thread's steps, ending at the
  /// clock's `now`, is spare_span long; the next span starts there.
  void read_spare(double now);
  /// Ends the current stretch: the window that showed a change (judged > 0), or the stretch's
  /// own time per step, is measured; whole: it ran to its end (or was a probe cut short).
  void end_stretch(double judged, bool whole);

  TeamChoice choice_;
  std::function<double()> clock_;
  std::function<CpuReading()> cpu_;
  /// The CPU-time counts and the clock at the start of the current span of one thread's steps.
  CpuReading spare_mark_;
  double spare_mark_time_ = 0.0;
  bool spare_marked_ = false;      ///< whether the current stretch reads spare cores at all
  bool spare_in_stretch_ = false;  ///< whether the current stretch has given a reading
  std::int64_t left_in_stretch_ = 0;  ///< steps of the current stretch still to run
  int threads_ = 1;                   ///< the current stretch's team
  double stretch_seconds_ = 0.0;      ///< time spent in the current stretch so far
  std::int64_t stretch_steps_ = 0;
  JudgedWindow window_;               ///< the current stretch's steps since it was last judged
  std::int64_t single_steps_ = 0, steps_ = 0;
};

}  // namespace sfs::sim
