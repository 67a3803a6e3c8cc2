// What a user's run costs, against the engine alone and LAMMPS, on the same packing: the
// speed issue's "the bench measures what users run". For a preset (default `linear`):
//   1. the simulation as `sfsreport build` runs it (pour, settle, then drive with the
//      coarse-graining sampler every sampling.every steps, thermo, checkpoints), for
//      DRIVE t0 of driving with the whole drive inside the sampling window;
//   2. the same drive again from that run's settled packing, with the sampler;
//   3. the same drive from the settled packing without the sampler (thermo and
//      checkpoints kept): the sampler's share is 1 - (2)/(3) in grain-steps/s;
//   4. the engine alone on the settled packing (System::run, the bench_vs_lammps way);
//   5. LAMMPS (Debian's lmp) on the settled packing for the same steps.
// Settling's share of the preset's own run is projected from (1) - (2) and the preset's
// run.duration. Prints grain-steps/s of each and the ratios; run with the machine to itself.
// Usage: bench_preset [preset=linear] [drive_t0=10] [threads=2] [--no-lammps]
#include <algorithm>
#include <chrono>
#include <memory>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <omp.h>
#include <regex>
#include <string>
#include <unistd.h>
#include <vector>

#include "cg/coarse_grainer.hpp"
#include "core/log.hpp"
#include "core/preset.hpp"
#include "bench/lammps_rate.hpp"
#include "lammps/io.hpp"
#include "sim/cell_builder.hpp"
#include "sim/preset_checks.hpp"
#include "sim/sampler.hpp"
#include "sim/simulation.hpp"

namespace fs = std::filesystem;
using sfs::sim::System;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The simulate stage's sampler (sim/simulate_stage.cpp) on a preset, without fields.h5.
struct Sampler {
  const sfs::Preset& p;
  std::unique_ptr<sfs::cg::CoarseGrainer> grainer;
  std::vector<sfs::cg::GrainPoint> grains;
  std::vector<sfs::cg::ContactSegment> contacts;
  double seconds = 0;  ///< time spent in the sampler itself
  void operator()(const System& s) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!grainer)
      grainer = std::make_unique<sfs::cg::CoarseGrainer>(sfs::cg::CoarseGrainer::for_preset(
          p, sfs::sim::pile_top(s) + p.sampling.bin, sfs::sim::block_plan(p)));
    sfs::sim::collect_sample(s, grains, contacts);
    grainer->add_sample(grains, contacts, s.time());
    seconds += seconds_since(t0);
  }
};

/// One run_simulation: seconds, the sampler's own seconds within them, and the summary.
struct Timed {
  double seconds = 0;
  double sampler_seconds = 0;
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
  return t;
}

