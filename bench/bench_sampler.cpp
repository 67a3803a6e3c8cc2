// What one sample of the coarse-graining sampler costs, against the engine steps between
// two samples, in the same process on the same packing: the speed issue's "the sampler at
// <= 5 % of a run". For a preset (default `quick`): pour and settle it as a run does, drive
// it for 1 t0, then ROUNDS times: sampling.every engine steps (the last one keeping its
// contact forces, as a run's sampled step does), then one sample, timed in its two parts,
// collect_sample (the engine's state into grains and contact segments) and
// CoarseGrainer::add_sample (the bins' sums). Prints the sampler's share of a sampled
// drive, each part's time per sample, and a digest of the sums: the same for any thread
// count, and the check that a change to the sampler kept fields.h5's bits.
// SFS_BENCH_STATE=file keeps the driven packing there for the next run (A/B runs of two
// builds then start from the same state and skip the preparation).
// Usage: bench_sampler [preset=quick] [rounds=50] [threads=2]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <omp.h>
#include <string>
#include <unistd.h>
#include <vector>

#include "bench/bench_args.hpp"
#include "cg/coarse_grainer.hpp"
#include "core/log.hpp"
#include "core/preset.hpp"
#include "core/sha256.hpp"
#include "sim/cell_builder.hpp"
#include "sim/preset_checks.hpp"
#include "sim/sampler.hpp"
#include "sim/simulation.hpp"

namespace fs = std::filesystem;
using sfs::sim::System;
using Clock = std::chrono::steady_clock;

namespace {

using sfs::bench::seconds_since;

int positive(const char* what, const char* text) { return sfs::bench::positive_argument("bench_sampler", what, text); }

/// The preset's packing, settled as its run settles it and driven for 1 t0; from the
/// checkpoint SFS_BENCH_STATE names when it exists (written there otherwise).
System driven_packing(const sfs::Preset& p) {
  const char* cache = std::getenv("SFS_BENCH_STATE");
  const std::string tag = "bench_sampler packing of " + p.name;
  System s(sfs::sim::system_config(p));
  sfs::sim::set_driving(s, p);
  if (cache != nullptr && fs::exists(cache)) {
    if (s.load(cache) != tag) throw std::runtime_error(std::string("SFS_BENCH_STATE '") + cache + "' is not a " + tag);
    return s;
  }
  const fs::path dir = fs::temp_directory_path() / ("sfs_bench_sampler_" + std::to_string(::getpid()));
  sfs::sim::SimulationOptions o;
  o.checkpoint_dir = dir;
  sfs::Preset settle_only = p;
  settle_only.run.duration = p.integration.dt;  // one drive step: the run's pour and settle
  (void)sfs::sim::run_simulation(settle_only, o);
  (void)s.load(dir / "settled.ckpt");
  fs::remove_all(dir);
  s.reset_time();
  sfs::sim::set_driving(s, p);
  s.setup();
  s.keep_contact_forces(false);
  s.run(static_cast<std::int64_t>(1.0 / p.integration.dt));
  if (cache != nullptr) s.save(cache, tag);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 4) {
    std::fprintf(stderr, "usage: bench_sampler [preset=quick] [rounds=50] [threads=2]\n");
    return 2;
  }
  const std::string name = argc > 1 ? argv[1] : "quick";
  const int rounds = argc > 2 ? positive("rounds", argv[2]) : 50;
  const int threads = argc > 3 ? positive("threads", argv[3]) : 2;
  omp_set_num_threads(threads);
  sfs::log::set_quiet(true);
  const sfs::Preset p = sfs::sim::validated_preset(sfs::load_preset_json(name, {}));

  System s = driven_packing(p);
  s.setup();
  const std::int64_t every = p.sampling.every;
  std::vector<sfs::cg::GrainPoint> grains;
  std::vector<sfs::cg::ContactSegment> contacts;
  const sfs::cg::BlockPlan plan{rounds, 1};
  sfs::cg::CoarseGrainer grainer = sfs::cg::CoarseGrainer::for_preset(p, sfs::sim::pile_top(s) + p.sampling.bin, plan);
  double engine = 0, collect = 0, add = 0;
  for (int k = 0; k < rounds; ++k) {
    auto t0 = Clock::now();
    s.keep_contact_forces(false);
    s.run(every - 1);
    s.keep_contact_forces(true);
    s.step();
    engine += seconds_since(t0);
    t0 = Clock::now();
    sfs::sim::collect_sample(s, grains, contacts);
    collect += seconds_since(t0);
    t0 = Clock::now();
    grainer.add_sample(grains, contacts, s.time());
    add += seconds_since(t0);
  }
  const double sampler = collect + add;
  std::printf("preset %s: %zu free grains, %zu contacts at the last sample, a sample every %lld steps, %d thread(s), "
              "%d samples\n",
              name.c_str(), grains.size(), contacts.size(), static_cast<long long>(every), threads, rounds);
  std::printf("%-44s %.3f ms (%.3f ms per step)\n", "engine steps between two samples", 1e3 * engine / rounds,
              1e3 * engine / rounds / static_cast<double>(every));
  std::printf("%-44s %.3f ms\n", "one sample: collect_sample", 1e3 * collect / rounds);
  std::printf("%-44s %.3f ms\n", "one sample: add_sample", 1e3 * add / rounds);
  std::printf("%-44s %.2f %% (collect %.2f %%, add %.2f %%)\n", "the sampler's share of a sampled drive",
              100.0 * sampler / (engine + sampler), 100.0 * collect / (engine + sampler),
              100.0 * add / (engine + sampler));
  std::printf("%-44s %.16s\n", "digest of the sums", sfs::sha256_hex(grainer.save_state()).c_str());
  return 0;
}
