#include "app/stages.hpp"

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <vector>
#include <sys/wait.h>
#include <unistd.h>

#include "core/child_process.hpp"
#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/json_text.hpp"
#include "core/fields.hpp"
#include "core/log.hpp"
#include "core/output_set.hpp"
#include "analysis/analyze.hpp"
#include "render/offscreen_window.hpp"
#include "report/report_currency.hpp"
#include "render/render_stage.hpp"
#include "report/compare_report.hpp"
#include "report/run_report.hpp"
#include "sim/simulate_stage.hpp"

namespace sfs::app {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json part(const json& preset, std::initializer_list<const char*> keys) {
  json out = json::object();
  for (const auto* k : keys) out[k] = preset.at(k);
  return out;
}

void write_preset(const fs::path& path, const json& p) { write_text_atomic(path, p.dump(2) + "\n"); }

/// The preset a stage records with the outputs it made: the folder's recorded preset with the
/// stage's own keys (`owned`) taken from the effective preset that made them. Each part of
/// preset.json so goes on describing the outputs that are there: a stage that did not run
/// changes none of it, and a stage that failed leaves the keys of the outputs it kept. A
/// folder without a preset one can read gets the effective preset whole.
json recorded_preset(const RunFolder& run, const Preset& effective, const std::vector<std::string>& owned) {
  const json made = effective.to_json();
  json recorded;
  try {
    recorded = parse_preset(run.read_preset()).to_json();
  } catch (const std::exception&) {
    return made;
  }
  for (const auto& k : owned) recorded[k] = made.at(k);
  return parse_preset(recorded).to_json();
}

/// The preset keys whose values describe each stage's outputs.
std::vector<std::string> owned_keys(const std::string& stage) {
  if (stage == "simulate") {
    std::vector<std::string> keys;
    const json part = simulation_part(json::object());
    for (const auto& [k, v] : part.items()) keys.push_back(k);
    return keys;
  }
  if (stage == "analyze") return {"analysis"};
  if (stage == "render") return {"render"};
  return {"name", "description", "notes"};  // report: the page that shows them
}

/// Runs body unless the stage is up to date. The body writes the stage's outputs into a staging
/// folder, which becomes the folder's outputs as one set (core/output_set.hpp), with preset.json
/// when `preset` is given (the effective preset that made them; recorded_preset), and then the
/// stage's stamp. A stage that fails or is refused (a --resume of another run) leaves the
/// earlier outputs and their stamp, which still describes them: a failure is never taken as
/// done, and what was done is not undone. A stage that is up to date writes nothing.
/// checkpoints/ and its unfinished copy hold the engine's checkpoints only: a folder, a link or
/// a user's file there would go when a simulation replaces them (the tenth review's U21).
void refuse_foreign_checkpoint_entries(const RunFolder& run) {
  for (const auto& folder : {run.checkpoints(), run.unfinished_checkpoints()}) {
    refuse_nested_entries(folder);
    refuse_files_not_named(folder, RunFolder::is_checkpoint_name, std::string("the engine's checkpoints (") + RunFolder::settled_checkpoint +
                           ", " + RunFolder::drive_checkpoint + ", " + RunFolder::final_checkpoint + ")");
  }
}

void staged(const RunFolder& run, const StageInputs& in, const StageOptions& o, const std::function<void(const fs::path&)>& body,
            const Preset* preset = nullptr) {
  if (!o.force && stage_up_to_date(run, in)) {
    log::info(in.stage + ": up to date, skipped (use --force to re-run)");
    return;
  }
  // A run's folders that a stage replaces hold only its files: checked before hours of work,
  // and again before the commit (something put there meanwhile).
  const auto refuse_nested = [&] {
    for (const auto& out : in.outputs) {
      refuse_nested_entries(out);
      // A user's file put into a folder the stage replaces whole (figures/notes.txt) would go
      // with it: refused, as a folder there is (the eighth review's 3.6).
      refuse_files_not_made_by(run, in.stage, out);
    }
    if (in.stage == "simulate") refuse_foreign_checkpoint_entries(run);
  };
  refuse_nested();
  log::info(in.stage + ": running");
  OutputSet set(run.dir(), in.stage);
  body(set.staging());
  if (preset) write_preset(set.staging() / "preset.json", recorded_preset(run, *preset, owned_keys(in.stage)));
  refuse_nested();
  set.commit();
  record_stage(run, in);
  log::info(in.stage + ": done");
}

/// Every file of figures/ (the figures a report shows), for the report's stamp.
std::vector<fs::path> figure_files(const RunFolder& run) {
  std::vector<fs::path> out = {run.figures() / "manifest.json"};
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(run.figures(), ec))
    if (e.is_regular_file(ec) && !is_temporary_name(e.path()) && e.path().filename() != "manifest.json") out.push_back(e.path());
  std::sort(out.begin() + 1, out.end());
  return out;
}

