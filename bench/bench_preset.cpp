// What a user's run costs, against the engine alone and LAMMPS, on the same packing: the
// speed issue's "the bench measures what users run". For a preset (default `linear`):
//   1. the simulation as `sfsreport build` runs it (pour, settle, then drive with the
//      coarse-graining sampler every sampling.every steps, thermo, checkpoints), for
//      DRIVE t0 of driving with the whole drive inside the sampling window;
// then ROUNDS interleaved rounds, each of
//   2. the same drive again from that run's settled packing, with the sampler;
//   3. the same drive from the settled packing without the sampler (thermo and
//      checkpoints kept);
//   4. the engine alone on the settled packing (System::run, the bench_vs_lammps way);
//   5. LAMMPS (Debian's lmp) on the settled packing for the same steps (unless --no-lammps);
//   6. two copies of drive 2 at once on one thread each, one per core (with threads = 2):
//      the throughput the two cores give a user's drive with no parallel overhead, which
//      drive 2 on two threads is measured against;
// in an order that turns each round (2-3-4-6-5, 3-4-6-5-2, ...), so that this machine's slow
// minutes fall on every kind of run alike; a multiple of the kinds (the default: one round
// per kind) puts each kind in every place equally often.
// The ratios are formed within each round (runs a minute apart) and summarised as median,
// minimum and maximum over the rounds. Settling's share of the preset's own run is
// projected from (1) - (2) and the preset's run.duration. The sampler is also timed inside
// each drive (2), split into collect_sample and add_sample, and the digest of drive 2's
// sums (the same in every round and for any thread count) checks that a change to the
// sampler kept fields.h5's bits. Run with the machine to itself.
// Usage: bench_preset [preset=linear] [drive_t0=10] [threads=2] [--rounds=N] [--no-lammps]
#include <algorithm>
#include <chrono>
#include <exception>
#include <memory>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <omp.h>
#include <regex>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include "cg/coarse_grainer.hpp"
#include "core/log.hpp"
#include "core/sha256.hpp"
#include "core/preset.hpp"
#include "bench/bench_args.hpp"
#include "bench/lammps_rate.hpp"
#include "lammps/io.hpp"
#include "sim/cell_builder.hpp"
#include "sim/preset_checks.hpp"
#include "sim/sampler.hpp"
#include "sim/simulation.hpp"

namespace fs = std::filesystem;
using sfs::sim::System;

namespace {

using sfs::bench::seconds_since;

/// The simulate stage's sampler (sim/simulate_stage.cpp) on a preset, without fields.h5.
struct Sampler {
  const sfs::Preset& p;
  std::unique_ptr<sfs::cg::CoarseGrainer> grainer;
  std::vector<sfs::cg::GrainPoint> grains;
  std::vector<sfs::cg::ContactSegment> contacts;
  double seconds = 0;          ///< time spent in the sampler itself
  double collect_seconds = 0;  ///< of which in collect_sample (the rest: add_sample, the first sample's grid)
  void operator()(const System& s) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!grainer)
      grainer = std::make_unique<sfs::cg::CoarseGrainer>(sfs::cg::CoarseGrainer::for_preset(
          p, sfs::sim::pile_top(s) + p.sampling.bin, sfs::sim::block_plan(p)));
    const auto t1 = std::chrono::steady_clock::now();  // after the first sample's grid is built
    sfs::sim::collect_sample(s, grains, contacts);
    collect_seconds += seconds_since(t1);
    grainer->add_sample(grains, contacts, s.time());
    seconds += seconds_since(t0);
  }
};

/// One run_simulation: seconds, the sampler's own seconds within them, and the summary.
struct Timed {
  double seconds = 0;
  double sampler_seconds = 0;
  double collect_seconds = 0;  ///< the part of sampler_seconds in collect_sample
  std::string sums_digest;     ///< of the sampler's sums: the same bits across builds and threads
  sfs::sim::SimulationSummary summary;
};

