#pragma once
// A preset's whole engine run: pour and settle (with a damped quench, docs/design.md §5),
// save the settled packing, then drive for run.duration with checkpoints, diagnostics
// and a sampling hook for the coarse-graining sampler.
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "core/preset.hpp"
#include "sim/system.hpp"

namespace sfs::sim {

struct SimulationOptions {
  std::filesystem::path checkpoint_dir;  ///< settled.ckpt and drive.ckpt are written here
  bool resume = false;                   ///< continue from drive.ckpt (or settled.ckpt)
  /// Where a resume finds a finished run's checkpoints when checkpoint_dir holds none: they
  /// are copied into checkpoint_dir, and the run goes on there (empty: none).
  std::filesystem::path finished_checkpoint_dir;
  /// Called after every step of the driven phase whose driven time lies in the
  /// sampling window and whose step is a multiple of sampling.every.
  std::function<void(const System&)> sample;
  /// Checkpoint extra state (the sampler's accumulators): returned text is stored,
  /// and handed back to restore_extra on resume.
  std::function<std::string()> save_extra;
  std::function<void(const std::string&)> restore_extra;
  /// Stop after this driven step, writing drive.ckpt (emulates an interruption; < 0: off).
  std::int64_t stop_at_step = -1;
};

struct SimulationSummary {
  std::int64_t grains = 0;
  std::int64_t wall_grains = 0;
  std::int64_t settle_steps = 0;
  double settle_time = 0.0;
  std::int64_t drive_steps = 0;
  double drive_time = 0.0;
  double wall_seconds = 0.0;
  double grain_steps_per_second = 0.0;
  bool resumed = false;
  bool completed = false;  ///< false when stopped early by stop_at_step
  nlohmann::json thermo = nlohmann::json::array();  ///< one row per thermo line
  /// The run's sizes, durations and speed: provenance's "run" block (fields.h5 and
  /// simulation.json).
  [[nodiscard]] nlohmann::json run_record() const;
  /// run_record() with whether it completed and its thermo rows.
  [[nodiscard]] nlohmann::json to_json() const;
};

/// First and last driven step sampled, and the stride: steps n with first <= n <= last
/// and n % every == 0 (n >= 1) are sampled, by the engine, the LAMMPS deck and `lammps import` alike.
struct SamplingSteps {
  std::int64_t first = 0, last = 0, every = 1, total = 0;
  [[nodiscard]] bool sampled(std::int64_t n) const { return n >= 1 && n >= first && n <= last && n % every == 0; }
  [[nodiscard]] std::int64_t count() const;
  /// The first sampled step after n (the largest int64 when none is left).
  [[nodiscard]] std::int64_t next_after(std::int64_t n) const;
};
[[nodiscard]] SamplingSteps sampling_steps(const Preset& p);

/// Settles a poured packing of the preset; throws RuntimeError if it does not settle
/// within preparation.max_settle_time.
void settle(System& s, const Preset& p, SimulationSummary& summary);

/// A checkpoint's metadata (System::load) must record the settings of `p` it depends on: the
/// whole simulation part for a drive checkpoint, the settling part (seed, cell, contacts, time
/// step, preparation) for a settled packing (settled_only). Else RuntimeError "ACTION PATH: it
/// is of another run (KEYS differ from the preset); OTHERWISE, or use the preset it was made
/// with" (--resume; lammps export's packing).
void check_checkpoint_settings(const nlohmann::json& metadata, const Preset& p, bool settled_only, const std::filesystem::path& path,
                               const std::string& action, const std::string& otherwise);

/// Runs the preset (settling included, unless resuming) and returns its summary. The
/// final state is saved as final.ckpt beside the other checkpoints.
SimulationSummary run_simulation(const Preset& p, const SimulationOptions& o);

}  // namespace sfs::sim