/// --reuse-fields: whether the folder holds a finished simulation of this preset's simulation
/// keys by sfsreport's engine (then it is taken as made, and the revision that made it is
/// logged). No fields.h5: false, and the stage simulates. A fields.h5 that is unreadable,
/// another engine's or of other settings is refused (ConfigError): simulating over a file the
/// user asked to keep would cost hours and replace it.
bool reusable_fields(const RunFolder& run, const json& simulation_keys) {
  const std::string name = run.fields().string();
  if (!std::filesystem::exists(run.fields())) {
    log::warn("simulate: --reuse-fields: " + name + " does not exist; simulating");
    return false;
  }
  const std::string keep = "; remove it to simulate again, or run without --reuse-fields";
  Fields f;
  try {
    f = read_fields(run.fields());
  } catch (const RuntimeError& e) {
    throw ConfigError(std::string("--reuse-fields: ") + e.what() + keep);
  }
  const std::string engine = string_value(f.provenance, "engine");
  if (engine != sim::engine_name)
    throw ConfigError("--reuse-fields: " + name + " was not simulated by sfsreport's engine (" +
                      (engine.empty() ? std::string("no engine recorded") : engine) + ")" + keep);
  std::vector<std::string> diff;
  try {
    diff = differing_keys(simulation_part(parse_preset(f.preset).to_json()), simulation_keys);
  } catch (const std::exception& e) {
    throw ConfigError("--reuse-fields: the preset recorded in " + name + " is not one this sfsreport reads (" + e.what() + ")" +
                      keep);
  }
  if (!diff.empty()) {
    std::string keys;
    for (const auto& k : diff) keys += (keys.empty() ? "" : ", ") + k;
    throw ConfigError("--reuse-fields: " + name + " was made with other simulation settings (" + keys + ")" + keep);
  }
  log::info("simulate: --reuse-fields: " + name + " has this preset's simulation keys; taken as made (git " +
            string_value(f.provenance, "git_revision", "unknown") + ", " + string_value(f.provenance, "finished", "?") + ")");
  return true;
}

/// Whether fields.h5 holds another engine's run (LAMMPS's, from `lammps import`) of this
/// preset's simulation keys: then it is the folder's simulation, taken as made, whichever
/// revision imported it; simulating would replace LAMMPS's run by the engine's without a word.
/// Of other keys: refused (ConfigError), as the engine's fields would be. The engine's own
/// fields.h5 (or none): false, and the stamps decide.
bool imported_fields(const RunFolder& run, const json& simulation_keys) {
  std::error_code ec;
  if (!fs::is_regular_file(run.fields(), ec)) return false;
  Fields f;
  try {
    f = read_fields(run.fields());
  } catch (const RuntimeError&) {
    return false;  // unreadable: the stage simulates over it, as before
  }
  const std::string engine = string_value(f.provenance, "engine");
  if (engine.empty() || engine == sim::engine_name) return false;
  const std::string name = run.fields().string();
  const std::string how = "; import the dumps of a deck of this preset again (`sfsreport lammps import`), or give --force to "
                          "simulate with sfsreport's engine over it";
  std::vector<std::string> diff;
  try {
    diff = differing_keys(simulation_part(parse_preset(f.preset).to_json()), simulation_keys);
  } catch (const std::exception& e) {
    throw ConfigError("simulate: " + name + " holds " + engine + "'s run with a preset this sfsreport does not read (" + e.what() +
                      ")" + how);
  }
  if (!diff.empty()) {
    std::string keys;
    for (const auto& k : diff) keys += (keys.empty() ? "" : ", ") + k;
    throw ConfigError("simulate: " + name + " holds " + engine + "'s run of other simulation settings (" + keys + ")" + how);
  }
  log::info("simulate: " + name + " holds " + engine + "'s run of this preset's simulation keys (lammps import); taken as made");
  return true;
}

