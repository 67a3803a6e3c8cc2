// Side-by-side speed of this engine and LAMMPS (Debian's lmp, gran/hertz/history) on the
// same dense, sheared split-bottom packing with the paper's contact parameters and the
// same skin and time step. Prints grain-steps per second for each on 1 thread/process and
// on 2, and their ratios, as the medians of several rounds (this machine shares its cores,
// and its speed changes from minute to minute: each round runs every case back to back, so
// that a disturbed stretch hits both sides of a ratio alike).
// Each round also runs two single-thread copies of each engine at once, one per core: the
// throughput the two cores give this workload with no parallel overhead at all, the
// ceiling a 2-thread run is measured against (on a machine whose memory throughput per
// core drops when both cores work, or whose cores are shared, it sits below 2x one core),
// and, for the ratio of the two, the same two in turns of a fraction of a second.
// And each round ends with a busy machine: another CPU-bound process (bench/busy_core.hpp)
// takes a core while this engine runs as `sfsreport --threads 1` and `--threads 2` do
// (through the team governor, sim/team_governor.hpp), the two in turns of a fraction of a
// second so that they see the same machine, and on two threads without the governor.
// Usage: bench_vs_lammps [grains=10000] [steps=3000] [rounds=5 | all [rounds=5]]
//        bench_vs_lammps GRAINS STEPS ours [threads]    this engine alone, with its timers
//        bench_vs_lammps GRAINS STEPS lammps [procs]    LAMMPS alone (bench/ab_paired.sh)
//        bench_vs_lammps GRAINS STEPS share [rounds]    2 threads against 2 copies in turns, per round
//        bench_vs_lammps GRAINS STEPS busy [rounds]     the busy-machine rounds alone
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <omp.h>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include "core/preset.hpp"
#include "core/sha256.hpp"
#include "sim/cell_builder.hpp"
#include "bench/bench_args.hpp"
#include "bench/busy_core.hpp"
#include "bench/lammps_rate.hpp"
#include "lammps/io.hpp"
#include "sim/preset_checks.hpp"
#include "sim/team_governor.hpp"

namespace fs = std::filesystem;
using sfs::sim::System;