/// A checkpoint folder holding only the settled packing, so that a resume starts the drive.
fs::path settled_only(const fs::path& from, const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy_file(from / "settled.ckpt", dir / "settled.ckpt");
  return dir;
}


}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  bool with_lammps = true;
  std::erase_if(args, [&](const std::string& a) { return a == "--no-lammps" ? (with_lammps = false, true) : false; });
  const std::string name = args.size() > 0 ? args[0] : "linear";
  const double drive = args.size() > 1 ? std::atof(args[1].c_str()) : 10.0;
  const int threads = args.size() > 2 ? std::atoi(args[2].c_str()) : 2;
  omp_set_num_threads(threads);
  sfs::log::set_quiet(true);

  const sfs::Preset full = sfs::sim::validated_preset(sfs::load_preset_json(name, {}));
  // The whole short drive in the sampling window: the sampler's cost per sampled step.
  const std::string d = std::to_string(drive);
  const sfs::Preset p = sfs::sim::validated_preset(sfs::load_preset_json(
      name, {"run.duration=" + d, "sampling.t_start=0", "sampling.t_end=" + d}));
  const fs::path dir = fs::temp_directory_path() / ("sfs_bench_preset_" + std::to_string(::getpid()));
  fs::create_directories(dir);

  const Timed whole = simulate(p, dir / "whole", false, true);
  const std::int64_t steps = whole.summary.drive_steps;
  const double grains = static_cast<double>(whole.summary.grains);
  const Timed sampled = simulate(p, settled_only(dir / "whole", dir / "sampled"), true, true);
  const Timed bare = simulate(p, settled_only(dir / "whole", dir / "bare"), true, false);

  // The engine alone, started as run_simulation starts a drive from the settled packing.
  System s(sfs::sim::system_config(p));
  (void)s.load(dir / "whole" / "settled.ckpt");
  s.reset_time();
  sfs::sim::set_driving(s, p);
  const System settled = s;
  s.keep_contact_forces(false);
  s.setup();
  auto t0 = std::chrono::steady_clock::now();
  s.run(steps);
  const double engine_seconds = seconds_since(t0);
  const double engine_rate = static_cast<double>(s.free_grains()) * static_cast<double>(steps) / engine_seconds;
  const double lammps = with_lammps ? sfs::bench::lammps_rate(settled, threads, steps, dir, 0) : 0.0;

  const auto rate = [&](double secs) { return grains * static_cast<double>(steps) / secs; };
  const double settle_seconds = whole.seconds - sampled.seconds;
  // The preset's own run: settling, then its duration of driving, sampled in its window.
  const double window = (full.sampling.t_end - full.sampling.t_start) / full.run.duration;
  const double drive_seconds_full =
      full.run.duration / drive * (bare.seconds + window * (sampled.seconds - bare.seconds));
  std::printf("preset %s: %.0f free grains, %lld drive steps (%.1f t0), sampling every %lld steps, %d thread(s)\n",
              name.c_str(), grains, static_cast<long long>(steps), drive, static_cast<long long>(p.sampling.every),
              threads);
  std::printf("%-52s %10s %10s\n", "", "seconds", "M grain-steps/s");
  std::printf("%-52s %10.1f\n", "1. pour + settle + drive with the sampler", whole.seconds);
  std::printf("%-52s %10.1f %10.2f\n", "2. drive from the settled packing, with the sampler", sampled.seconds,
              rate(sampled.seconds) / 1e6);
  std::printf("%-52s %10.1f %10.2f\n", "3. the same, without the sampler", bare.seconds, rate(bare.seconds) / 1e6);
  std::printf("%-52s %10.1f %10.2f\n", "4. the engine alone (System::run)", engine_seconds, engine_rate / 1e6);
  if (with_lammps)
    std::printf("%-52s %10.1f %10.2f\n", "5. LAMMPS on the settled packing",
                grains * static_cast<double>(steps) / lammps, lammps / 1e6);
  std::printf("the sampler's share of a sampled drive: %.1f %% (every %lld steps)\n",
              100.0 * (1.0 - bare.seconds / sampled.seconds), static_cast<long long>(p.sampling.every));
  // The same share timed inside the one sampled drive: free of the minute-to-minute speed
  // changes between drives (2) and (3), but blind to what sampling costs the force loop
  // (keeping each contact's force for the sampler).
  std::printf("  timed inside drive 2: %.2f s in the sampler, %.1f %% of the drive\n", sampled.sampler_seconds,
              100.0 * sampled.sampler_seconds / sampled.seconds);
  std::printf("a sampled drive against the engine alone: %.2f\n", rate(sampled.seconds) / engine_rate);
  if (with_lammps) std::printf("the engine alone against LAMMPS: %.2f\n", engine_rate / lammps);
  std::printf("settling: %.1f s; projected share of the preset's own run (%.0f t0, window %.0f %%): %.1f %%\n",
              settle_seconds, full.run.duration, 100.0 * window,
              100.0 * settle_seconds / (settle_seconds + drive_seconds_full));
  fs::remove_all(dir);
  return 0;
}