/// preset.json describes fields.h5 (docs/design.md §13): its simulation keys are those the
/// fields were made with. One edited by hand since (the thirteenth review's F1: seed 7's fields
/// under "seed": 123) would have render, report and a build that keeps fields.h5 describe
/// another run than the folder holds: refused before such a stage (exit 2, the keys named).
void check_preset_describes_fields(const RunFolder& run, const std::string& stage) {
  std::error_code ec;
  if (!fs::exists(run.fields(), ec) || !fs::exists(run.preset(), ec)) return;
  json recorded, made_with;
  try {
    recorded = simulation_part(parse_preset(run.read_preset()).to_json());
  } catch (const std::exception& e) {
    // Refused here, not only where a stage reads it: a stage up to date reads nothing, and a
    // build then called the folder current around it (the seventeenth review's 66).
    throw ConfigError(stage + ": " + run.preset().string() + " cannot be read as the preset " + run.fields().string() + " was made with (" +
                      e.what() + "): restore it, or simulate again (build --force)");
  }
  try {
    made_with = simulation_part(parse_preset(read_fields_preset(run.fields())).to_json());
  } catch (const std::exception& e) {
    throw RuntimeError(stage + ": the preset " + run.fields().string() + " records cannot be read (" + e.what() +
                       "); simulate again (--force)");
  }
  const auto diff = differing_keys(made_with, recorded);
  if (diff.empty()) return;
  std::string keys;
  for (const auto& k : diff) keys += (keys.empty() ? "" : ", ") + k;
  throw ConfigError(stage + ": " + run.preset().string() + " is not the preset " + run.fields().string() + " was made with (" + keys +
                    (diff.size() == 1 ? " differs" : " differ") + "): edited since? Its simulation keys must describe the fields; restore them, or simulate again " +
                    "(build --force) for the new ones");
}

}  // namespace

void run_simulate(const RunFolder& run, const Preset& preset, const StageOptions& o) {
  const auto j = preset.to_json();
  StageInputs in{"simulate", simulation_part(j), {}, {run.fields()}};
  if (!o.force && !stage_up_to_date(run, in) &&
      (imported_fields(run, in.preset_part) || (o.reuse_fields && reusable_fields(run, in.preset_part)))) {
    record_stage(run, in);
    // The same simulation keys: they describe fields.h5. The folder's other parts stay.
    write_preset(run.preset(), recorded_preset(run, preset, owned_keys("simulate")));
    return;
  }
  // The folder's preset goes with the fields.h5 it describes, in one set.
  bool simulated = false;
  staged(run, in, o, [&](const fs::path& out) {
    sim::simulate_to_fields(preset, run, {o.resume, -1}, out);
    simulated = fs::exists(out / "fields.h5");
  }, &preset);
  // Committed: checkpoints/ is now the finished run's, and the unfinished copy (its links) goes.
  if (simulated) fs::remove_all(run.unfinished_checkpoints());
}

void run_analyze(const RunFolder& run, const Preset& preset, const StageOptions& o) {
  check_preset_describes_fields(run, "analyze");
  StageInputs in{"analyze", part(preset.to_json(), {"analysis", "driving", "geometry", "material"}),
                 {run.fields()}, {run.analysis(), run.dir() / "analysis.json"}};
  staged(run, in, o, [&](const fs::path& out) { analysis::analyze_stage(preset, run, out); }, o.record_preset ? &preset : nullptr);
}

