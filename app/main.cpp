// sfsreport: the command line. It parses arguments and wires the stages together;
// the work is done by the libraries. Exit codes: 0 success, 1 runtime failure,
// 2 usage or configuration error (README).
#include <CLI/CLI.hpp>
#include <H5Cpp.h>
#include <cctype>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <omp.h>

#include "app/ensemble.hpp"
#include "app/folder_session.hpp"
#include "app/lammps_export_command.hpp"
#include "app/openmp_environment.hpp"
#include "app/stages.hpp"
#include "app/sweep.hpp"
#include "core/atomic_file.hpp"
#include "core/crash_report.hpp"
#include "core/errors.hpp"
#include "core/log.hpp"
#include "core/preset.hpp"
#include "core/provenance.hpp"
#include "core/folder_kind.hpp"
#include "core/folder_links.hpp"
#include "core/json_text.hpp"
#include "core/run_lock.hpp"
#include "report/run_index.hpp"
#include "lammps/import.hpp"
#include "render/render_environment.hpp"
#include "sim/preset_checks.hpp"

namespace {

using namespace sfs;
using nlohmann::json;

struct PresetArgs {
  std::string preset = "quick";
  std::vector<std::string> overrides;
};

void add_preset_args(CLI::App* cmd, PresetArgs& a) {
  cmd->add_option("-p,--preset", a.preset, "bundled preset name or preset file")
      ->capture_default_str();
  cmd->add_option("--set", a.overrides, "override a preset key: key.path=value (repeatable)");
}

/// The effective preset of a new run, or of an existing run folder plus overrides.
Preset effective_preset(const PresetArgs& a) {
  return sim::validated_preset(load_preset_json(a.preset, a.overrides));
}

/// What a stage command may change of a folder's preset: analyze its analysis keys, render its
/// render keys, report none (it shows the analysis and the figures as they were made).
std::string keys_taken(const std::string& command) {
  return command == "analyze" ? "analysis keys only" : command == "render" ? "render keys only" : "no key that changes the folder";
}

/// analyze, render and report take no simulation key: the folder's preset must go on
/// describing the fields.h5 it holds, which only simulate (or build, or lammps import) makes.
void refuse_simulation_keys(const std::vector<std::string>& overrides, const std::string& command) {
  for (const auto& o : overrides) {
    const std::string key = o.substr(0, o.find('='));
    if (is_simulation_key(key))
      throw ConfigError(command + ": --set " + o + ": '" + key + "' is a simulation key, and this folder's fields.h5 was " +
                        "simulated with its own value; " + command + " takes " + keys_taken(command) + " (simulate " +
                        "again into a new folder: sfsreport build -p PRESET --set " + o + " -o NEW_FOLDER)");
  }
}

/// A preset's name, description and notes say what simulation it is: in a run folder they are
/// those of the preset that made fields.h5, and a later stage may not rename it.
void refuse_description_keys(const std::vector<std::string>& overrides, const std::string& command) {
  for (const auto& o : overrides) {
    const std::string key = o.substr(0, o.find('='));
    const std::string top = key.substr(0, key.find_first_of(".["));
    if (top == "name" || top == "description" || top == "notes")
      throw ConfigError(command + ": --set " + o + ": '" + key + "' describes the simulation, and this folder's preset is " +
                        "the one that made its fields.h5; " + command + " takes " + keys_taken(command));
  }
}

/// Each stage command records in preset.json only the keys of its own stage: render draws
/// analysis.h5 as analyze made it, report shows the figures as render drew them, and analyze
/// draws no figure. An override that changes another stage's key (render for analyze; analysis
/// for render; analysis and render for report) would record a preset that the folder's outputs
/// were not made with.
void refuse_other_stage_changes(const Preset& folder, const Preset& effective, const std::vector<std::string>& overrides,
                                const std::string& command) {
  using Sections = std::vector<std::pair<std::string, std::string>>;
  const Sections others = command == "report"    ? Sections{{"analysis", "analyze"}, {"render", "render"}}
                          : command == "render"  ? Sections{{"analysis", "analyze"}}
                                                 : Sections{{"render", "render"}};
  for (const auto& [section, stage] : others) {
    const auto diff = differing_keys(folder.to_json().at(section), effective.to_json().at(section));
    if (diff.empty()) continue;
    std::string given;
    for (const auto& o : overrides)
      if (o.rfind(section, 0) == 0) given += (given.empty() ? "" : " --set ") + o;
    throw ConfigError(command + ": --set " + given + " changes " + section + "." + diff.front() + ", and this folder's " +
                      (section == "analysis" ? "analysis.h5 was made" : "figures were drawn") + " with its own value; run " +
                      stage + " with it first: sfsreport " + stage + " DIR --set " + given);
  }
}

Preset run_folder_preset(const RunFolder& run, const std::vector<std::string>& overrides) {
  auto j = run.read_preset();
  apply_overrides(j, overrides);
  try {
    return sim::validated_preset(j);
  } catch (const ConfigError& e) {
    // Named with the file it is in (the fourteenth review's case 9: "preset has unknown key"
    // alone), and the overrides, which may hold the key.
    throw ConfigError(run.preset().string() + (overrides.empty() ? std::string() : " with the --set overrides") + ": " + e.what());
  }
}

/// A command on a run folder that is not there is a usage error (exit 2), named.
void refuse_missing_run_folder(const std::filesystem::path& dir, const std::string& command) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw ConfigError(command + ": '" + dir.string() + "' is not a folder: give a run folder (made by `sfsreport build`)");
}