Timed simulate(const sfs::Preset& p, const fs::path& checkpoints, bool resume, bool sample) {
  Sampler sampler{p, nullptr, {}, {}, 0.0};
  sfs::sim::SimulationOptions o;
  o.checkpoint_dir = checkpoints;
  o.resume = resume;
  if (sample) o.sample = [&](const System& s) { sampler(s); };
  const auto t0 = std::chrono::steady_clock::now();
  Timed t;
  t.summary = sfs::sim::run_simulation(p, o);
  t.seconds = seconds_since(t0);
  t.sampler_seconds = sampler.seconds;
  t.collect_seconds = sampler.collect_seconds;
  if (sampler.grainer) t.sums_digest = sfs::sha256_hex(sampler.grainer->save_state()).substr(0, 16);
  return t;
}

/// A checkpoint folder holding only the settled packing, so that a resume starts the drive.
fs::path settled_only(const fs::path& from, const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy_file(from / "settled.ckpt", dir / "settled.ckpt");
  return dir;
}

/// Two copies of the sampled drive at once, each on one thread of its own (one per core):
/// their rates summed, in grain-steps per second.
double two_sampled_copies(const sfs::Preset& p, const fs::path& dir, double grain_steps) {
  double seconds[2] = {0, 0};
  std::exception_ptr failed[2];
  const auto copy = [&](int c) {
    try {
      omp_set_num_threads(1);  // this thread's team: a thread of its own starts with the default
      seconds[c] = simulate(p, settled_only(dir / "whole", dir / ("copy" + std::to_string(c))), true, true).seconds;
    } catch (...) {
      failed[c] = std::current_exception();  // rethrown on the main thread, after the join
    }
  };
  std::thread other(copy, 1);
  copy(0);
  other.join();
  for (const auto& e : failed)
    if (e) std::rethrow_exception(e);
  return grain_steps / seconds[0] + grain_steps / seconds[1];
}

/// The engine alone, started as run_simulation starts a drive from the settled packing.
double engine_seconds(const System& settled, std::int64_t steps) {
  System s = settled;
  s.keep_contact_forces(false);
  s.setup();
  const auto t0 = std::chrono::steady_clock::now();
  s.run(steps);
  return seconds_since(t0);
}

/// Median, minimum and maximum of a few figures, as "median (min-max)".
std::string spread(std::vector<double> v, const char* fmt) {
  std::sort(v.begin(), v.end());
  char buf[128];
  std::snprintf(buf, sizeof buf, fmt, sfs::bench::median(v));
  std::string out = buf;
  if (v.size() > 1) {
    out += " (";
    std::snprintf(buf, sizeof buf, fmt, v.front());
    out += buf;
    out += " to ";
    std::snprintf(buf, sizeof buf, fmt, v.back());
    out += buf;
    out += ")";
  }
  return out;
}

}  // namespace