/// The analysis render and report read is the set analyze made: analysis.h5 and analysis.json
/// as its stamp records them. One edited by hand since (the sixteenth review's 26: an
/// analysis.json with another I_cut, beside which render and report said "up to date") is
/// refused before such a stage, named. A folder without analyze's stamp (copied from an older
/// revision) cannot say, and is taken as it is.
void check_analysis_as_made(const RunFolder& run, const std::string& stage) {
  const auto edited = changed_outputs(run, "analyze", {run.analysis(), run.dir() / "analysis.json"});
  if (edited.empty()) return;
  throw RuntimeError(stage + ": " + (run.dir() / edited.front()).string() + " is not as analyze made it (edited since?); re-run `sfsreport analyze " +
                     run.dir().string() + " --force`");
}

/// The longest a render under the Xvfb fallback may take [s].
constexpr double xvfb_render_limit_s = 1800.0;

void run_render(const RunFolder& run, const Preset& preset, const StageOptions& o) {
  check_preset_describes_fields(run, "render");
  check_analysis_as_made(run, "render");
  StageInputs in{"render", part(preset.to_json(), {"render", "analysis"}),
                 {run.fields(), run.analysis()}, {run.figures()}};
  staged(run, in, o, [&](const fs::path& out) {
    if (render::OffscreenWindow::glx_backend() || render::OffscreenWindow::osmesa_available()) {
      (void)render::render_stage(preset, run, out / "figures");
      return;
    }
    // The fallback: no OSMesa context here, so run this stage again under Xvfb with VTK's
    // own GLX window (the GLX shim then forwards to the real libGLX). The child is started
    // from an argument vector: the run folder's name never meets a shell.
    // (With Mesa's own settings given, no context is refused before any work, by
    // render::check_render_environment: the fallback's GLX would be the same Mesa.)
    if (!on_path("Xvfb"))
      throw RuntimeError("render: no OSMesa context can be made and Xvfb (package xvfb) is missing");
    log::info("render: OSMesa unavailable; falling back to Xvfb (SFS_GL_BACKEND=glx)");
    const std::string self = self_executable();
    bool ok = false, timed_out = false;
    // The X server is started here, not by xvfb-run: it gets none of this command's
    // descriptors (the folder's lock, handed to the render child only) and dies with it
    // (PR_SET_PDEATHSIG). Started by xvfb-run, it inherited the lock and outlived a killed
    // render, and the folder stayed "in use" until it was killed by hand (the eleventh
    // review's M2, M3). A display number from our pid; -noreset: an X server resets when its
    // last client leaves, and every figure opens and closes its own connection, so the next
    // figure's XOpenDisplay could land in the reset ("bad X server connection"; 1 run in 3 on a
    // loaded 2-core machine, 0 in 25 with it). Up to three tries, on other displays, for a
    // server that fails to start.
    for (int attempt = 0; attempt < 3 && !ok; ++attempt) {
      const int display = 100 + (::getpid() + 37 * attempt) % 800;
      std::string display_name = std::to_string(display);
      display_name.insert(0, 1, ':');  // (not ":" + to_string(): GCC 12's false -Wrestrict)
      const Child server = spawn({"Xvfb", display_name, "-screen", "0", "1280x1024x24", "-noreset", "-nolisten", "tcp"});
      // Ready once its socket is there (10 s at most), unless it ended (the display was taken).
      const fs::path socket = "/tmp/.X11-unix/X" + std::to_string(display);
      bool ready = false, ended = false;
      for (int waited = 0; waited < 1000 && !ready && !ended; ++waited) {
        int status = 0;
        ended = ::waitpid(server.pid, &status, WNOHANG) == server.pid;
        ready = !ended && fs::exists(socket);
        if (!ready && !ended) ::usleep(10000);
      }
      if (ready) {
        std::vector<std::string> argv = {"env", "DISPLAY=" + display_name, "SFS_GL_BACKEND=glx", self, "-q", "render",
                                         run.dir().string(), "--force"};
        // The child renders with this command's preset (and commits its own figures).
        for (const auto& s : o.overrides) argv.insert(argv.end(), {"--set", s});
        SpawnOptions child;
        if (o.lock) child.env = {o.lock->child_environment()}, child.keep_fds = o.lock->descriptors();
        // The child takes the writer's token over for its life (a member's render: its build
        // took the lock over from the sweep).
        RunLock::Lending lending(o.lock);
        // Bounded, as the OSMesa probe is: a GLX that hangs must not hold the command (and the
        // folder's lock) for ever. A render takes seconds to a minute; the bound is 30 minutes.
        const auto code = wait_within(spawn(argv, child), xvfb_render_limit_s);
        lending.take_back();
        timed_out = !code;
        ok = code && *code == 0;
      }
      if (!ended) (void)stop(server, 5.0);  // an X server that ignores SIGTERM is killed, not waited on
      if (timed_out)
        throw RuntimeError("render: the render under Xvfb (display " + display_name + ") did not finish within " +
                           std::to_string(static_cast<int>(xvfb_render_limit_s / 60)) + " minutes and was stopped; see run.log");
      if (!ok) log::warn("render under Xvfb failed (display " + display_name + (ready ? "" : ", whose server did not start") +
                         ")" + (attempt < 2 ? "; trying another display" : ""));
    }
    if (!ok) throw RuntimeError("render: the Xvfb fallback failed three times (see run.log)" + render::OffscreenWindow::mesa_settings_note());
  }, o.record_preset ? &preset : nullptr);
}