namespace {

/// A dense pile sheared for a while: prepared with soft contacts (fast), then switched to
/// the paper's k_n = 2e5, gamma_n = 50, dt = 1e-4, relaxed under drag, and sheared at
/// V = 0.5 for 0.5 t0.
std::vector<std::string> soft_overrides(std::int64_t grains) {
  const double width = 40.0, length = 10.0;
  const double layer = (width / 1.05) * (length / 1.05);
  const double box = 4.0 + 1.05 * static_cast<double>(grains) / layer * 1.1;
  return {"geometry.grains=" + std::to_string(grains),
                                   "geometry.box_height=" + std::to_string(box),
                                   "geometry.linear.width_x=40", "geometry.linear.length_y=10",
                                   "material.kn=2e4", "material.gamma_n=12.56", "integration.dt=2.5e-4",
                                   "driving.velocity=0.5"};
}

std::vector<std::string> paper_overrides(std::int64_t grains) {
  auto paper = soft_overrides(grains);
  paper[4] = "material.kn=2e5", paper[5] = "material.gamma_n=50", paper[6] = "integration.dt=1e-4";
  return paper;
}

System prepare(std::int64_t grains) {
  const auto soft = soft_overrides(grains);
  const auto ps = sfs::sim::validated_preset(sfs::load_preset_json("quick", soft));
  System s = sfs::sim::build_cell(ps);
  s.setup();
  s.set_damping(1.0);
  s.run(28000);  // settle under drag, 7 t0
  s.set_damping(0.0);

  const auto pp = sfs::sim::validated_preset(sfs::load_preset_json("quick", paper_overrides(grains)));
  System d(sfs::sim::system_config(pp));
  d.particles() = s.particles();
  d.setup();
  d.set_damping(2.0);
  d.run(15000);  // relax the soft pile's overlaps, 1.5 t0
  d.set_damping(0.0);
  d.reset_time();
  sfs::sim::set_driving(d, pp);
  d.setup();
  d.run(5000);  // shear 0.5 t0
  return d;
}

/// The prepared packing, from the checkpoint SFS_BENCH_STATE names when it exists
/// (written there otherwise): repeated A/B runs then skip the preparation.
System load_or_prepare(std::int64_t grains) {
  const char* cache = std::getenv("SFS_BENCH_STATE");
  const std::string tag = "bench_vs_lammps packing of " + std::to_string(grains) + " grains";
  if (cache != nullptr && fs::exists(cache)) {
    const auto pp = sfs::sim::validated_preset(sfs::load_preset_json("quick", paper_overrides(grains)));
    System d(sfs::sim::system_config(pp));
    sfs::sim::set_driving(d, pp);
    if (d.load(cache) != tag)
      throw std::runtime_error(std::string("SFS_BENCH_STATE '") + cache + "' is not a " + tag);
    return d;
  }
  System d = prepare(grains);
  if (cache != nullptr) d.save(cache, tag);
  return d;
}

/// How a run of this engine is driven: System::run on a fixed team, or through the team
/// governor as the tool's drive is (sfsreport --threads N).
enum class Drive { fixed_team, governed };

/// Seconds on the steady clock since t0.
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// A fresh copy of the prepared packing, driven as between samples (sim/simulation.cpp), on
/// `threads` threads, its caches and the thread pool warmed by a first few steps.
System warm_copy(const System& base, int threads) {
  omp_set_num_threads(threads);
  System s(base.config());
  s.particles() = base.particles();
  s.walls() = base.walls();
  s.reset_time();
  s.keep_contact_forces(false);
  s.setup();
  s.run(200);
  return s;
}

/// The rate of this engine on `threads` threads; a governed run adds the steps it ran on more
/// than one thread to *team_steps when that is given.
double our_rate(const System& base, int threads, std::int64_t steps, bool show_timers = false,
                Drive drive = Drive::fixed_team, std::int64_t* team_steps = nullptr) {
  System s = warm_copy(base, threads);
  const auto t0 = std::chrono::steady_clock::now();
  if (drive == Drive::governed) {
    sfs::sim::TeamGovernor team;  // restores the team of `threads` when it ends
    team.run(s, steps);
    if (team_steps != nullptr && threads > 1) *team_steps += team.steps() - team.single_thread_steps();
  } else {
    s.run(steps);
  }
  const double el = seconds_since(t0);
  if (show_timers) {
    // A digest of the final state: an A/B comparison of two builds shows whether a change
    // kept the bits (the same for every thread count).
    const auto& q = s.particles();
    std::string bytes;
    for (const auto* v : {&q.x, &q.y, &q.z, &q.vx, &q.vy, &q.vz, &q.wx, &q.wy, &q.wz})
      bytes.append(reinterpret_cast<const char*>(v->data()), v->size() * sizeof(double));
    std::printf("%d thread(s): state digest %.16s, %lld contacts at the end (%lld at the Coulomb cap)\n", threads,
                sfs::sha256_hex(bytes).c_str(), static_cast<long long>(s.last_stats().contacts),
                static_cast<long long>(s.last_stats().sliding));
    const auto& t = s.timers();
    std::printf("%d thread(s), %.2f s: force regions (with both half kicks, drift, walls, checks, "
                "packing) %.2f, first half alone %.2f, rebuilds %.2f (%lld), filters %.2f s (%lld)\n",
                threads, el, t.forces, t.first_half, t.rebuild, static_cast<long long>(t.rebuilds),
                t.filter, static_cast<long long>(t.filters));
  }
  return static_cast<double>(s.free_grains()) * static_cast<double>(steps) / el;
}


/// Two copies of `rate(copy)` at once on their own threads (each engine single-threaded):
/// their rates summed.
template <class Rate>
double two_copies_at_once(const Rate& rate) {
  double r[2] = {0, 0};
  std::thread other([&] { r[1] = rate(1); });
  r[0] = rate(0);
  other.join();
  return r[0] + r[1];
}

/// Each case's rate over the rounds, and its median.
struct Rounds {
  std::vector<double> rate;
  [[nodiscard]] double median() const { return sfs::bench::median(rate); }
};

/// The median of the rounds' own ratios a[r] / b[r].
double median_ratio(const Rounds& a, const Rounds& b) {
  Rounds q;
  for (std::size_t r = 0; r < a.rate.size() && r < b.rate.size(); ++r) q.rate.push_back(a.rate[r] / b.rate[r]);
  return q.median();
}

/// `steps` steps for each of two sides, in turns of at most turn_steps: a(n) and b(n) each run n
/// steps of their side, in the order a b b a a b b a ... (b a a b ... when b_first), so that
/// neither side always follows the other.
template <class SideA, class SideB>
void take_turns(std::int64_t steps, std::int64_t turn_steps, bool b_first, const SideA& a, const SideB& b) {
  for (std::int64_t done = 0, k = 0; done < steps; done += turn_steps, ++k) {
    const std::int64_t n = std::min(turn_steps, steps - done);
    if ((k % 2 != 0) != b_first) b(n), a(n);
    else a(n), b(n);
  }
}

/// Two threads against two single-thread copies at once (item 1 of the speed issue), in turns:
/// one copy of the packing on a team of two, and two more copies, one thread each (the first on
/// the calling thread, the second on a std::thread of its own), take turns of turn_steps steps
/// in the order 2 C C 2 2 C ... (C 2 2 C ... in the next round), so that both see the same
/// machine. The copies' throughput is as two_copies_at_once's: each copy's rate over its own
/// time, summed (a copy that ends its turn first does not wait on the other's clock). Run one
/// after the other, the two sides of this ratio swung by tens of per cent from round to round
/// (0.50 to 1.43 at 44b3222).
struct ShareTurns {
  static constexpr std::int64_t turn_steps = 500;
  /// Runs of this many times the other runs' steps: with the bench's 3000 steps, six turns
  /// each, the rounds spread far wider than with 12000 (measured with 4ba36af's timing of the
  /// copies, bench/README.md).
  static constexpr std::int64_t run_factor = 4;
  Rounds two, copies;
  void run(const System& base, std::int64_t steps) {
    steps *= run_factor;
    System team = warm_copy(base, 2);
    System copy[2] = {warm_copy(base, 1), warm_copy(base, 1)};
    double team_seconds = 0.0, copy_seconds[2] = {0.0, 0.0};
    const auto team_turn = [&](std::int64_t n) {
      omp_set_num_threads(2);
      const auto t0 = std::chrono::steady_clock::now();
      team.run(n);
      team_seconds += seconds_since(t0);
    };
    const auto copies_turn = [&](std::int64_t n) {
      // A new thread starts with the default team size, so each copy asks for one thread.
      const auto one = [&, n](int c) {
        omp_set_num_threads(1);
        const auto t0 = std::chrono::steady_clock::now();
        copy[c].run(n);
        copy_seconds[c] += seconds_since(t0);
      };
      std::thread other(one, 1);
      one(0);
      other.join();
    };
    take_turns(steps, turn_steps, two.rate.size() % 2 != 0, team_turn, copies_turn);
    omp_set_num_threads(2);
    const double grain_steps = static_cast<double>(base.free_grains()) * static_cast<double>(steps);
    two.rate.push_back(grain_steps / team_seconds);
    copies.rate.push_back(grain_steps / copy_seconds[0] + grain_steps / copy_seconds[1]);
  }
  [[nodiscard]] double share() const { return two.rate.back() / copies.rate.back(); }
};

/// A governed run (as `sfsreport --threads N` drives) that goes on in turns with another:
/// its own copy of the packing and its own governor, kept from one turn to the next, and the
/// team the governor last set, restored at the start of each of its turns (the other run sets
/// its own in between).
struct GovernedTurns {
  System s;
  std::unique_ptr<sfs::sim::TeamGovernor> team;
  int omp_team;
  double seconds = 0.0;  ///< wall time of its turns
  std::int64_t steps = 0;
  GovernedTurns(const System& base, int threads) : s(warm_copy(base, threads)), omp_team(threads) {
    team = std::make_unique<sfs::sim::TeamGovernor>();  // its full team: `threads`
  }
  void turn(std::int64_t n) {
    omp_set_num_threads(omp_team);
    const auto t0 = std::chrono::steady_clock::now();
    team->run(s, n);
    seconds += seconds_since(t0);
    steps += n;
    omp_team = omp_get_max_threads();
  }
  [[nodiscard]] double rate() const { return static_cast<double>(s.free_grains()) * static_cast<double>(steps) / seconds; }
};

/// The busy-machine round: a core taken by another process while this engine runs as
/// `--threads 1`, `--threads 2` and on two threads without the governor, each for
/// busy_run_factor times the other runs' steps: the governor's first probes are part of
/// every run, as they are of a user's, and a run of a few seconds would weigh them as no
/// user's run does.
struct BusyRound {
  static constexpr std::int64_t busy_run_factor = 4;
  /// `--threads 1` and `--threads 2` take turns of this many steps (a quarter to half a second
  /// here), so that both run in the same machine state: this machine's speed swings by tens of
  /// per cent from one run of seconds to the next, more than anything that tells the two
  /// thread counts apart, and consecutive runs put those swings into the ratio whole.
  static constexpr std::int64_t turn_steps = 500;
  Rounds one, two_governed, two_fixed;
  /// The steps `--threads 2` ran on two threads, and all its steps, over the rounds.
  std::int64_t team_steps = 0, governed_steps = 0;
  /// One round: the two governed runs in turns, in the order 1 2 2 1 1 2 2 1 ... (2 1 1 2 ...
  /// in the next round), so that neither always follows the other; then (before them, in the
  /// next round) the two threads without the governor, alone. That run stays out of the turns:
  /// the governor of `--threads 2` reads the machine's spare cores over spans that also cover
  /// the other run's turns, and two threads of its own would read as a core spare.
  void run(const System& s, std::int64_t steps) {
    steps *= busy_run_factor;
    const sfs::bench::BusyCore busy;
    const bool two_first = one.rate.size() % 2 != 0;
    const auto fixed = [&] { two_fixed.rate.push_back(our_rate(s, 2, steps)); };
    if (two_first) fixed();
    {
      // Built in the order they start in, which takes turns by round: in a check of
      // `--threads 1` against itself, the copy built first ran about 2 % faster while the
      // grains' columns had the allocator's alignment (before sim/cache_aligned.hpp).
      std::optional<GovernedTurns> single, pair;
      if (two_first) pair.emplace(s, 2), single.emplace(s, 1);
      else single.emplace(s, 1), pair.emplace(s, 2);
      take_turns(steps, turn_steps, two_first, [&](std::int64_t n) { single->turn(n); },
                 [&](std::int64_t n) { pair->turn(n); });
      one.rate.push_back(single->rate());
      two_governed.rate.push_back(pair->rate());
      governed_steps += pair->steps;
      team_steps += pair->team->steps() - pair->team->single_thread_steps();
    }  // the last governor to go (one thread's) leaves a team of one
    omp_set_num_threads(2);
    if (!two_first) fixed();
  }
  void print_round() const {
    std::printf("busy round %zu: --threads 1 %.2f, --threads 2 %.2f (%.3f), 2 threads without the governor %.2f M grain-steps/s\n",
                one.rate.size(), one.rate.back() / 1e6, two_governed.rate.back() / 1e6,
                two_governed.rate.back() / one.rate.back(), two_fixed.rate.back() / 1e6);
  }
  void print() const {
    std::printf("with another process on one core (runs of %lld x the steps, --threads 1 and 2 in turns of %lld steps, median of %zu "
                "rounds): --threads 1 %.2f, --threads 2 %.2f "
                "(%.2f of --threads 1, the median of the rounds' ratios), 2 threads without the governor %.2f "
                "(%.2f) M grain-steps/s\n",
                static_cast<long long>(busy_run_factor), static_cast<long long>(turn_steps), one.rate.size(), one.median() / 1e6, two_governed.median() / 1e6, median_ratio(two_governed, one),
                two_fixed.median() / 1e6, median_ratio(two_fixed, one));
    std::printf("--threads 2 ran %lld of its %lld steps on two threads (the governor, sim/team_governor.hpp)\n",
                static_cast<long long>(team_steps), static_cast<long long>(governed_steps));
  }
};

}  // namespace

