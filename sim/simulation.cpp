#include "sim/simulation.hpp"

#include "core/run_folder.hpp"

#include <algorithm>
#include <chrono>
#include <initializer_list>
#include <limits>
#include <cmath>
#include <sstream>

#include "core/errors.hpp"
#include "core/json_text.hpp"
#include "core/log.hpp"
#include "core/output_set.hpp"
#include "sim/cell_builder.hpp"
#include "sim/team_governor.hpp"

namespace sfs::sim {

namespace fs = std::filesystem;
using nlohmann::json;

json SimulationSummary::run_record() const {
  return {{"grains", grains},
          {"wall_grains", wall_grains},
          {"settle_steps", settle_steps},
          {"settle_time", settle_time},
          {"drive_steps", drive_steps},
          {"drive_time", drive_time},
          {"wall_seconds", wall_seconds},
          {"grain_steps_per_second", grain_steps_per_second},
          {"resumed", resumed}};
}

json SimulationSummary::to_json() const {
  json j = run_record();
  j["completed"] = completed;
  j["thermo"] = thermo;
  return j;
}

namespace {

json thermo_row(const System& s, const char* phase) {
  const auto d = s.diagnostics();
  json walls = json::object();
  for (std::size_t k = 1; k < d.wall_force.size(); ++k)
    walls[s.walls().empty() || k >= s.walls().size() ? std::to_string(k) : s.walls()[k].name] = {
        d.wall_force[k].x, d.wall_force[k].y, d.wall_force[k].z};
  return {{"phase", phase},
          {"step", d.step},
          {"time", d.time},
          {"kinetic_energy_per_grain", d.kinetic_energy_per_grain},
          {"max_overlap", d.max_overlap},
          {"contacts", d.contacts},
          {"coordination", d.coordination},
          {"sliding", d.sliding},
          {"wall_force", walls}};
}

std::string thermo_text(const json& r) {
  std::ostringstream s;
  s.precision(4);
  s << r["phase"].get<std::string>() << " step " << r["step"] << "  t " << r["time"].get<double>()
    << "  KE/grain " << r["kinetic_energy_per_grain"].get<double>() << "  max overlap "
    << r["max_overlap"].get<double>() << "  contacts " << r["contacts"] << "  Z "
    << r["coordination"].get<double>();
  return s.str();
}

std::string rate_text(double grain_steps_per_s, double t) {
  std::ostringstream s;
  s.precision(3);
  s << "t = " << t << " t0, " << grain_steps_per_s / 1e6 << " M grain-steps/s";
  return s.str();
}

/// Drive steps between progress updates.
constexpr std::int64_t progress_every = 200;

std::int64_t next_multiple(std::int64_t n, std::int64_t every) {
  return every > 0 ? (n / every + 1) * every : std::numeric_limits<std::int64_t>::max();
}

/// The first step after n at which a loop must look at the state: the end (total), a stop
/// or switch step (stop_at, if after n), the next sampled step, or a multiple of any of
/// `every` (0: never). At least n + 1.
std::int64_t next_event_step(std::int64_t n, std::int64_t total, std::int64_t stop_at,
                             const SamplingSteps* sampled, std::initializer_list<std::int64_t> every) {
  std::int64_t next = total;
  if (stop_at > n) next = std::min(next, stop_at);
  if (sampled != nullptr) next = std::min(next, sampled->next_after(n));
  for (const auto e : every) next = std::min(next, next_multiple(n, e));
  return std::max(next, n + 1);
}

}  // namespace

SamplingSteps sampling_steps(const Preset& p) {
  const double dt = p.integration.dt;
  SamplingSteps s;
  s.first = static_cast<std::int64_t>(std::ceil(p.sampling.t_start / dt - 1e-9));
  s.last = static_cast<std::int64_t>(std::floor(p.sampling.t_end / dt + 1e-9));
  s.every = p.sampling.every;
  s.total = static_cast<std::int64_t>(std::llround(p.run.duration / dt));
  return s;
}

std::int64_t SamplingSteps::count() const {
  const std::int64_t lo = std::max<std::int64_t>(first, 1);
  if (last < lo) return 0;
  const std::int64_t a = (lo + every - 1) / every, b = last / every;
  return b >= a ? b - a + 1 : 0;
}

std::int64_t SamplingSteps::next_after(std::int64_t n) const {
  const std::int64_t lo = std::max({n + 1, first, std::int64_t{1}});
  const std::int64_t k = (lo + every - 1) / every * every;
  return k <= last ? k : std::numeric_limits<std::int64_t>::max();
}

void settle(System& s, const Preset& p, SimulationSummary& summary) {
  const double dt = p.integration.dt;
  const auto max_steps = static_cast<std::int64_t>(std::ceil(p.preparation.max_settle_time / dt));
  const auto quench_step = static_cast<std::int64_t>(std::llround(p.preparation.quench_after / dt));
  const std::int64_t check_every = std::max<std::int64_t>(1, static_cast<std::int64_t>(0.1 / dt));
  s.setup();
  TeamGovernor team;  // the faster of the full team and one thread, as the machine allows
  log::Progress progress("settle  ", max_steps);
  const auto t0 = std::chrono::steady_clock::now();
  const double nfree = static_cast<double>(s.free_grains());
  double ke = s.kinetic_energy_per_grain();
  while (true) {
    if (s.steps() == quench_step) s.set_damping(p.preparation.quench_damping);
    // Straight through to the step before the next check, thermo line or the quench.
    const std::int64_t next = next_event_step(s.steps(), max_steps, quench_step, nullptr,
                                              {check_every, p.run.thermo_every});
    if (next - s.steps() > 1) {
      s.keep_contact_forces(false);
      team.run(s, next - s.steps() - 1);
    }
    // Settling may end only at a kinetic-energy check: those steps keep their contact
    // forces, so the settled state can be sampled at once.
    s.keep_contact_forces(next % check_every == 0);
    team.step(s);
    if (s.steps() % p.run.thermo_every == 0) {
      auto row = thermo_row(s, "settle");
      log::info(thermo_text(row));
      summary.thermo.push_back(std::move(row));
    }
    if (s.steps() % check_every == 0) {
      ke = s.kinetic_energy_per_grain();
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      progress.update(s.steps(), rate_text(nfree * static_cast<double>(s.steps()) / el, s.time()) +
                                     ", KE/grain " + std::to_string(ke));
      if (ke < p.preparation.settle_ke && s.steps() >= quench_step) break;
    }
    if (s.steps() >= max_steps) {
      progress.finish();
      std::ostringstream m;
      m << "the packing did not settle: kinetic energy per grain " << ke
        << " is still above preparation.settle_ke = " << p.preparation.settle_ke << " after "
        << p.preparation.max_settle_time
        << " t0 (preparation.max_settle_time); raise it or the quench damping";
      throw RuntimeError(m.str());
    }
  }
  progress.finish();
  s.keep_contact_forces(true);
  s.set_damping(0.0);
  summary.settle_steps = s.steps();
  summary.settle_time = s.time();
  auto row = thermo_row(s, "settled");
  log::info(thermo_text(row));
  summary.thermo.push_back(std::move(row));
}

namespace {

/// What a checkpoint must have been made with to be resumed: the whole simulation part of
/// the preset for a drive checkpoint, the settling part (seed, cell, contacts, time step,
/// preparation) for the settled packing, which any driving may start from.
json identity(const Preset& p, bool settled_only) {
  json part = simulation_part(p.to_json());
  // What only watches the run (the overlap guard, how often it logs and checkpoints) may
  // change between a run and its resumption.
  part["integration"].erase("max_overlap");
  part["run"].erase("thermo_every");
  part["run"].erase("checkpoint_every");
  if (settled_only)
    for (const char* k : {"driving", "run", "sampling"}) part.erase(k);
  return part;
}

void check_identity(const json& meta, const Preset& p, bool settled_only, const fs::path& path) {
  check_checkpoint_settings(meta, p, settled_only, path, "cannot resume from", "start again without --resume");
}

}  // namespace

void check_checkpoint_settings(const json& meta, const Preset& p, bool settled_only, const fs::path& path,
                               const std::string& action, const std::string& otherwise) {
  if (!meta.is_object() || !meta.contains("simulation"))
    throw RuntimeError(action + " " + path.string() + ": it does not record the settings it was made with (an older sfsreport); " +
                       otherwise);
  // A checkpoint of the other phase put in this one's place (a drive checkpoint copied over
  // settled.ckpt) is named as such, not as a run of other settings (the eleventh review's Q5).
  const std::string want = settled_only ? "settled" : "drive";
  if (meta.contains("phase") && meta.at("phase").is_string() && meta.at("phase") != want)
    throw ConfigError(action + " " + path.string() + ": it is a checkpoint of the " +
                      (meta.at("phase") == "drive" ? std::string("drive") : "'" + meta.at("phase").get<std::string>() + "' phase") +
                      ", not " + (settled_only ? "the settled packing" : "of the drive") + " this file name holds (copied or renamed " +
                      "over it?); put back the run's own checkpoint, or " + otherwise);
  const auto diff = differing_keys(meta.at("simulation"), identity(p, settled_only));
  if (diff.empty()) return;
  std::string keys;
  for (const auto& k : diff) keys += (keys.empty() ? "" : ", ") + k;
  // The preset given contradicts the folder's run: bad input (exit 2), as a --reuse-fields of
  // other settings is, not a failure while running.
  throw ConfigError(action + " " + path.string() + ": it is of another run (" + keys + " differ from the preset); " + otherwise +
                    ", or use the preset it was made with");
}

SimulationSummary run_simulation(const Preset& p, const SimulationOptions& o) {
  SimulationSummary summary;
  const auto settled_path = o.checkpoint_dir / RunFolder::settled_checkpoint;
  const auto drive_path = o.checkpoint_dir / RunFolder::drive_checkpoint;
  // A fresh run starts from nothing; a resume of a run whose checkpoints were committed with
  // its fields.h5 goes on from copies of them, and never writes over the finished run's.
  // The folder holds only the run's checkpoint files: anything else (a folder, a link: a
  // nested run folder put there) is refused, never removed with it.
  refuse_nested_entries(o.checkpoint_dir);
  if (!o.resume) fs::remove_all(o.checkpoint_dir);
  bool copied = false;  // the copies go again if the resume is refused: they were never the run's
  if (o.resume && !fs::exists(o.checkpoint_dir) && !o.finished_checkpoint_dir.empty()) {
    fs::create_directories(o.checkpoint_dir);
    copied = true;
    for (const char* name : {RunFolder::settled_checkpoint, RunFolder::drive_checkpoint})
      if (fs::is_regular_file(o.finished_checkpoint_dir / name))
        fs::copy_file(o.finished_checkpoint_dir / name, o.checkpoint_dir / name);
  }
  fs::create_directories(o.checkpoint_dir);
  struct CopiesGoIfRefused {
    const fs::path& dir;
    bool armed;
    ~CopiesGoIfRefused() {
      std::error_code ec;
      if (armed) fs::remove_all(dir, ec);
    }
  } copies{o.checkpoint_dir, copied};

  System s(system_config(p));
  bool driving_started = false;
  if (o.resume && fs::exists(drive_path)) {
    const auto meta = parse_tool_json(s.load(drive_path), drive_path.string());
    check_identity(meta, p, false, copied ? o.finished_checkpoint_dir / drive_path.filename() : drive_path);
    // The settled packing beside it becomes the finished run's too: it is checked as well (the
    // twelfth review's CK1: a drive checkpoint copied over it was carried on unread).
    if (fs::exists(settled_path)) {
      System settled(system_config(p));
      check_identity(parse_tool_json(settled.load(settled_path), settled_path.string()), p, true,
                     copied ? o.finished_checkpoint_dir / settled_path.filename() : settled_path);
    }
    set_driving(s, p);
    if (o.restore_extra) o.restore_extra(meta.value("extra", std::string()));
    summary.settle_steps = meta.value("settle_steps", std::int64_t{0});
    summary.settle_time = meta.value("settle_time", 0.0);
    summary.resumed = true;
    driving_started = true;
    log::info("resumed from " + drive_path.string() + " at step " + std::to_string(s.steps()));
  } else if (o.resume && fs::exists(settled_path)) {
    const auto meta = parse_tool_json(s.load(settled_path), settled_path.string());
    check_identity(meta, p, true, copied ? o.finished_checkpoint_dir / settled_path.filename() : settled_path);
    summary.settle_steps = meta.value("settle_steps", std::int64_t{0});
    summary.settle_time = meta.value("settle_time", 0.0);
    summary.resumed = true;
    log::info("resumed from the settled packing " + settled_path.string());
  } else {
    s = build_cell(p);
    log::info("poured " + std::to_string(p.geometry.grains) + " grains and " +
              std::to_string(s.particles().size() - s.free_grains()) + " wall grains");
    settle(s, p, summary);
    s.save(settled_path, json{{"phase", "settled"},
                              {"settle_steps", summary.settle_steps},
                              {"settle_time", summary.settle_time},
                              {"simulation", identity(p, true)}}
                             .dump());
    log::info("settled packing saved to " + settled_path.string());
  }
  copies.armed = false;  // taken: from here they are the resumed run's checkpoints
  summary.grains = static_cast<std::int64_t>(s.free_grains());
  summary.wall_grains = static_cast<std::int64_t>(s.particles().size()) - summary.grains;

  if (!driving_started) {
    s.reset_time();
    set_driving(s, p);
    s.setup();
  }

  const SamplingSteps sampled = sampling_steps(p);
  const std::int64_t total = sampled.total;
  log::Progress progress("drive   ", total);
  const auto start = std::chrono::steady_clock::now();
  const std::int64_t start_step = s.steps();
  const double nfree = static_cast<double>(s.free_grains());
  TeamGovernor team;  // the faster of the full team and one thread, as the machine allows
  auto drive_metadata = [&] {
    return json{{"phase", "drive"},
                {"settle_steps", summary.settle_steps},
                {"settle_time", summary.settle_time},
                {"simulation", identity(p, false)},
                {"extra", o.save_extra ? o.save_extra() : std::string()}}
        .dump();
  };
  while (s.steps() < total) {
    if (o.stop_at_step >= 0 && s.steps() >= o.stop_at_step) {
      s.save(drive_path, drive_metadata());
      progress.finish();
      log::info("stopped at step " + std::to_string(s.steps()) + "; resume with --resume");
      summary.drive_steps = s.steps();
      summary.drive_time = s.time();
      return summary;
    }
    // Straight through to the step before the next one anything happens at (a sample,
    // thermo, checkpoint, progress, stop): System::run needs no barrier between steps.
    // Contact forces are kept only for the steps the sampler reads.
    const std::int64_t next = next_event_step(s.steps(), total, o.stop_at_step, o.sample ? &sampled : nullptr,
                                              {p.run.thermo_every, p.run.checkpoint_every, progress_every});
    if (next - s.steps() > 1) {
      s.keep_contact_forces(false);
      team.run(s, next - s.steps() - 1);
    }
    s.keep_contact_forces(o.sample && sampled.sampled(s.steps() + 1));
    team.step(s);
    const auto n = s.steps();
    if (o.sample && sampled.sampled(n)) o.sample(s);
    if (n % p.run.thermo_every == 0) {
      auto row = thermo_row(s, "drive");
      log::info(thermo_text(row));
      summary.thermo.push_back(std::move(row));
    }
    if (p.run.checkpoint_every > 0 && n % p.run.checkpoint_every == 0 && n < total) {
      s.save(drive_path, drive_metadata());
    }
    if (n % progress_every == 0) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      progress.update(n, rate_text(nfree * static_cast<double>(n - start_step) / el, s.time()));
    }
  }
  progress.finish();
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.drive_steps = s.steps();
  summary.drive_time = s.time();
  summary.wall_seconds = el;
  summary.grain_steps_per_second =
      el > 0 ? nfree * static_cast<double>(s.steps() - start_step) / el : 0.0;
  log::info("driven " + std::to_string(summary.drive_steps) + " steps: " +
            rate_text(summary.grain_steps_per_second, s.time()));
  if (team.single_thread_steps() > 0)
    log::info(std::to_string(team.single_thread_steps()) + " of the " + std::to_string(team.steps()) +
              " driven steps ran on one thread: the team governor's probes (design §6), and the stretches where "
              "one thread was faster here than the full team of " +
              std::to_string(team.choice().full_team()) + " or no core was spare (a small cell, or other processes on the cores)");
  s.save(o.checkpoint_dir / RunFolder::final_checkpoint, drive_metadata());
  summary.completed = true;
  return summary;
}

}  // namespace sfs::sim
