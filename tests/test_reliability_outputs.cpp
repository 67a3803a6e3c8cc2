// Reliability of outputs (README, "Reliability"): a stage's outputs replaced as one set, the
// folder's preset.json written only with the fields.h5 it describes, and a LAMMPS deck started
// only from a packing of its own settings.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "core/atomic_file.hpp"
#include "core/preset.hpp"
#include "core/run_lock.hpp"
#include "core/sha256.hpp"
#include "reliability_fixture.hpp"
#include "test_util.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using sfs::test::Reliability;
using sfs::test::file_hashes;
using sfs::test::run_binary;
using sfs::test::start_binary;

/// The staging folders (DIR/.STAGE.tmp.PID) a command left in dir.
std::vector<fs::path> staging_folders(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && sfs::is_temporary_name(e.path())) out.push_back(e.path());
  return out;
}

}  // namespace

TEST_F(Reliability, AStageReplacesItsOutputsAsOneSet) {
  // The case: analyze with a full disk replaced analysis.json with the new I_cut and
  // kept the old analysis.h5. Now neither is replaced, nor preset.json, which the --set goes to.
  const fs::path run = copy("one-set");
  const auto before = file_hashes(run);
  auto r = run_binary({"--quiet", "analyze", run.string(), "--force", "--set", "analysis.I_cut=6e-5"},
                      static_cast<long>(fs::file_size(run / "analysis.h5") / 3));
  EXPECT_NE(r.exit_code, 0) << r.output;
  for (const char* f : {"analysis.json", "analysis.h5", "preset.json"}) EXPECT_EQ(sfs::sha256_file(run / f), before.at(f)) << f;

  // Render with a full disk: no new figure beside old ones, the manifest and figures as they were.
  const auto figures_before = file_hashes(run / "figures");
  r = run_binary({"--quiet", "render", run.string(), "--force", "--set", "render.width=420"}, 20000);
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_EQ(file_hashes(run / "figures"), figures_before);
  // (The seventh review's 7.22: VTK's own coloured "vtkPNGWriter … Ran out of disk space" line
  // reached the terminal under --quiet, escape sequences and all, before the tool's message.
  // It goes to run.log as a warning, the tool's own error to the terminal.)
  EXPECT_EQ(r.output.find('\x1b'), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("vtkPNGWriter"), std::string::npos) << r.output;
  // (and the eighth review's 7.1: libpng's own "Write Error" lines; PNGs are encoded in memory
  // and written by the tool, whose message names the figure)
  EXPECT_EQ(r.output.find("libpng"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(".png"), std::string::npos) << r.output;

  // Render killed with SIGKILL half-way through its figures: the same. (Should a loaded machine
  // let the render finish before the kill, its figures are rightly the folder's: it is tried
  // again with other figures.)
  auto before_kill = file_hashes(run / "figures");
  // Half-way: five new figures made (staged, or, were they written in place, in figures/).
  const auto new_figures = [&] {
    std::size_t made = 0;
    std::error_code ec;
    for (const auto& s : staging_folders(run))
      for (const auto& e : fs::directory_iterator(s / "figures", ec)) made += e.path().extension() == ".png";
    for (const auto& [name, sha] : before_kill)
      made += name.ends_with(".png") && fs::exists(run / "figures" / name) && sfs::sha256_file(run / "figures" / name) != sha;
    return made;
  };
  bool killed_halfway = false;
  for (int attempt = 0; attempt < 3 && !killed_halfway; ++attempt) {
    before_kill = file_hashes(run / "figures");
    const pid_t pid =
        sfs::test::start_binary({"--quiet", "render", run.string(), "--force", "--set", "render.width=" + std::to_string(440 + 20 * attempt)});
    bool halfway = false;
    for (int t = 0; t < 600 && !halfway; ++t) ::usleep(20000), halfway = new_figures() >= 5;
    ::kill(pid, SIGKILL);
    if (sfs::test::finish_binary(pid).exit_code == 0) continue;  // it finished first
    killed_halfway = halfway;
    EXPECT_EQ(file_hashes(run / "figures"), before_kill);
  }
  EXPECT_TRUE(killed_halfway) << "render was never killed with five new figures made";
  // The next command removes the killed render's staging folder; the report is still of the
  // old figures, rightly up to date.
  r = run_binary({"--quiet", "report", run.string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(staging_folders(run).empty());

  // The report's stamp covers the figures it shows, not only the manifest: a figure changed
  // since (a mixed set of any origin) is not "up to date" but refused, by name.
  const fs::path mixed = copy("mixed-figures");
  sfs::write_text_atomic(mixed / "figures" / "map_theta.png", sfs::read_text(mixed / "figures" / "map_s11.png"));
  r = run_binary({"report", mixed.string()});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output.find("up to date"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("map_theta.png"), std::string::npos) << r.output;
  // A figure deleted since is not "up to date" for render either (the third review's case):
  // `build` draws it again, without --force.
  const fs::path gone = copy("gone-figure");
  fs::remove(gone / "figures" / "map_theta.png");
  r = run_binary({"--quiet", "render", gone.string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(gone / "figures" / "map_theta.png"));
}

TEST_F(Reliability, AKilledCommitIsFinishedByTheNextCommand) {
  // What a command killed between the commit record and its last move leaves: the record,
  // its staging folder, and (for a folder) the old one moved aside already.
  const fs::path run = copy("half-commit");
  const fs::path staging = run / ".render.tmp.99999";
  fs::create_directories(staging);
  sfs::write_text_atomic(staging / sfs::staging_marker, "sfsreport staging folder of render\n");
  fs::copy(run / "figures", staging / "figures", fs::copy_options::recursive);
  sfs::write_text_atomic(staging / "figures" / "note.txt", "of the new set");
  fs::rename(run / "figures", staging / ".replaced-figures");
  sfs::write_text_atomic(staging / "analysis.json", "{\"the new\": \"analysis.json\"}\n");
  sfs::write_text_atomic(run / ".sfsreport-commit.json",
                         json{{"stage", "render"}, {"staging", ".render.tmp.99999"}, {"names", {"analysis.json", "figures"}}}.dump());
  // A reader (which holds a shared lock, and may not finish it) refuses the half-moved set,
  // saying what finishes it (the fourth review's case), and moves nothing.
  const fs::path other = copy("half-commit-other");
  for (const auto& args : {std::vector<std::string>{"--quiet", "report", "--compare", run.string(), other.string(), "-o",
                                                    (dir_->path() / "half-cmp").string()},
                           std::vector<std::string>{"--quiet", "lammps", "export", "-p", (other / "preset.json").string(), "--from",
                                                    run.string(), "-o", (dir_->path() / "half-deck").string()}}) {
    const auto refused = run_binary(args);
    EXPECT_EQ(refused.exit_code, 1) << args[2] << ": " << refused.output;
    EXPECT_NE(refused.output.find("half-committed outputs of a killed command"), std::string::npos) << refused.output;
    EXPECT_TRUE(fs::exists(run / ".sfsreport-commit.json"));
  }
  EXPECT_FALSE(fs::exists(dir_->path() / "half-cmp"));
  // (simulate, up to date: the next writer finishes the commit and runs no stage over it.)
  const auto r = run_binary({"--quiet", "simulate", "-p", (run / "preset.json").string(), "-o", run.string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(sfs::read_text(run / "figures" / "note.txt"), "of the new set");
  EXPECT_EQ(sfs::read_text(run / "analysis.json"), "{\"the new\": \"analysis.json\"}\n");
  EXPECT_FALSE(fs::exists(staging));
  EXPECT_FALSE(fs::exists(run / ".sfsreport-commit.json"));
  // The review's case: a simulate killed after fields.h5 moved in and before preset.json did.
  // The next command finishes the commit before it reads the preset, so that it compares the
  // new fields with their own preset, and works the first time.
  const fs::path sim = copy("half-simulate");
  const fs::path sim_staging = sim / ".simulate.tmp.4242";
  fs::create_directories(sim_staging);
  sfs::write_text_atomic(sim_staging / sfs::staging_marker, "sfsreport staging folder of simulate\n");
  // (The earlier preset, of another seed: fields.h5 is not of it; the staged one is fields.h5's.)
  json earlier = json::parse(sfs::read_text(sim / "preset.json"));
  const json own_seed = earlier.at("seed");
  fs::copy_file(sim / "preset.json", sim_staging / "preset.json");
  earlier["seed"] = own_seed.get<std::uint64_t>() + 1;
  sfs::write_text_atomic(sim / "preset.json", earlier.dump(2) + "\n");
  sfs::write_text_atomic(sim / ".sfsreport-commit.json",
                         json{{"stage", "simulate"}, {"staging", ".simulate.tmp.4242"}, {"names", {"preset.json"}}}.dump());
  const auto a = run_binary({"--quiet", "analyze", sim.string(), "--force"});
  EXPECT_EQ(a.exit_code, 0) << a.output;
  EXPECT_EQ(json::parse(sfs::read_text(sim / "preset.json")).at("seed"), own_seed);
  EXPECT_FALSE(fs::exists(sim_staging));
  // A record that names files outside its folder is refused, and nothing is moved.
  sfs::write_text_atomic(run / ".sfsreport-commit.json",
                         json{{"stage", "x"}, {"staging", ".x.tmp.1"}, {"names", {"../outside"}}}.dump());
  const auto bad = run_binary({"--quiet", "report", run.string()});
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("outside its folder"), std::string::npos) << bad.output;

  // The fifth review's cases: a record is finished only when it names a staging folder the
  // tool made and outputs a stage makes, none a link. A nested run under its lock, .lock,
  // run.log, .stamps, a user's folder of a temporary's name: refused, named, untouched.
  const fs::path host = copy("forged-record");
  fs::rename(copy("forged-record-nested"), host / "sub");
  const sfs::RunLock nested(host / "sub");
  const fs::path marked = host / ".render.tmp.99";
  fs::create_directories(marked / "sub");
  sfs::write_text_atomic(marked / sfs::staging_marker, "sfsreport staging folder of render\n");
  for (const char* name : {"sub", ".lock", "run.log", ".stamps", ".sfsreport-folder.json"}) {
    if (std::string(name) != "sub") sfs::write_text_atomic(marked / name, "hi");
    sfs::write_text_atomic(host / ".sfsreport-commit.json",
                           json{{"stage", "render"}, {"staging", ".render.tmp.99"}, {"names", {name}}}.dump());
    const auto forged = run_binary({"--quiet", "report", host.string()});
    EXPECT_EQ(forged.exit_code, 1) << name << ": " << forged.output;
    EXPECT_NE(forged.output.find("which no stage commits"), std::string::npos) << name << ": " << forged.output;
  }
  EXPECT_TRUE(fs::exists(host / "sub" / "fields.h5"));
  EXPECT_NE(sfs::read_text(host / "run.log"), "hi");
  EXPECT_TRUE(fs::is_directory(host / ".stamps"));
  // A folder of a temporary's name without the marker is the user's, not a staging folder.
  const fs::path users = host / ".user.tmp.5";
  sfs::write_text_atomic(users / "analysis.json", "the user's");
  sfs::write_text_atomic(host / ".sfsreport-commit.json",
                         json{{"stage", "analyze"}, {"staging", ".user.tmp.5"}, {"names", {"analysis.json"}}}.dump());
  auto u = run_binary({"--quiet", "report", host.string()});
  EXPECT_EQ(u.exit_code, 1) << u.output;
  EXPECT_NE(u.output.find("no staging folder of sfsreport's"), std::string::npos) << u.output;
  EXPECT_EQ(sfs::read_text(users / "analysis.json"), "the user's");
  // A staged output that is a link is never put in place.
  fs::create_directory_symlink(dir_->path(), marked / "figures");
  sfs::write_text_atomic(host / ".sfsreport-commit.json",
                         json{{"stage", "render"}, {"staging", ".render.tmp.99"}, {"names", {"figures"}}}.dump());
  u = run_binary({"--quiet", "report", host.string()});
  EXPECT_EQ(u.exit_code, 1) << u.output;
  EXPECT_NE(u.output.find("is or holds a link"), std::string::npos) << u.output;
  EXPECT_FALSE(fs::is_symlink(host / "figures"));
  // A staging folder killed before its marker was in (empty, or only the marker's temporary)
  // is the tool's, and goes with the next command.
  fs::remove(host / ".sfsreport-commit.json");
  fs::remove_all(marked);
  fs::remove_all(users);
  sfs::write_text_atomic(host / ".report.tmp.77" / (std::string(".") + sfs::staging_marker + ".tmp.77"), "half a marker");
  u = run_binary({"--quiet", "report", host.string()});
  EXPECT_EQ(u.exit_code, 0) << u.output;
  EXPECT_FALSE(fs::exists(host / ".report.tmp.77"));
  // The tenth review's N10: a marked staging folder a killed command left, holding a folder or
  // a link no stage stages (a user's, put there since), is kept with a warning; one holding
  // only what stages make (files, figures/ and the old copy of one) goes.
  for (const std::string inner : {"mydir", "link"}) {
    const fs::path left = host / ".analyze.tmp.55";
    sfs::write_text_atomic(left / sfs::staging_marker, "sfsreport staging folder of analyze\n");
    sfs::write_text_atomic(left / "analysis.json", "staged");
    if (inner == "mydir") sfs::write_text_atomic(left / "mydir" / "mine.txt", "mine");
    else fs::create_directory_symlink(dir_->path(), left / "link");
    u = run_binary({"--quiet", "report", host.string()});
    EXPECT_EQ(u.exit_code, 0) << u.output;
    EXPECT_TRUE(fs::exists(fs::symlink_status(left / inner))) << inner;
    EXPECT_NE(sfs::read_text(host / "run.log").find("kept '" + left.string() + "'"), std::string::npos) << inner;
    fs::remove_all(left);
  }
  // The eleventh review's F9: a render killed inside its commit, then a user's file and folder
  // put into figures/: finishing the commit replaced figures/ with them in it. Refused, kept,
  // the commit left pending; once they are out, it is finished.
  {
    const fs::path killed = copy("killed-in-commit");
    const fs::path pending = killed / ".render.tmp.99996";
    sfs::write_text_atomic(pending / sfs::staging_marker, "sfsreport staging folder of render\n");
    fs::copy(killed / "figures", pending / "figures", fs::copy_options::recursive);
    sfs::write_text_atomic(killed / ".sfsreport-commit.json",
                           json{{"stage", "render"}, {"staging", pending.filename().string()}, {"names", {"figures"}}}.dump());
    for (const std::string mine : {"notes.txt", "mydir"}) {
      if (mine == "notes.txt") sfs::write_text_atomic(killed / "figures" / mine, "mine");
      else sfs::write_text_atomic(killed / "figures" / mine / "f", "mine");
      u = run_binary({"--quiet", "report", killed.string()});
      EXPECT_EQ(u.exit_code, 2) << mine << ": " << u.output;
      EXPECT_NE(u.output.find("figures/" + mine + (mine == "mydir" ? "' is a folder" : "' is not a file sfsreport made")), std::string::npos)
          << u.output;
      EXPECT_TRUE(fs::exists(killed / "figures" / mine)) << mine;
      EXPECT_TRUE(fs::exists(killed / ".sfsreport-commit.json"));
      fs::remove_all(killed / "figures" / mine);
    }
    u = run_binary({"--quiet", "report", killed.string()});
    EXPECT_EQ(u.exit_code, 0) << u.output;
    EXPECT_FALSE(fs::exists(killed / ".sfsreport-commit.json"));
  }
  const fs::path staged_only = host / ".render.tmp.56";
  sfs::write_text_atomic(staged_only / sfs::staging_marker, "sfsreport staging folder of render\n");
  sfs::write_text_atomic(staged_only / "figures" / "a.png", "png");
  sfs::write_text_atomic(staged_only / ".replaced-figures" / "b.png", "png");
  u = run_binary({"--quiet", "report", host.string()});
  EXPECT_EQ(u.exit_code, 0) << u.output;
  EXPECT_FALSE(fs::exists(staged_only));
}

TEST_F(Reliability, OnlyTheCommandThatWritesFieldsWritesPresetJson) {
  const fs::path run = copy("preset-writers");
  const auto before = file_hashes(run);
  const auto unchanged = [&](const std::string& why) {
    for (const char* f : {"preset.json", "report.json", "index.html", "analysis.h5", "figures/manifest.json"})
      EXPECT_EQ(sfs::sha256_file(run / f), before.at(f)) << why << ": " << f;
  };
  // The cases, and others of the kind: a simulation key given to analyze, render or
  // report is refused (exit 2, the key named), even at its current value.
  for (const auto& [command, set] : std::vector<std::pair<std::string, std::string>>{
           {"report", "seed=99"}, {"render", "run.duration=6"}, {"analyze", "sampling.every=100"},
           {"report", "material.kn=30000"}, {"analyze", "geometry={\"grains\": 400}"}, {"report", "seed=7"}}) {
    const auto r = run_binary({command, run.string(), "--set", set});
    EXPECT_EQ(r.exit_code, 2) << command << " --set " << set << ": " << r.output;
    const std::string named = set.substr(0, set.find('=')).insert(0, 1, '\'') + "' is a simulation key";
    EXPECT_NE(r.output.find(named), std::string::npos) << r.output;
    unchanged(command + " --set " + set);
  }
  // The review's cases: an analysis key given to render or report would record a preset that
  // analysis.h5 was not made with; refused the same way (exit 2, the key named).
  for (const auto& [command, set] : std::vector<std::pair<std::string, std::string>>{
           {"render", "analysis.I_cut=1e-3"}, {"report", "analysis.wall_margin=2.5"},
           {"render", "analysis.I_cut_scan=[1e-5,2e-5]"},
           // (the third review's: report shows figures that render drew with their own keys)
           {"report", "render.width=800"},
           // (the fourth review's: analyze draws no figure, so a render key there is recorded over old figures)
           {"analyze", "render.width=520"}}) {
    const auto r = run_binary({command, run.string(), "--set", set});
    EXPECT_EQ(r.exit_code, 2) << command << " --set " << set << ": " << r.output;
    EXPECT_NE(r.output.find("changes " + set.substr(0, set.find('='))), std::string::npos) << r.output;
    unchanged(command + " --set " + set);
  }
  // Nor may they rename the simulation (the second review's cases).
  for (const auto& [command, set] : std::vector<std::pair<std::string, std::string>>{
           {"report", "name=hacked"}, {"render", "description=another run"}, {"analyze", "notes=[\"a note\"]"}}) {
    const auto r = run_binary({command, run.string(), "--set", set});
    EXPECT_EQ(r.exit_code, 2) << command << " --set " << set << ": " << r.output;
    EXPECT_NE(r.output.find("describes the simulation"), std::string::npos) << r.output;
    unchanged(command + " --set " + set);
  }
  // A render key is a render's own.
  EXPECT_EQ(run_binary({"--quiet", "render", run.string(), "--set", "render.width=420"}).exit_code, 0);
  EXPECT_EQ(sfs::sha256_file(run / "analysis.h5"), before.at("analysis.h5"));
  EXPECT_EQ(run_binary({"--quiet", "analyze", run.string(), "--force"}).exit_code, 0) << "the folder still analyses";
  // An analysis key goes to preset.json with the analysis it made, the simulation keys as they were.
  ASSERT_EQ(run_binary({"--quiet", "analyze", run.string(), "--set", "analysis.I_cut=6e-5"}).exit_code, 0);
  const json p = json::parse(sfs::read_text(run / "preset.json"));
  EXPECT_EQ(p.at("analysis").at("I_cut"), 6e-5);
  EXPECT_EQ(sfs::simulation_part(p), sfs::simulation_part(json::parse(sfs::read_text(copy("reference") / "preset.json"))));

  // A sweep re-run with --reuse-fields and a new value rewrote member-K/preset.json, then
  // refused the member. Now the member's own build refuses, and its preset is kept.
  const fs::path sweep = dir_->path() / "reuse-sweep";
  fs::create_directories(sweep);
  fs::rename(copy("reuse-member"), sweep / "member-1");
  const std::string member_preset = sfs::sha256_file(sweep / "member-1" / "preset.json");
  auto r = run_binary(sfs::test::with_small_ci("sweep", {"-o", sweep.string(), "--vary", "seed=9", "--reuse-fields"}));
  // (bad input, exit 2, as the member's own refusal: the eighth review's 2.16 found it 1)
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(sfs::sha256_file(sweep / "member-1" / "preset.json"), member_preset);
  EXPECT_NE(sfs::read_text(sweep / "member-1" / "run.log").find("other simulation settings (seed)"), std::string::npos);
  // Nor does the failed sweep record its presets (the fifth review's case): they are its own
  // outputs, with its report, in one set.
  EXPECT_FALSE(fs::exists(sweep / "preset.json"));
  EXPECT_FALSE(fs::exists(sweep / ".member-presets"));

  // `lammps export -o EXISTING_RUN --set seed=9` rewrote preset.json over seed 7's fields.
  const fs::path deck = copy("deck-over-run");
  const std::string deck_preset = sfs::sha256_file(deck / "preset.json");
  std::vector<std::string> x = {"--quiet", "lammps", "export", "-p", (deck / "preset.json").string(), "-o", deck.string()};
  x.insert(x.end(), {"--set", "seed=9"});
  r = run_binary(x);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("(seed)"), std::string::npos) << r.output;
  EXPECT_EQ(sfs::sha256_file(deck / "preset.json"), deck_preset);
  EXPECT_FALSE(fs::exists(deck / "deck.in"));
  // With the run's own settings the deck is written from its packing, and preset.json kept.
  x.resize(x.size() - 2);
  r = run_binary(x);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(deck / "deck.in"));
  EXPECT_EQ(sfs::sha256_file(deck / "preset.json"), deck_preset);
}

TEST_F(Reliability, AStageThatDoesNotRunRecordsNoKeys) {
  // The fourth review's case: `simulate -o EXISTING` with only an analysis key changed skipped
  // the simulation as up to date and still wrote the key to preset.json, over the analysis.h5
  // that the old key made. Now a stage records only its own keys, with outputs it made.
  const fs::path run = copy("skipped-stages");
  const std::string preset = sfs::sha256_file(run / "preset.json");
  const auto build = [&](const std::string& command, const std::string& set, long fsize = -1) {
    return run_binary({"--quiet", command, "-p", (run / "preset.json").string(), "-o", run.string(), "--set", set}, fsize);
  };
  for (const char* set : {"analysis.I_cut=6e-5", "render.width=420", "name=renamed", "description=another"}) {
    EXPECT_EQ(build("simulate", set).exit_code, 0) << set;
    EXPECT_EQ(sfs::sha256_file(run / "preset.json"), preset) << "simulate --set " << set;
  }
  // A build whose analysis fails (a full disk) keeps the analysis keys of the analysis.h5 kept.
  const json old = json::parse(sfs::read_text(run / "preset.json"));
  auto r = build("build", "analysis.I_cut=6e-5", static_cast<long>(fs::file_size(run / "analysis.h5") / 3));
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_EQ(sfs::sha256_file(run / "preset.json"), preset);
  // A build that changes one stage's keys records them, and only them, with that stage's outputs.
  r = build("build", "render.width=420");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  json now = json::parse(sfs::read_text(run / "preset.json"));
  EXPECT_EQ(now.at("render").at("width"), 420);
  EXPECT_EQ(now.at("analysis"), old.at("analysis"));
  EXPECT_EQ(sfs::simulation_part(now), sfs::simulation_part(old));
  EXPECT_EQ(now.at("name"), old.at("name"));
  r = build("build", "name=renamed");  // the report's page shows the name: it records it
  ASSERT_EQ(r.exit_code, 0) << r.output;
  now = json::parse(sfs::read_text(run / "preset.json"));
  EXPECT_EQ(now.at("name"), "renamed");
  EXPECT_EQ(now.at("render").at("width"), 420);
  EXPECT_EQ(json::parse(sfs::read_text(run / "report.json")).at("preset").at("name"), "renamed");
}

TEST_F(Reliability, AKilledSimulationLeavesTheFinishedOnesCheckpoints) {
  // The fourth review's case: `simulate --force --set seed=9` killed half-way wrote seed 9's
  // settled.ckpt into checkpoints/, beside seed 7's fields.h5 and preset.json. Now a running
  // simulation writes checkpoints-unfinished/, and checkpoints/ changes only with fields.h5.
  const fs::path run = copy("killed-simulation");
  const auto before = file_hashes(run);
  const auto seed9 = [&](const std::vector<std::string>& tail) {
    std::vector<std::string> a = {"--quiet", "simulate", "-p", (run / "preset.json").string(), "-o", run.string(),
                                  "--force", "--set", "seed=9"};
    a.insert(a.end(), tail.begin(), tail.end());
    return a;
  };
  const pid_t pid = start_binary(seed9({"--set", "run.duration=500", "--set", "sampling.t_end=500"}));
  const fs::path settled = run / "checkpoints-unfinished" / "settled.ckpt";
  for (int i = 0; i < 1200 && !fs::exists(settled); ++i) ::usleep(50000);
  ASSERT_TRUE(fs::exists(settled)) << "the simulation did not settle within 60 s";
  ::kill(pid, SIGKILL);
  (void)sfs::test::finish_binary(pid);
  for (const auto& [f, h] : before)  // (the stamps too: they still describe the finished run)
    if (f != "run.log") {
      EXPECT_EQ(sfs::sha256_file(run / f), h) << f;
    }
  // The finished run is still up to date with its own settings: the killed one undid nothing.
  auto same = run_binary({"--quiet", "simulate", "-p", (run / "preset.json").string(), "-o", run.string()});
  EXPECT_EQ(same.exit_code, 0) << same.output;
  EXPECT_EQ(sfs::sha256_file(run / "fields.h5"), before.at("fields.h5"));
  EXPECT_NE(sfs::read_text(run / "run.log").rfind("simulate: up to date"), std::string::npos);
  // The finished run's packing still exports, with its own settings.
  const fs::path deck = dir_->path() / "killed-simulation-deck";
  auto r = run_binary({"--quiet", "lammps", "export", "-p", (run / "preset.json").string(), "--from", run.string(), "-o", deck.string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // The killed run resumes from its own settled packing (its drive is shorter now), and its
  // checkpoints become the folder's with its fields.h5.
  r = run_binary(seed9({"--set", "run.duration=3", "--set", "sampling.t_end=3", "--resume"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(sfs::read_text(run / "run.log").find("resumed from the settled packing"), std::string::npos);
  EXPECT_FALSE(fs::exists(run / "checkpoints-unfinished"));
  EXPECT_NE(sfs::sha256_file(run / "checkpoints" / "settled.ckpt"), before.at("checkpoints/settled.ckpt"));
  EXPECT_EQ(json::parse(sfs::read_text(run / "preset.json")).at("seed"), 9);
  // A resume of a finished run goes on from copies of its checkpoints, which stay as they are
  // until the new run is committed over them.
  const auto finished = file_hashes(run / "checkpoints");
  r = run_binary(seed9({"--set", "run.duration=3", "--set", "sampling.t_end=3", "--resume", "--set", "analysis.I_cut=6e-5"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(file_hashes(run / "checkpoints").size(), finished.size());
  EXPECT_FALSE(fs::exists(run / "checkpoints-unfinished"));
}

TEST_F(Reliability, ADeckStartsOnlyFromAPackingOfItsSettings) {
  const fs::path run = copy("packing");
  // The cases: the deck said seed 3 over seed 7's packing; material.kn changed the same way.
  for (const std::string set : {"seed=3", "material.kn=30000", "preparation.settle_ke=5e-5", "geometry.wall_jitter=0.2",
                                "integration.dt=2e-4"}) {
    const fs::path out = dir_->path() / ("deck-" + set.substr(0, set.find('=')));
    const auto r = run_binary({"--quiet", "lammps", "export", "-p", (run / "preset.json").string(), "--set", set, "-o", out.string(),
                               "--from", run.string()});
    EXPECT_EQ(r.exit_code, 2) << set << ": " << r.output;
    EXPECT_NE(r.output.find("it is of another run (" + set.substr(0, set.find('=')) + " differ"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out / "deck.in")) << set;
    EXPECT_FALSE(fs::exists(out / "preset.json")) << set;
  }
  // What the settled packing does not depend on may change: the drive, the run, the sampling.
  const fs::path driven = dir_->path() / "deck-driven";
  const auto r = run_binary({"--quiet", "lammps", "export", "-p", (run / "preset.json").string(), "--set", "driving.velocity=0.3",
                             "-o", driven.string(), "--from", run.string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(driven / "deck.in"));
}

TEST_F(Reliability, AnIndexReplacesItsPairAsOne) {
  // The sixth review's case: index.json and index.html were written one after the other, and
  // a full disk left a new index.json beside the old index.html.
  const fs::path root = dir_->path() / "index-pair";
  fs::create_directories(root);
  fs::rename(copy("indexed-1"), root / "a");
  ASSERT_EQ(run_binary({"--quiet", "index", root.string()}).exit_code, 0);
  const std::string json_before = sfs::sha256_file(root / "index.json"), html_before = sfs::sha256_file(root / "index.html");
  // A link at either name is refused, --force or not (the tenth review: --force replaced it).
  {
    const fs::path linked = dir_->path() / "index-linked";
    fs::create_directories(linked);
    const fs::path target = dir_->path() / "index-link-target.html";
    sfs::write_text_atomic(target, "someone's page");
    fs::create_symlink(target, linked / "index.html");
    for (const bool force : {false, true}) {
      std::vector<std::string> args = {"--quiet", "index", linked.string()};
      if (force) args.push_back("--force");
      const auto r = run_binary(args);
      EXPECT_EQ(r.exit_code, 2) << r.output;
      EXPECT_NE(r.output.find("index.html is a symbolic link"), std::string::npos) << r.output;
      EXPECT_TRUE(fs::is_symlink(linked / "index.html"));
    }
    EXPECT_EQ(sfs::read_text(target), "someone's page");
  }
  fs::rename(copy("indexed-2"), root / "b");
  // The new pair's sizes, from an index of a copy: a limit that lets the smaller new file be
  // written in full and not the larger one is the review's case; a tiny one fails the first.
  const fs::path twin = dir_->path() / "index-pair-twin";
  fs::copy(root, twin, fs::copy_options::recursive);
  ASSERT_EQ(run_binary({"--quiet", "index", twin.string(), "--force"}).exit_code, 0);
  const auto json_size = static_cast<long>(fs::file_size(twin / "index.json"));
  const auto html_size = static_cast<long>(fs::file_size(twin / "index.html"));
  ASSERT_NE(json_size, html_size);
  for (const long limit : {64L, std::min(json_size, html_size) + 16}) {
    const auto r = run_binary({"--quiet", "index", root.string()}, limit);
    EXPECT_NE(r.exit_code, 0) << limit << ": " << r.output;
    EXPECT_EQ(sfs::sha256_file(root / "index.json"), json_before) << limit;
    EXPECT_EQ(sfs::sha256_file(root / "index.html"), html_before) << limit;
    EXPECT_TRUE(staging_folders(root).empty());
    for (const auto& e : fs::directory_iterator(root)) EXPECT_FALSE(sfs::is_temporary_name(e.path())) << e.path();
  }
  ASSERT_EQ(run_binary({"--quiet", "index", root.string()}).exit_code, 0);
  EXPECT_EQ(json::parse(sfs::read_text(root / "index.json")).at("rows").size(), 2u);

  // The seventh review's 1.17 and 1.18: an index killed between its two renames (its record
  // written, index.json moved in, index.html not), and one killed before (its staging folder
  // left): the next command finishes the pair, or removes what was left.
  const fs::path staged = root / ".index.tmp.99996";
  fs::create_directories(staged);
  sfs::write_text_atomic(staged / sfs::staging_marker, "sfsreport staging folder of index\n");
  // (the killed index's pair: its index.json already in place, its page still staged)
  sfs::write_text_atomic(staged / "index.html", sfs::read_text(root / "index.html") + "<!-- the killed index's page -->");
  sfs::write_text_atomic(root / ".sfsreport-commit.json",
                         json{{"stage", "index"}, {"staging", staged.filename().string()}, {"names", {"index.html", "index.json"}}}.dump());
  const fs::path left = root / ".index.tmp.99995";
  fs::create_directories(left);
  sfs::write_text_atomic(left / sfs::staging_marker, "sfsreport staging folder of index\n");
  sfs::write_text_atomic(left / "index.json", "{}");
  ASSERT_EQ(run_binary({"--quiet", "index", root.string()}).exit_code, 0);
  EXPECT_FALSE(fs::exists(root / ".sfsreport-commit.json"));
  EXPECT_TRUE(staging_folders(root).empty());
  EXPECT_EQ(json::parse(sfs::read_text(root / "index.json")).at("rows").size(), 2u);
  EXPECT_NE(sfs::read_text(root / "index.html").find("a</a>"), std::string::npos);
}

TEST_F(Reliability, APresetJsonEditedByHandIsNotTakenForTheFields) {
  // The thirteenth review's F1: preset.json hand-edited from seed 7 to 123 was never checked by
  // build, render or report, and report.json recorded seed 123 over seed 7's fields. Every
  // stage that keeps fields.h5 now refuses a preset.json whose simulation keys are not those
  // the fields were made with: exit 2, preset.json and the keys named, nothing written.
  const fs::path run = copy("edited-preset");
  const std::string exported = sfs::read_text(run / "preset.json");
  for (const auto& [edit, key] : std::vector<std::pair<std::pair<std::string, std::string>, std::string>>{
           {{"\"seed\": 7", "\"seed\": 123"}, "seed"}, {{"\"friction\": 0.5", "\"friction\": 0.4"}, "material.friction"}}) {
    std::string edited = exported;
    ASSERT_NE(edited.find(edit.first), std::string::npos) << edit.first;
    edited.replace(edited.find(edit.first), edit.first.size(), edit.second);
    sfs::write_text_atomic(run / "preset.json", edited);
    // (run.log records each refusal: the outputs are what must stay.)
    const auto outputs = [&] {
      std::map<std::string, std::string> h;
      for (const char* f : {"preset.json", "fields.h5", "analysis.h5", "analysis.json", "report.json", "index.html", "figures/manifest.json"})
        h[f] = sfs::sha256_file(run / f);
      return h;
    };
    const auto before = outputs();
    for (const std::vector<std::string>& command :
         {std::vector<std::string>{"--quiet", "report", run.string(), "--force"}, {"--quiet", "render", run.string(), "--force"},
          {"--quiet", "analyze", run.string(), "--force"}, {"--quiet", "report", run.string()},
          sfs::test::with_small_ci("build", {"-o", run.string()})}) {
      const auto r = run_binary(command);
      EXPECT_EQ(r.exit_code, 2) << command[1] << ": " << r.output;
      EXPECT_NE(r.output.find("preset.json is not the preset"), std::string::npos) << r.output;
      EXPECT_NE(r.output.find("(" + key + " differs)"), std::string::npos) << r.output;
      EXPECT_EQ(outputs(), before) << command[1];
    }
  }
  // A key no preset has, added to it: refused naming the file as well as the key (the
  // fourteenth review's case 9 named the key only).
  json unknown = json::parse(exported);
  unknown["zzz"] = 1;
  sfs::write_text_atomic(run / "preset.json", unknown.dump());
  const auto k = run_binary({"--quiet", "report", run.string()});
  EXPECT_EQ(k.exit_code, 2) << k.output;
  EXPECT_NE(k.output.find((run / "preset.json").string() + ": preset has unknown key 'zzz'"), std::string::npos) << k.output;
  // Restored, the folder is taken again.
  sfs::write_text_atomic(run / "preset.json", exported);
  EXPECT_EQ(run_binary({"--quiet", "report", run.string(), "--force"}).exit_code, 0);
  // And a simulation records only its own keys (design §13): `simulate --force --set
  // analysis.I_cut=...` leaves the analysis part of preset.json as the analysis that is there.
  const auto s = run_binary(sfs::test::with_small_ci("simulate", {"-o", run.string(), "--force", "--set", "analysis.I_cut=8e-5"}));
  ASSERT_EQ(s.exit_code, 0) << s.output;
  EXPECT_EQ(json::parse(sfs::read_text(run / "preset.json")).at("analysis"), json::parse(exported).at("analysis"));
}

TEST_F(Reliability, AnImportFinishesAKilledExportBeforeItReadsThePreset) {
  // The thirteenth review's F4: an export (with a new sampling.every) killed after its deck.in
  // moved in and before its preset.json did; `lammps import` finished the commit under its lock
  // but had read preset.json before, and refused the deck as not the preset's (exit 2). Now the
  // commit is finished first: the deck is the new preset's, and what import misses is its dumps.
  const fs::path deck = dir_->path() / "half-export", fresh = dir_->path() / "half-export-new";
  for (const auto& [dir, every] : {std::pair{deck, "200"}, std::pair{fresh, "400"}}) {
    std::vector<std::string> args = {"--quiet", "lammps", "export"};
    for (const auto& a : sfs::test::small_ci_preset()) args.push_back(a);
    args.insert(args.end(), {"-o", dir.string(), "--set", std::string("sampling.every=") + every});
    const auto r = run_binary(args);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const fs::path staging = deck / ".export.tmp.4343";
  fs::create_directories(staging);
  sfs::write_text_atomic(staging / sfs::staging_marker, "sfsreport staging folder of export\n");
  fs::copy_file(fresh / "preset.json", staging / "preset.json");
  fs::copy_file(fresh / "packing.data", staging / "packing.data");
  fs::remove(deck / "deck.in");
  fs::copy_file(fresh / "deck.in", deck / "deck.in");  // moved in already
  sfs::write_text_atomic(deck / ".sfsreport-commit.json",
                         json{{"stage", "export"}, {"staging", ".export.tmp.4343"}, {"names", {"deck.in", "packing.data", "preset.json"}}}.dump());
  const auto r = run_binary({"--quiet", "lammps", "import", deck.string()});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output.find("not those sfsreport exports"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no " + (deck / "dumps").string()), std::string::npos) << r.output;
  EXPECT_EQ(sfs::read_text(deck / "preset.json"), sfs::read_text(fresh / "preset.json"));
  EXPECT_FALSE(fs::exists(deck / ".sfsreport-commit.json"));
}