/// The command given ("render", "lammps export"), for messages.
std::string command_name(const CLI::App& app) {
  std::string name;
  for (const CLI::App* c = &app; !c->get_subcommands().empty();) {
    c = c->get_subcommands().front();
    name += (name.empty() ? "" : " ") + c->get_name();
  }
  return name;
}

int run(int argc, char** argv) {
  CLI::App app{"sfsreport: DEM split-bottom shear flows, coarse-grained stresses, the shear-free-sheet "
               "analysis of Depken et al. (2007), figures and reports"};
  app.require_subcommand(1);
  app.fallthrough();  // global options may follow the subcommand
  bool quiet = false;
  int threads = 0;
  app.add_flag("-q,--quiet", quiet, "print nothing but errors (also when CI=true)");
  app.add_option("-j,--threads", threads, "OpenMP threads (default: all cores)")
      ->check(CLI::Range(1, 1024));
  app.set_version_flag("-V,--version", "sfsreport " + version_string());
  // Every command's options at once: the man page is made from it (cmake/Install.cmake).
  app.set_help_all_flag("--help-all", "print this help with every command's options, and exit");

  app::StageOptions stage;
  PresetArgs preset_args;
  std::string out_dir = "runs/quick";
  std::string run_dir;
  std::vector<std::string> run_overrides;

  auto* build = app.add_subcommand("build", "simulate -> analyze -> render -> report, skipping stages that are up to date");
  add_preset_args(build, preset_args);
  build->add_option("-o,--output", out_dir, "run folder")->capture_default_str();
  auto* build_force = build->add_flag("--force", stage.force, "re-run every stage");
  build->add_flag("--resume", stage.resume, "continue an interrupted simulation from its newest checkpoint");
  const char* reuse_help = "take an existing fields.h5 made with this preset's simulation keys by any revision of sfsreport "
                           "(its provenance names it) instead of simulating again";
  build->add_flag("--reuse-fields", stage.reuse_fields, reuse_help)->excludes(build_force);
  app::EnsembleOptions ensemble;
  build->add_option("--realisations", ensemble.realisations,
                    "build N realisations of the preset (seeds seed, seed+1, ...) in OUT/realisation-K, and the ensemble report in OUT")
      ->check(CLI::Range(1, 1000));
  build->add_option("--jobs", ensemble.jobs, "realisations side by side (default: one per core)")->check(CLI::Range(1, 1024));

  auto* sweep = app.add_subcommand("sweep", "one run folder per value of preset keys (--vary), and a sweep report");
  add_preset_args(sweep, preset_args);
  std::string sweep_dir = "runs/sweep";
  sweep->add_option("-o,--output", sweep_dir, "sweep folder")->capture_default_str();
  std::vector<std::string> vary_specs;
  sweep->add_option("--vary", vary_specs, "key.path=value1,value2,... (repeatable: a grid)")->required();
  auto* sweep_force = sweep->add_flag("--force", stage.force, "re-run every stage of every member");
  sweep->add_flag("--resume", stage.resume, "continue interrupted members from their checkpoints");
  sweep->add_flag("--reuse-fields", stage.reuse_fields, reuse_help)->excludes(sweep_force);
  bool same_strain = false;
  sweep->add_flag("--same-strain", same_strain,
                  "members at another driving rate run to the same displacement (run and sampling times "
                  "as 1/rate, I_cut as the rate)");
  app::MemberOptions sweep_jobs;
  sweep->add_option("--jobs", sweep_jobs.jobs, "members side by side (default: one per core)")->check(CLI::Range(1, 1024));

  auto* simulate = app.add_subcommand("simulate", "run the DEM engine and write fields.h5");
  add_preset_args(simulate, preset_args);
  simulate->add_option("-o,--output", out_dir, "run folder")->capture_default_str();
  auto* simulate_force = simulate->add_flag("--force", stage.force, "re-run even when up to date");
  simulate->add_flag("--resume", stage.resume, "continue from the newest checkpoint");
  simulate->add_flag("--reuse-fields", stage.reuse_fields, reuse_help)->excludes(simulate_force);

  auto add_run_stage = [&](const char* name, const char* help) {
    auto* c = app.add_subcommand(name, help);
    c->add_option("run_dir", run_dir, "run folder")->required();
    c->add_option("--set", run_overrides, "override a preset key: key.path=value (repeatable)");
    c->add_flag("--force", stage.force, "re-run even when up to date");
    return c;
  };
  auto* analyze = add_run_stage("analyze", "fields.h5 -> analysis.h5 (SFS basis, ratios, fits, alpha)");
  auto* render = add_run_stage("render", "fields.h5 + analysis.h5 -> figures/*.png, *.vti, *.vtp");
  auto* report = app.add_subcommand("report", "-> report.json + index.html; or --compare RUN_A RUN_B");
  report->add_option("run_dir", run_dir, "run folder");
  report->add_option("--set", run_overrides, "override a preset key: key.path=value (repeatable)");
  report->add_flag("--force", stage.force, "re-run even when up to date");
  std::vector<std::string> compare;
  std::string compare_out = "runs/compare";
  report->add_option("--compare", compare, "two run folders to compare in one report")->expected(2);
  report->add_option("-o,--output", compare_out, "folder of the comparison report (with --compare)")->capture_default_str();

  auto* index = app.add_subcommand("index", "DIR/index.html + index.json: every run folder, sweep and ensemble below DIR");
  std::string index_dir;
  index->add_option("dir", index_dir, "folder holding run folders (runs/, CI's artifacts)")->required();
  bool index_force = false;
  index->add_flag("--force", index_force, "replace an index.html or index.json that sfsreport index did not write");

  auto* presets = app.add_subcommand("presets", "list, show or validate presets");
  presets->require_subcommand(1);
  presets->add_subcommand("list", "bundled presets");
  auto* show = presets->add_subcommand("show", "the effective preset, every key");
  std::string show_name;
  std::vector<std::string> show_overrides;
  show->add_option("preset", show_name, "name or file")->required();
  show->add_option("--set", show_overrides, "override a preset key: key.path=value");
  auto* validate = presets->add_subcommand("validate", "check preset files or names");
  std::vector<std::string> validate_names;
  validate->add_option("presets", validate_names, "names or files")->required();

  auto* lammps = app.add_subcommand("lammps", "LAMMPS back end for paper-scale runs");
  lammps->require_subcommand(1);
  auto* lexport = lammps->add_subcommand("export", "write a LAMMPS input deck of a preset");
  add_preset_args(lexport, preset_args);
  std::string export_dir;
  lexport->add_option("-o,--output", export_dir, "deck folder (default: runs/PRESET-lammps)");
  std::string export_from;
  lexport->add_option("--from", export_from, "run folder whose settled packing (checkpoints/settled.ckpt) the deck starts from");
  auto* limport = lammps->add_subcommand("import", "LAMMPS dumps -> fields.h5");
  limport->add_option("run_dir", run_dir, "run folder with the deck and dumps")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  const char* ci = std::getenv("CI");
  log::set_quiet(quiet || (ci && std::string(ci) == "true"));
  if (threads > 0) omp_set_num_threads(threads);
  install_crash_report(command_name(app));
  app::check_openmp_environment(threads);
  // Every OpenMP worker gets its crash stack too, before any work: a worker's stack overflow
  // (OMP_STACKSIZE=16K) ended the process without a word.
#pragma omp parallel
  give_this_thread_a_crash_stack();
  // A command that draws checks what VTK and Mesa will read before it does any work.
  if (build->parsed() || sweep->parsed() || render->parsed()) render::check_render_environment();

  if (sweep->parsed()) {
    std::vector<app::Variation> vary;
    for (const auto& v : vary_specs) vary.push_back(app::parse_variation(v));
    // A key --vary gives that --set or another --vary gives too would be silently dropped (the
    // fourteenth review's cases 88-91).
    {
      std::vector<std::pair<std::string, std::string>> given;
      for (const auto& o : preset_args.overrides) given.emplace_back(o.substr(0, o.find('=')), "--set " + o);
      for (std::size_t k = 0; k < vary.size(); ++k) given.emplace_back(vary[k].key, "--vary " + vary_specs[k]);
      refuse_overlapping_keys(given);
    }
    const json base = load_preset_json(preset_args.preset, preset_args.overrides);
    (void)sim::validated_preset(base);  // the base itself must be valid
    check_output_folder(sweep_dir, FolderKind::sweep, stage.force);
    RunFolder folder(sweep_dir);
    app::FolderSession session(folder, FolderKind::sweep, "sweep");
    // The folder's preset.json is written once its members are locked (app/members.hpp).
    sweep_jobs.threads = threads;
    app::run_sweep(sweep_dir, base, vary, stage, sweep_jobs, same_strain);
    return 0;
  }
  if (build->parsed() && ensemble.realisations > 1) {
    const Preset p = effective_preset(preset_args);
    check_output_folder(out_dir, FolderKind::ensemble, stage.force);
    RunFolder folder(out_dir);
    app::FolderSession session(folder, FolderKind::ensemble, "build --realisations " + std::to_string(ensemble.realisations));
    // The folder's preset.json is written once its members are locked (app/members.hpp).
    ensemble.threads = threads;
    app::run_ensemble(out_dir, p, stage, ensemble);
    return 0;
  }
  if (build->parsed() || simulate->parsed()) {
    const Preset p = effective_preset(preset_args);
    check_output_folder(out_dir, FolderKind::run, stage.force);
    RunFolder folder(out_dir);
    app::FolderSession session(folder, FolderKind::run, build->parsed() ? "build" : "simulate");
    stage.lock = &session.lock;
    log::info("preset '" + p.name + "', seed " + std::to_string(p.seed));
    // preset.json is written once fields.h5 is (run_simulate): until then the folder's
    // preset goes on describing the folder's fields.
    if (build->parsed())
      app::run_build(folder, p, stage);
    else
      app::run_simulate(folder, p, stage);
    return 0;
  }
  if (report->parsed() && !compare.empty()) {
    if (!run_dir.empty()) throw ConfigError("report: give either a run folder or --compare RUN_A RUN_B, not both");
    // A comparison reads the two reports as they are: a key given would change nothing.
    if (!run_overrides.empty())
      throw ConfigError("report --compare: --set " + run_overrides.front() + ": a comparison takes no preset key (it compares " +
                        "the two runs' reports as they are); run `sfsreport report RUN --set ...` on a run first");
    // The output folder (and its log) is made only once both inputs are there.
    // The kinds of the folders there first: `sfsreport report` is the advice only for a run folder.
    for (const auto& run : compare)
      if (std::filesystem::exists(run)) require_folder_kind(run, FolderKind::run, "report --compare");
    for (const auto& run : compare)
      if (!std::filesystem::exists(std::filesystem::path(run) / "report.json"))
        throw RuntimeError("report --compare: " + run + "/report.json is missing; run `sfsreport report " + run + "` first");
    // A run compared with itself (by another name, or a link) compares nothing.
    if (std::error_code ec; std::filesystem::equivalent(compare[0], compare[1], ec))
      throw ConfigError("report --compare: '" + compare[0] + "' and '" + compare[1] + "' are the same run folder: give two runs");
    check_output_apart_from_inputs(compare_out, {compare[0], compare[1]}, "report --compare");
    check_output_folder(compare_out, FolderKind::comparison, stage.force);
    // The runs are read under their own (shared) locks: never while a writer replaces them.
    const RunLock read_a(compare[0], RunLock::Mode::shared), read_b(compare[1], RunLock::Mode::shared);
    RunFolder out(compare_out);
    app::FolderSession session(out, FolderKind::comparison, "report --compare " + compare[0] + " " + compare[1]);
    app::run_compare(compare[0], compare[1], compare_out);
    return 0;
  }
  if (report->parsed() && run_dir.empty()) throw ConfigError("report: give a run folder, or --compare RUN_A RUN_B");
  if (analyze->parsed() || render->parsed() || report->parsed()) {
    RunFolder folder(run_dir);
    const char* name = analyze->parsed() ? "analyze" : render->parsed() ? "render" : "report";
    refuse_missing_run_folder(folder.dir(), name);
    // (A folder with nothing of a run yet is named by its missing preset.json, exit 1.)
    if (read_folder_kind(folder.dir()) != FolderKind::absent) require_folder_kind(folder.dir(), FolderKind::run, name);
    refuse_links_in(folder.dir());  // (again under the lock) before its preset is read
    refuse_simulation_keys(run_overrides, name);
    refuse_description_keys(run_overrides, name);
    // A folder without a preset is named by it before anything is made in it; the session
    // then, under the lock, finishes what a killed command left (a stage's outputs half
    // committed) before the folder's preset is read.
    if (!std::filesystem::exists(folder.preset())) (void)run_folder_preset(folder, run_overrides);
    app::FolderSession session(folder, FolderKind::run, name);
    stage.lock = &session.lock;
    const Preset p = run_folder_preset(folder, run_overrides);
    refuse_other_stage_changes(run_folder_preset(folder, {}), p, run_overrides, name);
    // The overrides become the folder's preset with the outputs they made, in one set.
    stage.overrides = run_overrides;
    stage.record_preset = !run_overrides.empty();
    if (analyze->parsed()) app::run_analyze(folder, p, stage);
    if (render->parsed()) app::run_render(folder, p, stage);
    if (report->parsed()) app::run_report(folder, p, stage);
    return 0;
  }
  if (index->parsed()) {
    report::index_stage(index_dir, index_force);
    return 0;
  }
  if (presets->parsed()) {
    if (presets->got_subcommand("list")) {
      for (const auto& n : bundled_presets()) {
        const auto p = parse_preset(load_preset_json(n, {}));
        std::cout << n << "\t" << p.description << "\n";
      }
    } else if (show->parsed()) {
      std::cout << sim::validated_preset(load_preset_json(show_name, show_overrides)).to_json().dump(2)
                << "\n";
    } else if (validate->parsed()) {
      for (const auto& n : validate_names) {
        (void)sim::validated_preset(load_preset_json(n, {}));
        if (!log::quiet()) std::cout << n << ": valid\n";
      }
    }
    return 0;
  }
  if (lexport->parsed()) {
    const Preset p = effective_preset(preset_args);
    if (export_dir.empty()) {
      std::string safe = p.name;  // a preset's name is free text: keep it to one plain folder name
      for (auto& c : safe)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
      export_dir = "runs/" + safe + "-lammps";
    }
    check_output_folder(export_dir, FolderKind::run, false);
    // A --from folder that is not there is bad input, as for analyze, render and report (exit 2).
    if (!export_from.empty()) refuse_missing_run_folder(export_from, "lammps export --from");
    std::optional<RunLock> read_from;
    if (!export_from.empty()) {
      require_folder_kind(export_from, FolderKind::run, "lammps export --from");
      check_output_apart_from_inputs(export_dir, {export_from},
                                     "lammps export (a deck starts from its own folder's packing without --from)");
      read_from.emplace(export_from, RunLock::Mode::shared);  // the packing is read under the run's (shared) lock
    }
    RunFolder folder(export_dir);
    app::FolderSession session(folder, FolderKind::run, "lammps export");
    app::run_lammps_export(folder, p, export_from.empty() ? std::nullopt : std::optional<std::filesystem::path>(export_from));
    log::info("run it: cd " + export_dir + " && mpirun -np N lmp -in deck.in; then: sfsreport lammps import " + export_dir);
    return 0;
  }
  if (limport->parsed()) {
    RunFolder folder(run_dir);
    refuse_missing_run_folder(folder.dir(), "lammps import");
    if (read_folder_kind(folder.dir()) != FolderKind::absent) require_folder_kind(folder.dir(), FolderKind::run, "lammps import");
    refuse_links_in(folder.dir());
    // As for the stages: a missing preset is named first; then, under the lock, what a killed
    // export left half committed is finished before the preset is read (the thirteenth
    // review's F4: the deck was checked against the preset.json of before the commit).
    if (!std::filesystem::exists(folder.preset())) (void)run_folder_preset(folder, {});
    app::FolderSession session(folder, FolderKind::run, "lammps import");
    const Preset p = run_folder_preset(folder, {});
    (void)lammps::lammps_import(p, folder);
    return 0;
  }
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  // A probe of the OpenMP settings (app/openmp_environment.hpp): libgomp has read them already.
  if (sfs::app::is_openmp_probe(argc, argv)) return sfs::app::run_openmp_probe(argc, argv);
  // A file size limit (ulimit -f) reached would end the process by SIGXFSZ without a word;
  // ignored, the write fails with EFBIG, which the writer names as for a full disk.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    return run(argc, argv);
  } catch (const sfs::ConfigError& e) {
    sfs::log::error(e.what());
    return 2;
  } catch (const sfs::NotImplementedError& e) {
    sfs::log::error(e.what());
    return 1;
  } catch (const nlohmann::json::exception& e) {
    // Every JSON a command reads is checked where it is read (core/json_text.hpp); one that
    // still gets here is this program's fault, said in its own words.
    sfs::log::error("internal error: unexpected JSON (" + sfs::json_error_text(e) + "); please report it");
    return 1;
  } catch (const std::bad_alloc&) {
    sfs::log::error("out of memory");
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    sfs::log::error("cannot use '" + e.path1().string() + "': " + e.code().message());
    return 1;
  } catch (const H5::Exception& e) {  // not a std::exception: every HDF5 reader catches its own
    sfs::log::error("HDF5: " + e.getDetailMsg());
    return 1;
  } catch (const std::exception& e) {
    sfs::log::error(e.what());
    return 1;
  }
}