int main(int argc, char** argv) {
  const char* program = "bench_vs_lammps";
  const std::int64_t grains = argc > 1 ? sfs::bench::positive_argument(program, "grains", argv[1]) : 10000;
  const std::int64_t steps = argc > 2 ? sfs::bench::positive_argument(program, "steps", argv[2]) : 3000;
  // The third argument is a mode or, for the whole bench, its round count.
  const bool mode_given = argc > 3 && !std::isdigit(static_cast<unsigned char>(argv[3][0]));
  const std::string mode = mode_given ? argv[3] : "all";
  if (mode != "all" && mode != "ours" && mode != "lammps" && mode != "share" && mode != "busy") {
    std::fprintf(stderr, "%s: unknown mode '%s' (all, ours, lammps, share, busy, or a round count)\n", program, argv[3]);
    return 2;
  }
  // "ours": this engine only, on 1 and 2 threads (or only on the thread count given after
  // it), with its timers (for profiling: `perf record -D <ms>` past the preparation).
  // "lammps": LAMMPS only, once, on 1 and 2 processes or on the count given after it (for a
  // paired comparison with "ours" on the other core: bench/ab_paired.sh).
  const int only_threads = (mode == "ours" || mode == "lammps") && argc > 4 ? sfs::bench::positive_argument(program, "threads", argv[4]) : 0;
  if (only_threads > 2) {
    std::fprintf(stderr, "%s: %s runs on 1 or 2 threads/processes, not %d\n", program, mode.c_str(), only_threads);
    return 2;
  }
  const char* rounds_text = mode_given ? (argc > 4 ? argv[4] : nullptr) : (argc > 3 ? argv[3] : nullptr);
  const int rounds = mode == "ours" || mode == "lammps" || rounds_text == nullptr
                         ? 5 : sfs::bench::positive_argument(program, "rounds", rounds_text);
  const fs::path dir = fs::temp_directory_path() / ("sfs_bench_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::cerr << "preparing a sheared packing of " << grains << " grains...\n";
  const System s = load_or_prepare(grains);
  std::printf("system: %zu free grains, %zu wall grains, %lld contacts, dt %.1e, skin %.2f, k_n %.1e\n",
              s.free_grains(), s.particles().size() - s.free_grains(),
              static_cast<long long>(s.last_stats().contacts), s.config().dt, s.config().skin,
              s.config().law.kn);
  if (mode == "ours") {
    std::fprintf(stderr, "prepared; running this engine alone\n");
    for (int t = 1; t <= std::min(2, omp_get_num_procs()); ++t)
      if (only_threads == 0 || t == only_threads)
        std::printf("%d thread(s): %.2f M grain-steps/s\n", t, our_rate(s, t, steps, true) / 1e6);
    fs::remove_all(dir);
    return 0;
  }
  if (mode == "lammps") {
    std::fprintf(stderr, "prepared; running LAMMPS alone\n");
    for (int t = 1; t <= std::min(2, omp_get_num_procs()); ++t)
      if (only_threads == 0 || t == only_threads)
        std::printf("LAMMPS %d process(es): %.2f M grain-steps/s\n", t, sfs::bench::lammps_rate(s, t, steps, dir) / 1e6);
    fs::remove_all(dir);
    return 0;
  }
  if (mode == "share") {
    // This engine's 2 threads against its 2 copies, in turns: the paired measure of item 1 for
    // an A/B of two builds.
    ShareTurns share;
    for (int r = 0; r < rounds; ++r) {
      share.run(s, steps);
      std::printf("round %d: 2 threads %.2f, 2 copies of 1 %.2f M grain-steps/s, share %.3f (in turns of %lld steps, "
                  "runs of %lld x the steps)\n", r + 1, share.two.rate.back() / 1e6, share.copies.rate.back() / 1e6,
                  share.share(), static_cast<long long>(ShareTurns::turn_steps),
                  static_cast<long long>(ShareTurns::run_factor));
    }
    std::printf("2 threads as a share of 2 copies at once, in turns: %.3f (median of %d rounds' ratios; medians %.2f and %.2f)\n",
                median_ratio(share.two, share.copies), rounds, share.two.median() / 1e6, share.copies.median() / 1e6);
    fs::remove_all(dir);
    return 0;
  }
  BusyRound busy;
  if (mode == "busy") {
    for (int r = 0; r < rounds; ++r) busy.run(s, steps), busy.print_round();
    busy.print();
    fs::remove_all(dir);
    return 0;
  }
  // [1]: 1 thread/process, [2]: 2, [0]: two single-thread copies at once.
  Rounds ours[3], ref[3];
  ShareTurns share;
  const fs::path copy_dir[2] = {dir / "copy0", dir / "copy1"};
  for (const auto& d : copy_dir) fs::create_directories(d);
  for (int r = 0; r < rounds; ++r) {
    for (int t : {1, 2}) {
      ours[t].rate.push_back(our_rate(s, t, steps));
      ref[t].rate.push_back(sfs::bench::lammps_rate(s, t, steps, dir));
    }
    ours[0].rate.push_back(two_copies_at_once([&](int) { return our_rate(s, 1, steps); }));
    ref[0].rate.push_back(two_copies_at_once([&](int c) { return sfs::bench::lammps_rate(s, 1, steps, copy_dir[c]); }));
    share.run(s, steps);
    busy.run(s, steps);
    std::printf("round %d: sfsreport 1 %.2f, 2 %.2f, 2 copies %.2f; LAMMPS 1 %.2f, 2 %.2f, 2 copies %.2f; "
                "in turns: 2 threads %.2f, 2 copies %.2f (%.3f); "
                "busy: --threads 1 %.2f, --threads 2 %.2f (%.3f), 2 without the governor %.2f\n",
                r + 1, ours[1].rate.back() / 1e6, ours[2].rate.back() / 1e6, ours[0].rate.back() / 1e6,
                ref[1].rate.back() / 1e6, ref[2].rate.back() / 1e6, ref[0].rate.back() / 1e6,
                share.two.rate.back() / 1e6, share.copies.rate.back() / 1e6, share.share(),
                busy.one.rate.back() / 1e6, busy.two_governed.rate.back() / 1e6,
                busy.two_governed.rate.back() / busy.one.rate.back(), busy.two_fixed.rate.back() / 1e6);
  }
  std::printf("medians of %d rounds:\n", rounds);
  std::printf("%-28s %16s %16s %8s\n", "threads/processes", "sfsreport [M/s]", "LAMMPS [M/s]", "ratio");
  for (int t : {1, 2})
    std::printf("%-28d %16.2f %16.2f %8.2f\n", t, ours[t].median() / 1e6, ref[t].median() / 1e6,
                median_ratio(ours[t], ref[t]));
  std::printf("%-28s %16.2f %16.2f %8.2f\n", "2 copies of 1, at once", ours[0].median() / 1e6,
              ref[0].median() / 1e6, median_ratio(ours[0], ref[0]));
  std::printf("(ratio: the median of the rounds' own ratios)\n");
  std::printf("speed-up 1 -> 2 threads/processes: sfsreport %.2f, LAMMPS %.2f\n", median_ratio(ours[2], ours[1]),
              median_ratio(ref[2], ref[1]));
  std::printf("two cores' throughput (2 copies at once) over 1: sfsreport %.2f, LAMMPS %.2f\n",
              median_ratio(ours[0], ours[1]), median_ratio(ref[0], ref[1]));
  std::printf("2 threads/processes as a share of 2 copies at once: sfsreport %.2f, LAMMPS %.2f\n",
              median_ratio(ours[2], ours[0]), median_ratio(ref[2], ref[0]));
  std::printf("the same in turns of %lld steps, runs of %lld x the steps (both on the same machine; item 1 of the speed "
              "issue): sfsreport %.3f (2 threads %.2f, 2 copies %.2f M grain-steps/s)\n",
              static_cast<long long>(ShareTurns::turn_steps), static_cast<long long>(ShareTurns::run_factor),
              median_ratio(share.two, share.copies),
              share.two.median() / 1e6, share.copies.median() / 1e6);
  busy.print();
  fs::remove_all(dir);
  return 0;
}