/// A positive integer, or exits naming the argument.
int positive(const std::string& what, const std::string& text) {
  return sfs::bench::positive_argument("bench_preset", what, text);
}

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  bool with_lammps = true;
  int rounds = 0;  // default: one per kind of run, so that each kind takes every place once
  std::erase_if(args, [&](const std::string& a) {
    if (a == "--no-lammps") return with_lammps = false, true;
    if (a.rfind("--rounds=", 0) == 0) return rounds = positive("--rounds", a.substr(9)), true;
    if (a.rfind("--", 0) == 0) {
      std::fprintf(stderr, "bench_preset: unknown option '%s' (usage: bench_preset [preset] [t0] [threads] "
                           "[--rounds=N] [--no-lammps])\n", a.c_str());
      std::exit(2);
    }
    return false;
  });
  if (args.size() > 3) {
    std::fprintf(stderr, "bench_preset: at most three positional arguments (preset, t0, threads)\n");
    return 2;
  }
  const std::string name = args.size() > 0 ? args[0] : "linear";
  const double drive = args.size() > 1 ? std::atof(args[1].c_str()) : 10.0;
  if (!(drive > 0)) {
    std::fprintf(stderr, "bench_preset: t0 of driving must be positive, not '%s'\n", args[1].c_str());
    return 2;
  }
  const int threads = args.size() > 2 ? positive("threads", args[2]) : 2;
  const bool with_copies = threads == 2;
  const int kinds = 3 + (with_lammps ? 1 : 0) + (with_copies ? 1 : 0);
  if (rounds == 0) rounds = kinds;
  omp_set_num_threads(threads);
  sfs::log::set_quiet(true);

  const sfs::Preset full = sfs::sim::validated_preset(sfs::load_preset_json(name, {}));
  // The bench gives LAMMPS the engine's own cell; LAMMPS has no angular periodic boundary,
  // so a sector's settled packing cannot go to it as it is (lmp refused it after the whole
  // pour and settle). `lammps export` writes a sector as its full cell instead.
  if (with_lammps && full.geometry.is_sector()) {
    std::fprintf(stderr, "bench_preset: preset '%s' is a %g-degree sector (geometry.cylindrical.sector), which LAMMPS "
                         "cannot run as it is (it has no angular periodic boundary): run it with --no-lammps\n",
                 name.c_str(), full.geometry.cylindrical.sector);
    return 2;
  }
  // The whole short drive in the sampling window: the sampler's cost per sampled step.
  const std::string d = std::to_string(drive);
  const sfs::Preset p = sfs::sim::validated_preset(sfs::load_preset_json(
      name, {"run.duration=" + d, "sampling.t_start=0", "sampling.t_end=" + d}));
  const fs::path dir = fs::temp_directory_path() / ("sfs_bench_preset_" + std::to_string(::getpid()));
  fs::create_directories(dir);

  const Timed whole = simulate(p, dir / "whole", false, true);
  const std::int64_t steps = whole.summary.drive_steps;
  const double grains = static_cast<double>(whole.summary.grains);
  const auto rate = [&](double secs) { return grains * static_cast<double>(steps) / secs; };

  System settled(sfs::sim::system_config(p));
  (void)settled.load(dir / "whole" / "settled.ckpt");
  settled.reset_time();
  sfs::sim::set_driving(settled, p);

  struct Round {
    Timed sampled, bare;
    double engine = 0;  ///< seconds
    double lammps = 0;  ///< grain-steps/s
    double copies = 0;  ///< grain-steps/s of the two copies together
  };
  std::vector<Round> r(static_cast<std::size_t>(rounds));
  for (int k = 0; k < rounds; ++k) {
    Round& x = r[static_cast<std::size_t>(k)];
    for (int j = 0; j < kinds; ++j) switch ((j + k) % kinds) {
        case 0: x.sampled = simulate(p, settled_only(dir / "whole", dir / "sampled"), true, true); break;
        case 1: x.bare = simulate(p, settled_only(dir / "whole", dir / "bare"), true, false); break;
        case 2: x.engine = engine_seconds(settled, steps); break;
        case 3:
          if (with_copies) {
            x.copies = two_sampled_copies(p, dir, grains * static_cast<double>(steps));
            omp_set_num_threads(threads);
            break;
          }
          [[fallthrough]];
        default: x.lammps = sfs::bench::lammps_rate(settled, threads, steps, dir, 0); break;
      }
  }

  // The preset's own run: settling, then its duration of driving, sampled in its window.
  const double window = (full.sampling.t_end - full.sampling.t_start) / full.run.duration;
  std::vector<double> sampled_rate, bare_rate, engine_rate, lammps_speed, share, share_inside, share_collect, vs_engine,
      vs_lammps, settle, copies_rate, vs_copies;
  for (const Round& x : r) {
    sampled_rate.push_back(rate(x.sampled.seconds) / 1e6);
    bare_rate.push_back(rate(x.bare.seconds) / 1e6);
    engine_rate.push_back(rate(x.engine) / 1e6);
    share.push_back(100.0 * (1.0 - x.bare.seconds / x.sampled.seconds));
    share_inside.push_back(100.0 * x.sampled.sampler_seconds / x.sampled.seconds);
    share_collect.push_back(100.0 * x.sampled.collect_seconds / x.sampled.seconds);
    vs_engine.push_back(x.engine / x.sampled.seconds);
    if (with_copies) {
      copies_rate.push_back(x.copies / 1e6);
      vs_copies.push_back(rate(x.sampled.seconds) / x.copies);
    }
    if (with_lammps) {
      lammps_speed.push_back(x.lammps / 1e6);
      vs_lammps.push_back(rate(x.engine) / x.lammps);
    }
    const double drive_full =
        full.run.duration / drive * (x.bare.seconds + window * (x.sampled.seconds - x.bare.seconds));
    const double settle_seconds = whole.seconds - x.sampled.seconds;
    settle.push_back(100.0 * settle_seconds / (settle_seconds + drive_full));
  }
  std::printf("preset %s: %.0f free grains, %lld drive steps (%.1f t0), sampling every %lld steps, %d thread(s), "
              "%d round(s)\n",
              name.c_str(), grains, static_cast<long long>(steps), drive, static_cast<long long>(p.sampling.every),
              threads, rounds);
  std::printf("figures are median (minimum to maximum) over the rounds\n");
  std::printf("%-58s %.1f s\n", "1. pour + settle + drive with the sampler", whole.seconds);
  std::printf("%-58s %s M grain-steps/s\n", "2. drive from the settled packing, with the sampler",
              spread(sampled_rate, "%.2f").c_str());
  std::printf("%-58s %s M grain-steps/s\n", "3. the same, without the sampler", spread(bare_rate, "%.2f").c_str());
  std::printf("%-58s %s M grain-steps/s\n", "4. the engine alone (System::run)", spread(engine_rate, "%.2f").c_str());
  if (with_lammps)
    std::printf("%-58s %s M grain-steps/s\n", "5. LAMMPS on the settled packing", spread(lammps_speed, "%.2f").c_str());
  if (with_copies)
    std::printf("%-58s %s M grain-steps/s\n", "6. two copies of drive 2 at once, one thread each",
                spread(copies_rate, "%.2f").c_str());
  std::printf("%-58s %s %%\n", "the sampler's share, 1 - t(3)/t(2) per round", spread(share, "%.1f").c_str());
  // Timed inside each sampled drive: free of the speed changes between drives, but blind to
  // what sampling costs the force loop (keeping each contact's force for the sampler).
  std::printf("%-58s %s %%\n", "the sampler's share, timed inside drive 2", spread(share_inside, "%.1f").c_str());
  std::printf("%-58s %s %%\n", "  of which collect_sample (the rest: add_sample)", spread(share_collect, "%.1f").c_str());
  std::printf("%-58s %s\n", "a sampled drive against the engine alone, rate (2)/(4)", spread(vs_engine, "%.3f").c_str());
  if (with_copies)
    std::printf("%-58s %s\n", "drive 2 on two threads against two copies, rate (2)/(6)", spread(vs_copies, "%.3f").c_str());
  if (with_lammps)
    std::printf("%-58s %s\n", "the engine alone against LAMMPS, rate (4)/(5)", spread(vs_lammps, "%.2f").c_str());
  std::printf("%-58s %s %%\n", "settling's share of the preset's run, from (1) - (2)", spread(settle, "%.1f").c_str());
  // Every sampled drive starts from the same packing: one digest, whatever the thread count.
  std::string digests;
  for (const Round& x : r)
    if (digests.find(x.sampled.sums_digest) == std::string::npos) digests += " " + x.sampled.sums_digest;
  std::printf("%-58s%s\n", "digest of drive 2's sampler sums", digests.c_str());
  fs::remove_all(dir);
  return 0;
}