void run_report(const RunFolder& run, const Preset& preset, const StageOptions& o) {
  check_preset_describes_fields(run, "report");
  check_analysis_as_made(run, "report");
  // The figures it shows are its inputs too, not only the manifest: a stamp of these is
  // never taken for a folder whose figures changed since.
  std::vector<fs::path> inputs = {run.fields(), run.analysis()};
  for (const auto& f : figure_files(run)) inputs.push_back(f);
  StageInputs in{"report", preset.to_json(), inputs, {run.report_json(), run.index_html()}};
  staged(run, in, o, [&](const fs::path& out) { report::report_stage(preset, run, out); }, o.record_preset ? &preset : nullptr);
}

void run_compare(const std::filesystem::path& a, const std::filesystem::path& b, const std::filesystem::path& out) {
  // figures/ is replaced whole by the set (OutputSet::commit): its a/ and b/ are its own, and
  // a user's file there is refused (the comparison's stamp lists what it made), before the
  // work and again before the commit.
  const auto refuse_foreign = [&] {
    refuse_nested_entries(out / "figures", {"a", "b"});
    refuse_files_not_made_by(RunFolder(out), report::summary_stage("compare.json"), out / "figures");
  };
  refuse_foreign();
  OutputSet set(out, "compare");  // compare.json, index.html and figures/: one set
  const std::string summary = report::compare_stage(a, b, set.staging());
  refuse_foreign();
  set.commit();
  report::record_summary(out, "compare.json");  // what it made, for the next comparison here
  log::info("report --compare: " + summary + " -> " + (out / "index.html").string());
}

void run_build(const RunFolder& run, const Preset& preset, const StageOptions& o) {
  // Each stage records its own keys with the outputs it makes (recorded_preset).
  StageOptions each = o;
  each.record_preset = true;
  // Refused before the first stage, not after the simulation: the folders stages replace whole.
  refuse_foreign_checkpoint_entries(run);
  refuse_nested_entries(run.figures());
  refuse_files_not_made_by(run, "render", run.figures());
  run_simulate(run, preset, each);
  run_analyze(run, preset, each);
  run_render(run, preset, each);
  run_report(run, preset, each);
  log::info("report: " + std::filesystem::absolute(run.index_html()).lexically_normal().string());
}

}  // namespace sfs::app
