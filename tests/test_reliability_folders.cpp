// Reliability of folders (README, "Reliability"): what a folder is (its kind) and which
// command may write into it, locks on nested folders and their forgery, member processes that
// end with their parent, and links inside a folder.
#include <gtest/gtest.h>
#include <sys/file.h>

#include <csignal>
#include <fcntl.h>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <grp.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/folder_links.hpp"
#include "core/folder_kind.hpp"
#include "core/output_set.hpp"
#include "core/provenance.hpp"
#include "core/run_lock.hpp"
#include "core/sha256.hpp"
#include "reliability_fixture.hpp"
#include "test_util.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using sfs::FolderKind;
using sfs::test::Reliability;
using sfs::test::run_binary;

/// A sweep folder as an earlier revision left it (no recorded kind): the base preset, the
/// sweep's log, its report and page, and two member run folders.
class FolderKinds : public Reliability {
protected:
  static fs::path legacy_parent(const std::string& name, const std::string& command, const std::string& member,
                                const std::string& report) {
    const fs::path dir = dir_->path() / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (int k = 1; k <= 2; ++k) {
      const fs::path m = dir / (member + std::to_string(k));
      fs::rename(copy(name + "-m" + std::to_string(k)), m);
      fs::remove(m / sfs::folder_kind_file);
    }
    fs::copy_file(dir / (member + "1") / "preset.json", dir / "preset.json");
    sfs::write_text_atomic(dir / "run.log", "2026-01-01T00:00:00Z INFO  sfsreport " + sfs::version_string() + ": " + command +
                                                " in " + dir.string() + "\n");
    sfs::write_text_atomic(dir / report, "{}\n");
    sfs::write_text_atomic(dir / "index.html", "the " + command + " page");
    return dir;
  }
};

}  // namespace

TEST_F(FolderKinds, AFolderRecordsItsKindAndCommandsRefuseAnother) {
  // A build records its folder's kind; so does any later command in a folder of an earlier
  // revision (here: the record removed), which is still told a run folder by what it holds.
  const fs::path run = copy("run");
  EXPECT_EQ(sfs::read_folder_kind(run), FolderKind::run);
  EXPECT_TRUE(fs::exists(run / sfs::folder_kind_file));
  fs::remove(run / sfs::folder_kind_file);
  EXPECT_EQ(sfs::read_folder_kind(run), FolderKind::run);
  ASSERT_EQ(run_binary({"--quiet", "report", run.string()}).exit_code, 0);
  EXPECT_EQ(json::parse(sfs::read_text(run / sfs::folder_kind_file)).at("kind"), "run");

  // The issue's case: `build -o SWEEP` turned a sweep into a single run. Refused, --force or
  // not, for a sweep of an earlier revision (kind derived) and a recorded one alike.
  const fs::path sweep = legacy_parent("sweep", "sweep", "member-", "sweep.json");
  EXPECT_EQ(sfs::read_folder_kind(sweep), FolderKind::sweep);
  // `build -o SWEEP`, --force or not, is refused as a sweep.
  const auto build_refused_as_a_sweep = [&] {
    for (const bool force : {false, true}) {
      auto args = sfs::test::with_small_ci("build", {"-o", sweep.string()});
      if (force) args.push_back("--force");
      const auto r = run_binary(args);
      EXPECT_EQ(r.exit_code, 2) << r.output;
      EXPECT_NE(r.output.find("is a sweep folder"), std::string::npos) << r.output;
    }
  };
  for (const bool recorded : {false, true}) {
    if (recorded) sfs::record_folder_kind(sweep, FolderKind::sweep);
    build_refused_as_a_sweep();
    // Nor may a stage, an ensemble or a comparison write there.
    EXPECT_EQ(run_binary({"--quiet", "analyze", sweep.string()}).exit_code, 2);
    EXPECT_EQ(run_binary(sfs::test::with_small_ci("build", {"-o", sweep.string(), "--realisations", "2"})).exit_code, 2);
    EXPECT_EQ(run_binary({"--quiet", "lammps", "import", sweep.string()}).exit_code, 2);
  }
  // The tenth review's K4.7: the sweep's record edited to say "run" (or a run's copied in) is
  // not taken against what the folder holds: it is still a sweep, --force or not; and so for
  // each summary file under a record of another kind, and a fields.h5 under a parent's record.
  {
    const std::string record = sfs::read_text(sweep / sfs::folder_kind_file);
    std::string as_run = record;
    as_run.replace(as_run.find("\"sweep\""), 7, "\"run\"");
    sfs::write_text_atomic(sweep / sfs::folder_kind_file, as_run);
    EXPECT_EQ(sfs::read_folder_kind(sweep), FolderKind::sweep);
    build_refused_as_a_sweep();
    // (the eleventh review's K6: and with its sweep.json gone, by its members' presets)
    fs::rename(sweep / "sweep.json", sweep / "sweep.json.away");
    sfs::write_text_atomic(sweep / ".member-presets" / "member-1.json", "{}");
    EXPECT_EQ(sfs::read_folder_kind(sweep), FolderKind::sweep);
    build_refused_as_a_sweep();
    fs::remove_all(sweep / ".member-presets");
    fs::rename(sweep / "sweep.json.away", sweep / "sweep.json");
    sfs::write_text_atomic(sweep / sfs::folder_kind_file, record);
    const fs::path looks_like_a_run = copy("record-contradicted");
    sfs::write_text_atomic(looks_like_a_run / "compare.json", "{}");
    EXPECT_NE(sfs::read_folder_kind(looks_like_a_run), FolderKind::run);
    fs::remove(looks_like_a_run / "compare.json");
    std::string as_sweep = sfs::read_text(looks_like_a_run / sfs::folder_kind_file);
    as_sweep.replace(as_sweep.find("\"run\""), 5, "\"sweep\"");
    sfs::write_text_atomic(looks_like_a_run / sfs::folder_kind_file, as_sweep);
    EXPECT_EQ(sfs::read_folder_kind(looks_like_a_run), FolderKind::run);  // its fields.h5 says so
  }
  EXPECT_EQ(sfs::read_text(sweep / "index.html"), "the sweep page");
  EXPECT_FALSE(fs::exists(sweep / "fields.h5"));
  EXPECT_FALSE(fs::exists(sweep / ".stamps"));

  // An ensemble of an earlier revision: no build, sweep or comparison writes into it.
  const fs::path ensemble = legacy_parent("ensemble", "build --realisations 2", "realisation-", "ensemble.json");
  EXPECT_EQ(sfs::read_folder_kind(ensemble), FolderKind::ensemble);
  EXPECT_EQ(run_binary(sfs::test::with_small_ci("build", {"-o", ensemble.string()})).exit_code, 2);
  EXPECT_EQ(run_binary(sfs::test::with_small_ci("sweep", {"-o", ensemble.string(), "--vary", "seed=1,2"})).exit_code, 2);
  const fs::path other = copy("other");
  EXPECT_EQ(run_binary({"--quiet", "report", "--compare", run.string(), other.string(), "-o", ensemble.string()}).exit_code, 2);
  EXPECT_EQ(sfs::read_text(ensemble / "index.html"), "the build --realisations 2 page");

  // A sweep into a run folder would put members beside its fields: refused before any member.
  const std::string run_preset = sfs::sha256_file(run / "preset.json");
  EXPECT_EQ(run_binary(sfs::test::with_small_ci("sweep", {"-o", run.string(), "--vary", "seed=1,2"})).exit_code, 2);
  EXPECT_FALSE(fs::exists(run / "member-1"));
  EXPECT_EQ(sfs::sha256_file(run / "preset.json"), run_preset);
  // Nor may any folder be made inside a folder's own subfolders, which its stages replace
  // as a whole (--force or not).
  for (const fs::path& inside : {run / "figures" / "x", run / "checkpoints", sweep / "figures" / "y"}) {
    const auto r = run_binary(sfs::test::with_small_ci("build", {"-o", inside.string(), "--force"}));
    EXPECT_EQ(r.exit_code, 2) << inside << ": " << r.output;
    EXPECT_NE(r.output.find("lies inside"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(run / "figures" / "x"));
  // A kind record that is unreadable, names its kind twice or is of another schema makes the
  // folder no kind of this tool's, and the refusal names the record (the fifth review's cases).
  for (const char* record : {"{\"format\":\"sfsreport-folder\",\"schema_version\":1,\"kind\":\"run\",\"kind\":\"sweep\"}",
                             "{\"format\":\"sfsreport-folder\",\"schema_version\":99,\"kind\":\"run\"}", "{not json"}) {
    const fs::path odd = copy("odd-record");
    sfs::write_text_atomic(odd / sfs::folder_kind_file, record);
    const auto r = run_binary({"--quiet", "analyze", odd.string()});
    EXPECT_EQ(r.exit_code, 2) << record << ": " << r.output;
    EXPECT_NE(r.output.find("its kind record '" + (odd / sfs::folder_kind_file).string() + "' is unreadable"), std::string::npos)
        << r.output;
  }
  // Nor does `index` write its page there (the fifth review's cases).
  for (const fs::path& inside : {run / "figures", run / "checkpoints", run / ".stamps", run / "figures" / ".." / "checkpoints"}) {
    const auto r = run_binary({"--quiet", "index", inside.string()});
    EXPECT_EQ(r.exit_code, 2) << inside << ": " << r.output;
    EXPECT_NE(r.output.find("lies inside"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(inside / "index.json")) << inside;
  }

  // A folder of another program is no kind of sfsreport's (`sfsreport index` lists none).
  const fs::path mine = dir_->path() / "mine";
  fs::create_directories(mine);
  sfs::write_text_atomic(mine / "notes.txt", "mine");
  EXPECT_EQ(sfs::read_folder_kind(mine), FolderKind::foreign);
  EXPECT_EQ(sfs::to_string(FolderKind::foreign), "not an sfsreport folder");
  EXPECT_EQ(sfs::read_folder_kind(dir_->path() / "nowhere"), FolderKind::absent);
}

TEST_F(FolderKinds, AComparisonIsWrittenApartFromTheRunsItCompares) {
  const fs::path a = copy("a"), b = copy("b");
  const std::string page = sfs::read_text(a / "index.html");
  // The issue's case, `-o A`, and its siblings: inside A, or a folder holding A.
  for (const fs::path& out : {a, a / "cmp", a / "figures", dir_->path(), fs::path(a.string() + "/")}) {
    const auto r = run_binary({"--quiet", "report", "--compare", a.string(), b.string(), "-o", out.string()});
    EXPECT_EQ(r.exit_code, 2) << out << ": " << r.output;
    EXPECT_NE(r.output.find("apart from the inputs"), std::string::npos) << r.output;
  }
  EXPECT_EQ(sfs::read_text(a / "index.html"), page);
  EXPECT_FALSE(fs::exists(a / "compare.json"));
  EXPECT_FALSE(fs::exists(a / "cmp"));
  // A run compared with itself, by its name, another spelling or a link (the tenth review).
  fs::create_directory_symlink(a, dir_->path() / "a-link");
  for (const fs::path& same : {a, fs::path(a.string() + "/."), dir_->path() / "a-link"}) {
    const fs::path out = dir_->path() / "cmp-self";
    const auto r = run_binary({"--quiet", "report", "--compare", a.string(), same.string(), "-o", out.string()});
    EXPECT_EQ(r.exit_code, 2) << same << ": " << r.output;
    EXPECT_NE(r.output.find("are the same run folder"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
  }
  fs::remove(dir_->path() / "a-link");
  // A key given to a comparison is refused, not ignored (the fifth review's case).
  for (const char* set : {"seed=3", "bogus.key=5", "render.width=-5"}) {
    const auto r = run_binary({"--quiet", "report", "--compare", a.string(), b.string(), "-o", (dir_->path() / "cmp-set").string(),
                               "--set", set});
    EXPECT_EQ(r.exit_code, 2) << set << ": " << r.output;
    EXPECT_NE(r.output.find("--set " + std::string(set) + ": a comparison takes no preset key"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_->path() / "cmp-set"));
  }
  // A comparison folder is one: made again in place, and no run writes into it.
  const fs::path cmp = dir_->path() / "cmp";
  ASSERT_EQ(run_binary({"--quiet", "report", "--compare", a.string(), b.string(), "-o", cmp.string()}).exit_code, 0);
  EXPECT_EQ(sfs::read_folder_kind(cmp), FolderKind::comparison);
  EXPECT_EQ(run_binary({"--quiet", "report", "--compare", b.string(), a.string(), "-o", cmp.string()}).exit_code, 0);
  EXPECT_EQ(run_binary(sfs::test::with_small_ci("build", {"-o", cmp.string()})).exit_code, 2);
  EXPECT_EQ(run_binary({"--quiet", "report", cmp.string()}).exit_code, 2);
  // Only run folders are compared (here a comparison with a run's report.json put in).
  fs::copy_file(a / "report.json", cmp / "report.json");
  const auto r = run_binary({"--quiet", "report", "--compare", cmp.string(), a.string(), "-o", (dir_->path() / "c2").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("is a comparison folder"), std::string::npos) << r.output;
}

TEST_F(FolderKinds, ACommandOnAParentTouchesNoMemberWithoutItsLock) {
  // The issue's case: a sweep started on a folder deleted the live temporaries of a member
  // that another process was building, and rewrote the member's preset.json under it.
  const fs::path sweep = legacy_parent("nested", "sweep", "member-", "sweep.json");
  const fs::path member = sweep / "member-1";
  const sfs::RunLock building(member);  // another process's build of member-1
  const std::vector<fs::path> live = {member / ".fields.h5.tmp.4242", member / "figures" / ".map_theta.png.tmp.4242",
                                      sweep / "member-2" / ".analysis.h5.tmp.4243"};
  for (const auto& t : live) sfs::write_text_atomic(t, "a live writer's");
  const fs::path stale = sweep / ".sweep.json.tmp.99999";  // the parent's own, of a killed sweep
  sfs::write_text_atomic(stale, "half a report");
  const std::string preset = sfs::sha256_file(member / "preset.json");
  const std::string parent_preset = sfs::sha256_file(sweep / "preset.json");
  const auto r = run_binary(sfs::test::with_small_ci("sweep", {"-o", sweep.string(), "--vary", "seed=7,8"}));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("in use by another sfsreport process"), std::string::npos) << r.output;
  for (const auto& t : live) EXPECT_TRUE(fs::exists(t)) << t;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_EQ(sfs::sha256_file(member / "preset.json"), preset);
  // The refused sweep wrote nothing of its own either (the review's case): not the parent's
  // preset.json, not its members' presets.
  EXPECT_EQ(sfs::sha256_file(sweep / "preset.json"), parent_preset);
  EXPECT_FALSE(fs::exists(sweep / ".member-presets"));
  EXPECT_EQ(sfs::read_text(sweep / "index.html"), "the sweep page");

  // The same for an ensemble's realisation.
  const fs::path ensemble = legacy_parent("nested-ensemble", "build --realisations 2", "realisation-", "ensemble.json");
  const sfs::RunLock building_2(ensemble / "realisation-2");
  sfs::write_text_atomic(ensemble / "realisation-2" / ".report.json.tmp.4244", "a live writer's");
  const std::string ensemble_preset = sfs::sha256_file(ensemble / "preset.json");
  const auto e = run_binary(sfs::test::with_small_ci("build", {"-o", ensemble.string(), "--realisations", "2"}));
  EXPECT_EQ(e.exit_code, 1) << e.output;
  EXPECT_TRUE(fs::exists(ensemble / "realisation-2" / ".report.json.tmp.4244"));
  EXPECT_EQ(sfs::sha256_file(ensemble / "preset.json"), ensemble_preset);

  // A nested run folder is no temporary, whatever its name, and a user's own sub-folder is not
  // the tool's: a command on the parent leaves both alone, and still clears its own sub-folders
  // (the review's cases). Nor does the tool make such a folder: an output folder of the
  // temporaries' form is refused.
  const fs::path host = copy("host");
  const fs::path nested = host / ".a.tmp.1";
  fs::rename(copy("nested-run"), nested);
  const sfs::RunLock nested_writer(nested);
  sfs::write_text_atomic(host / "notes" / ".draft.tmp.42", "the user's");
  const fs::path killed_render = host / "figures" / ".map_theta.png.tmp.99999";
  sfs::write_text_atomic(killed_render, "a killed render's");
  sfs::write_text_atomic(host / ".notes.tmp.42" / "mine.txt", "a user's folder of that name");  // (the second review's)
  // (the third review's: a marker's name that is no file of the tool's marks nothing)
  fs::create_directories(host / ".y.tmp.9" / sfs::staging_marker);
  sfs::write_text_atomic(host / ".y.tmp.9" / "mine.txt", "a user's folder with a folder of the marker's name");
  const auto h = run_binary({"--quiet", "report", host.string(), "--force"});
  EXPECT_EQ(h.exit_code, 0) << h.output;
  EXPECT_TRUE(fs::exists(host / ".notes.tmp.42" / "mine.txt"));
  EXPECT_TRUE(fs::exists(host / ".y.tmp.9" / "mine.txt"));
  EXPECT_TRUE(fs::exists(nested / "fields.h5"));
  EXPECT_TRUE(fs::exists(host / "notes" / ".draft.tmp.42"));
  EXPECT_FALSE(fs::exists(killed_render));
  fs::create_directories(dir_->path() / "target" / ".z.tmp.5");
  fs::create_directory_symlink(dir_->path() / "target" / ".z.tmp.5", dir_->path() / "to-temporary");  // named through a link
  for (const fs::path& out : {dir_->path() / ".b.tmp.7", dir_->path() / ".c.tmp.8" / "run", dir_->path() / "to-temporary"}) {
    const auto t = run_binary(sfs::test::with_small_ci("simulate", {"-o", out.string()}));
    EXPECT_EQ(t.exit_code, 2) << out << ": " << t.output;
    EXPECT_NE(t.output.find("has the form of sfsreport's temporaries"), std::string::npos) << t.output;
    EXPECT_TRUE(fs::is_empty(dir_->path() / "target" / ".z.tmp.5"));
    if (out.filename() != "to-temporary") {
      EXPECT_FALSE(fs::exists(out));
    }
  }

  // A run folder copied into a run's figures/ or checkpoints/, which render and simulate
  // replace as a whole, under another command's lock (the fourth review's case): refused
  // before any work, named, and kept. (A link there is refused as every link is, below.)
  // The sixth review's: checkpoints-unfinished/, which a fresh simulation removes, the same way.
  for (const char* sub : {"figures", "checkpoints", "checkpoints-unfinished"}) {
    const fs::path holder = copy(std::string("holder-") + sub);
    fs::create_directories(holder / sub);
    const fs::path inner = holder / sub / "copied-run";
    fs::rename(copy(std::string("copied-into-") + sub), inner);
    const sfs::RunLock reading(inner, sfs::RunLock::Mode::shared);
    const auto before = sfs::sha256_file(holder / "fields.h5");
    std::vector<std::vector<std::string>> commands = {sfs::test::with_small_ci("build", {"-o", holder.string(), "--force"})};
    if (std::string(sub) == "figures") commands.push_back({"--quiet", "render", holder.string(), "--force"});
    if (std::string(sub) != "figures")
      commands.push_back(sfs::test::with_small_ci("simulate", {"-o", holder.string(), "--force", "--set", "seed=9"}));
    for (const auto& args : commands) {
      const auto refused = run_binary(args);
      EXPECT_EQ(refused.exit_code, 2) << sub << ": " << refused.output;
      EXPECT_NE(refused.output.find("inside " + std::string(sub) + "/, which sfsreport replaces as a whole"), std::string::npos)
          << refused.output;
    }
    EXPECT_TRUE(fs::exists(inner / "fields.h5")) << sub;
    EXPECT_EQ(sfs::sha256_file(holder / "fields.h5"), before) << sub;
  }

  // Reading another run folder takes its lock too: no comparison of, or deck from, a run
  // that a writer is replacing (and no output folder is begun).
  const fs::path other = copy("other");
  const sfs::RunLock writing(other);
  const auto c = run_binary({"--quiet", "report", "--compare", (sweep / "member-2").string(), other.string(), "-o",
                             (dir_->path() / "cmp-busy").string()});
  EXPECT_EQ(c.exit_code, 1) << c.output;
  EXPECT_NE(c.output.find("in use by another sfsreport process"), std::string::npos) << c.output;
  EXPECT_FALSE(fs::exists(dir_->path() / "cmp-busy"));
  const auto x = run_binary({"--quiet", "lammps", "export", "-p", (other / "preset.json").string(), "-o", (dir_->path() / "deck").string(),
                             "--from", other.string()});
  EXPECT_EQ(x.exit_code, 1) << x.output;
  EXPECT_FALSE(fs::exists(dir_->path() / "deck"));
}

TEST_F(FolderKinds, ARefusedCommandLeavesNoFolderItMade) {
  // The fourth review's cases: a sweep with an invalid --vary, or an export whose packing is
  // of another seed, refused in a new folder, left it recorded (a sweep, a run), which later
  // commands then refused to use as another kind.
  const fs::path run = copy("packing");
  const fs::path sweep = dir_->path() / "new-sweep", deck = dir_->path() / "new-deck", built = dir_->path() / "new-run";
  auto r = run_binary(sfs::test::with_small_ci("sweep", {"-o", sweep.string(), "--vary", "bogus.key=1,2"}));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("unknown key 'bogus'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(sweep));
  r = run_binary({"--quiet", "lammps", "export", "-p", (run / "preset.json").string(), "--from", run.string(), "-o", deck.string(),
                  "--set", "seed=99"});
  EXPECT_EQ(r.exit_code, 2) << r.output;  // the preset given contradicts the packing: bad input
  EXPECT_FALSE(fs::exists(deck));
  // A comparison refused over a report of the wrong shape leaves no comparison folder either.
  const fs::path broken = copy("broken-shape"), cmp = dir_->path() / "new-cmp";
  json rep = json::parse(sfs::read_text(broken / "report.json"));
  rep["checks"] = 5;
  sfs::write_text_atomic(broken / "report.json", rep.dump());
  r = run_binary({"--quiet", "report", "--compare", run.string(), broken.string(), "-o", cmp.string()});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_FALSE(fs::exists(cmp));
  // The folder is then free for any kind.
  r = run_binary(sfs::test::with_small_ci("build", {"-o", deck.string()}));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // A run folder that is not there is a usage error (exit 2, the fifth review's), and is not made.
  for (const char* command : {"analyze", "render", "report"}) {
    const auto missing = run_binary({"--quiet", command, (dir_->path() / "no-such-run").string()});
    EXPECT_EQ(missing.exit_code, 2) << command << ": " << missing.output;
    EXPECT_NE(missing.output.find("is not a folder: give a run folder"), std::string::npos) << missing.output;
  }
  EXPECT_FALSE(fs::exists(dir_->path() / "no-such-run"));
  // The seventh review's 9.27: a --from folder that is not there too (it was exit 1).
  std::vector<std::string> export_argv = {"--quiet", "lammps", "export"};
  for (const auto& a : sfs::test::small_ci_preset()) export_argv.push_back(a);
  export_argv.insert(export_argv.end(), {"--from", (dir_->path() / "no-such-run").string(), "-o", (dir_->path() / "deck-from-nothing").string()});
  const auto from_missing = run_binary(export_argv);
  EXPECT_EQ(from_missing.exit_code, 2) << from_missing.output;
  EXPECT_NE(from_missing.output.find("lammps export --from: '"), std::string::npos) << from_missing.output;
  EXPECT_FALSE(fs::exists(dir_->path() / "deck-from-nothing" / "deck.in"));
  // A folder that was there before stays, the user's files in it too.
  fs::create_directories(built);
  sfs::write_text_atomic(built / "notes.txt", "mine");
  r = run_binary(sfs::test::with_small_ci("sweep", {"-o", built.string(), "--force", "--vary", "bogus.key=1,2"}));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(sfs::read_text(built / "notes.txt"), "mine");
}

TEST_F(Reliability, TheLockIsNotForgedFromTheEnvironment) {
  const fs::path run = copy("forged");
  const sfs::RunLock held(run);
  const auto refused = [&](const std::string& env, const std::string& why) {
    const auto r = run_binary({"--quiet", "report", run.string()}, -1, {env});
    EXPECT_EQ(r.exit_code, 1) << why << ": " << r.output;
    EXPECT_NE(r.output.find("in use by another sfsreport process"), std::string::npos) << why << ": " << r.output;
  };
  // The issue's case: SFS_LOCK_HELD, which any process could set, let a second writer in.
  std::error_code ec;
  refused("SFS_LOCK_HELD=" + fs::weakly_canonical(run, ec).string(), "SFS_LOCK_HELD");
  // A descriptor of the folder's .lock that does not hold the lock (no O_CLOEXEC: inherited).
  const int unlocked = ::open((run / ".lock").c_str(), O_RDWR);
  ASSERT_GE(unlocked, 0);
  refused("SFS_LOCK_FD=" + std::to_string(unlocked), "an unlocked descriptor of .lock");
  // A descriptor that holds the lock of another folder.
  const fs::path other = copy("forged-other");
  const sfs::RunLock other_held(other);
  const int other_fd = ::dup(other_held.descriptors().front());
  refused("SFS_LOCK_FD=" + std::to_string(other_fd), "another folder's lock");
  for (const char* junk : {"SFS_LOCK_FD=1", "SFS_LOCK_FD=x", "SFS_LOCK_FD=99999"}) refused(junk, junk);
  ::close(unlocked), ::close(other_fd);
  // The fourth review's case: a reader's shared lock of the folder, handed down, is no writer's.
  // Taken for one, flock converted it into an exclusive lock and the command skipped recovery.
  const fs::path read_run = copy("forged-shared");
  {
    const sfs::RunLock reading(read_run, sfs::RunLock::Mode::shared);
    const int shared_fd = ::dup(reading.descriptors().front());
    const auto s = run_binary({"--quiet", "report", read_run.string()}, -1, {"SFS_LOCK_FD=" + std::to_string(shared_fd)});
    ::close(shared_fd);
    EXPECT_EQ(s.exit_code, 1) << s.output;
    EXPECT_NE(s.output.find("in use by another sfsreport process"), std::string::npos) << s.output;
  }
  // The second review's case: a descriptor of a .lock that nobody holds is no lock handed down
  // either. Taken for one, the command skipped the folder's recovery, and its own commit went
  // over a killed command's pending one. It takes the lock itself and finishes that commit.
  // A killed command's pending commit of simulate's staging folder NAME, moving simulation.json
  // (a file no later stage reads: what the command after it does is not this test's).
  const auto plant_pending_commit = [](const fs::path& folder, const std::string& name) {
    fs::create_directories(folder / name);
    sfs::write_text_atomic(folder / name / sfs::staging_marker, "sfsreport staging folder of render\n");
    sfs::write_text_atomic(folder / name / "simulation.json", "of the killed command's set");
    sfs::write_text_atomic(folder / ".sfsreport-commit.json",
                           nlohmann::json{{"stage", "simulate"}, {"staging", name}, {"names", {"simulation.json"}}}.dump());
  };
  const fs::path free_run = copy("forged-free");
  plant_pending_commit(free_run, ".simulate.tmp.99998");
  const int free_fd = ::open((free_run / ".lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(free_fd, 0);
  const auto f = run_binary({"--quiet", "report", free_run.string()}, -1, {"SFS_LOCK_FD=" + std::to_string(free_fd)});
  ::close(free_fd);
  EXPECT_EQ(f.exit_code, 0) << f.output;
  EXPECT_EQ(sfs::read_text(free_run / "simulation.json"), "of the killed command's set");
  EXPECT_FALSE(fs::exists(free_run / ".sfsreport-commit.json"));

  // The sixth review's case: a descriptor that holds the lock exclusively, taken by whoever
  // hands it over (not a parent sfsreport), passes as one handed down; the command then
  // skipped the pending commit and its own went over it. A handed-down lock still finishes a
  // pending commit (a parent's is never pending while its child runs).
  const fs::path self_run = copy("forged-self-locked");
  const fs::path self_staging = self_run / ".simulate.tmp.99997";
  plant_pending_commit(self_run, self_staging.filename().string());
  const int self_fd = ::open((self_run / ".lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(self_fd, 0);
  ASSERT_EQ(::flock(self_fd, LOCK_EX | LOCK_NB), 0);
  const auto g = run_binary({"--quiet", "report", self_run.string()}, -1, {"SFS_LOCK_FD=" + std::to_string(self_fd)});
  ::close(self_fd);
  EXPECT_EQ(g.exit_code, 0) << g.output;
  EXPECT_EQ(sfs::read_text(self_run / "simulation.json"), "of the killed command's set");
  EXPECT_FALSE(fs::exists(self_run / ".sfsreport-commit.json"));
  EXPECT_FALSE(fs::exists(self_staging));
}

// The seventh review's A (high): a sweep, a comparison or an ensemble run again removed
// whatever was inside its own figures/ or .member-presets/ with the old folder, a locked run
// folder included. Every set's folders are checked before anything moves (OutputSet::commit),
// and the parents' commands refuse at once, before building a member.
TEST_F(Reliability, AParentsSetNeverRemovesAFolderInsideItsOwnFolders) {
  const fs::path root = dir_->path() / "parent-sets";
  const fs::path sweep = root / "sweep";
  fs::create_directories(sweep);
  fs::rename(copy("set-member"), sweep / "member-1");
  const auto sweep_args = sfs::test::with_small_ci("sweep", {"-o", sweep.string(), "--vary", "seed=7", "--reuse-fields"});
  auto r = run_binary(sweep_args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path a = copy("set-a"), b = copy("set-b"), cmp = root / "cmp";
  r = run_binary({"--quiet", "report", "--compare", a.string(), b.string(), "-o", cmp.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  struct Case {
    fs::path inner;
    std::vector<std::string> command;
  };
  for (const auto& c : std::vector<Case>{
           {sweep / "figures" / "inner", sweep_args},
           {sweep / ".member-presets" / "inner", sweep_args},
           {cmp / "figures" / "inner", {"--quiet", "report", "--compare", b.string(), a.string(), "-o", cmp.string()}},
           // (inside the comparison's own figures/a/, which it makes itself)
           {cmp / "figures" / "a" / "inner", {"--quiet", "report", "--compare", b.string(), a.string(), "-o", cmp.string()}}}) {
    fs::rename(copy("inner-run"), c.inner);
    sfs::write_text_atomic(c.inner / "notes.txt", "mine");
    {
      const sfs::RunLock held(c.inner);  // locked by another process, or not: kept either way
      r = run_binary(c.command);
      EXPECT_EQ(r.exit_code, 2) << c.inner << ": " << r.output;
      EXPECT_NE(r.output.find("is a folder inside"), std::string::npos) << r.output;
      EXPECT_EQ(sfs::read_text(c.inner / "notes.txt"), "mine") << c.inner;
    }
    r = run_binary(c.command);
    EXPECT_EQ(r.exit_code, 2) << c.inner << ": " << r.output;
    EXPECT_TRUE(fs::exists(c.inner / "report.json")) << c.inner;
    fs::remove_all(c.inner);
  }
  // The eighth review's 3.6: a user's file in a run's figures/ went with the folder when render
  // replaced it; it is refused as a folder there is (the render stamp lists the tool's files).
  const fs::path loose = copy("loose-file");
  sfs::write_text_atomic(loose / "figures" / "notes.txt", "mine");
  r = run_binary({"--quiet", "render", loose.string(), "--force"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("figures/notes.txt' is not a file sfsreport made"), std::string::npos) << r.output;
  EXPECT_EQ(sfs::read_text(loose / "figures" / "notes.txt"), "mine");
  fs::remove(loose / "figures" / "notes.txt");
  EXPECT_EQ(run_binary({"--quiet", "render", loose.string(), "--force"}).exit_code, 0);
  // And so in a sweep's or a comparison's own figures/ (the ninth review's closing case): its
  // stamp lists the figures it made, and a file it did not make there is refused, kept.
  std::vector<std::pair<fs::path, std::vector<std::string>>> parents = {
      {sweep / "figures" / "notes.txt", sweep_args},
      {cmp / "figures" / "notes.txt", {"--quiet", "report", "--compare", b.string(), a.string(), "-o", cmp.string()}},
      {cmp / "figures" / "a" / "notes.txt", {"--quiet", "report", "--compare", b.string(), a.string(), "-o", cmp.string()}}};
  // The tenth review's U4, U21: a user's file in a sweep's .member-presets/ (its members'
  // presets, member-K.json) and in a run's checkpoints/ or its unfinished copy (the engine's
  // three checkpoints) went with the folder.
  const fs::path run_for_checkpoints = copy("user-checkpoint");
  parents.push_back({sweep / ".member-presets" / "mine.json", sweep_args});
  parents.push_back({sweep / ".member-presets" / "member-01.json", sweep_args});
  parents.push_back({run_for_checkpoints / "checkpoints" / "notes.txt",
                     sfs::test::with_small_ci("build", {"-o", run_for_checkpoints.string(), "--force"})});
  parents.push_back({run_for_checkpoints / "checkpoints-unfinished" / "notes.txt",
                     sfs::test::with_small_ci("simulate", {"-o", run_for_checkpoints.string(), "--force"})});
  for (const auto& [file, command] : parents) {
    fs::create_directories(file.parent_path());
    sfs::write_text_atomic(file, "mine");
    r = run_binary(command);
    EXPECT_EQ(r.exit_code, 2) << file << ": " << r.output;
    EXPECT_NE(r.output.find(file.filename().string() + "' is not a file sfsreport made"), std::string::npos) << r.output;
    EXPECT_EQ(sfs::read_text(file), "mine") << file;
    fs::remove(file);
  }
  // Moved out, each runs again.
  EXPECT_EQ(run_binary(sweep_args).exit_code, 0);
  EXPECT_EQ(run_binary({"--quiet", "report", "--compare", b.string(), a.string(), "-o", cmp.string()}).exit_code, 0);
}

// The fifteenth review's 72: a holder that names its lock to two commands must not get two
// writers. flock cannot tell apart processes that share the open files; the writer's token (a
// record lock, which is a process's) can. This process takes the lock the way an outside
// holder does, hands it to itself as to a first child, then to a second command.
TEST_F(Reliability, ALockHandedDownIsTakenOverByOneProcessOnly) {
  const fs::path run = copy("one-taker"), run_b = copy("one-taker-b"), run_c = copy("one-taker-c");
  // (Record locks go with any descriptor of the file this process closes, so every copy and
  // open of the folders is made before the lock is taken.)
  const auto hold_like_an_outsider = [](const fs::path& dir) {
    const int lock_fd = ::open((dir / ".lock").c_str(), O_RDWR | O_CREAT, 0644);  // (no close-on-exec)
    const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    EXPECT_EQ(::flock(lock_fd, LOCK_EX | LOCK_NB), 0);
    EXPECT_EQ(::flock(dir_fd, LOCK_EX | LOCK_NB), 0);
    return "SFS_LOCK_FD=" + std::to_string(lock_fd) + ":" + std::to_string(dir_fd);
  };
  const std::string handed = hold_like_an_outsider(run);
  // The first taker: this process, as a child would be.
  ::setenv("SFS_LOCK_FD", handed.substr(handed.find('=') + 1).c_str(), 1);
  const sfs::RunLock first(run);
  ASSERT_TRUE(first.inherited());
  // The second command given the same descriptors (dup: the same open files, inherited):
  // refused while the first runs. It ran beside the first before, and both exited 0.
  std::vector<int> same;
  for (const int fd : first.descriptors()) same.push_back(::dup(fd));
  ASSERT_EQ(same.size(), 2u);
  const std::string same_env = "SFS_LOCK_FD=" + std::to_string(same[0]) + ":" + std::to_string(same[1]);
  const std::string report_before = sfs::read_text(run / "report.json");
  for (const char* command : {"report", "render"}) {
    const auto r = run_binary({"--quiet", command, run.string(), "--force"}, -1, {same_env});
    EXPECT_EQ(r.exit_code, 1) << command << ": " << r.output;
    EXPECT_NE(r.output.find("in use by another sfsreport process"), std::string::npos) << command << ": " << r.output;
  }
  EXPECT_EQ(sfs::read_text(run / "report.json"), report_before);
  {
    // A taker that lends its token to a child (a member's render under Xvfb): the child
    // writes; once the token is taken back, a second command is refused again.
    sfs::RunLock::Lending lending(&first);
    const auto child = run_binary({"--quiet", "report", run.string(), "--force"}, -1, {same_env});
    EXPECT_EQ(child.exit_code, 0) << child.output;
    EXPECT_NO_THROW(lending.take_back());
  }
  const auto after = run_binary({"--quiet", "report", run.string(), "--force"}, -1, {same_env});
  EXPECT_EQ(after.exit_code, 1) << after.output;
  // A case of my own: when another process has the token by the time it is taken back (a
  // process given the same lock took it over during the lending and kept it), that is said,
  // not ignored. The other process is a fork of this one that takes the lock over as a
  // command does and holds it.
  const std::string handed_b = hold_like_an_outsider(run_b);
  ::setenv("SFS_LOCK_FD", handed_b.substr(handed_b.find('=') + 1).c_str(), 1);
  const sfs::RunLock taker_b(run_b);
  std::vector<int> same_b;
  for (const int fd : taker_b.descriptors()) same_b.push_back(::dup(fd));
  {
    sfs::RunLock::Lending lending(&taker_b);
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::setenv("SFS_LOCK_FD", (std::to_string(same_b[0]) + ":" + std::to_string(same_b[1])).c_str(), 1);
      try {
        const sfs::RunLock held(run_b);
        ::sleep(5);
      } catch (...) {
      }
      ::_exit(0);
    }
    ::usleep(500000);  // (the child takes the lock at once)
    EXPECT_THROW(lending.take_back(), sfs::RuntimeError);
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
  }
  // A command that took a lock over hands its token on to its own child: a member's render on
  // the Xvfb fallback, whose render child takes the lock over from the member's build.
  if (std::system("command -v Xvfb >/dev/null 2>&1") == 0) {
    const std::string handed_c = hold_like_an_outsider(run_c);
    const auto r = run_binary({"--quiet", "render", run_c.string(), "--force"}, -1, {handed_c, "SFS_OSMESA_DISABLE=1"});
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(sfs::read_text(run_c / "run.log").find("(GLX on Xvfb)"), std::string::npos);
  }
  for (const int fd : same) ::close(fd);
  for (const int fd : same_b) ::close(fd);
}

// The sixteenth review's 12: a holder of the folder that names another file as the lock
// handed down gave each child a token of its own file, and two writers. The lock handed down
// must be the folder's .lock: the file there, or the one removed under its holder.
TEST_F(Reliability, ALockHandedDownIsTheFoldersOwnLockFile) {
  const fs::path run = copy("own-lock"), other = copy("own-lock-other");
  const int lock_fd = ::open((run / ".lock").c_str(), O_RDWR | O_CREAT, 0644), dir_fd = ::open(run.c_str(), O_RDONLY | O_DIRECTORY);
  ASSERT_EQ(::flock(lock_fd, LOCK_EX | LOCK_NB), 0);
  ASSERT_EQ(::flock(dir_fd, LOCK_EX | LOCK_NB), 0);
  const auto refused = [&](int named_lock, const std::string& why) {
    const auto r = run_binary({"--quiet", "report", run.string(), "--force"}, -1,
                              {"SFS_LOCK_FD=" + std::to_string(named_lock) + ":" + std::to_string(dir_fd)});
    EXPECT_EQ(r.exit_code, 1) << why << ": " << r.output;
    EXPECT_NE(r.output.find("in use by another sfsreport process"), std::string::npos) << why << ": " << r.output;
  };
  // The review's case: an unrelated file, locked by the holder, and one nobody locked.
  const fs::path unrelated = dir_->path() / "other.lock";
  const int unrelated_fd = ::open(unrelated.c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_EQ(::flock(unrelated_fd, LOCK_EX | LOCK_NB), 0);
  refused(unrelated_fd, "a locked file that is not the folder's .lock");
  const int unlocked_fd = ::open((dir_->path() / "unlocked.lock").c_str(), O_RDWR | O_CREAT, 0644);
  refused(unlocked_fd, "an unlocked file that is not the folder's .lock");
  // Of my own: another folder's .lock, removed (a deleted .lock, but not this folder's), and a
  // file of the folder that is not .lock.
  const int removed_fd = ::open((other / ".lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_EQ(::flock(removed_fd, LOCK_EX | LOCK_NB), 0);
  fs::remove(other / ".lock");
  refused(removed_fd, "another folder's removed .lock");
  const int log_fd = ::open((run / "run.log").c_str(), O_RDWR);
  refused(log_fd, "the folder's run.log");
  // The folder's own .lock, handed down, is the child's lock (the control).
  const auto r = run_binary({"--quiet", "report", run.string(), "--force"}, -1,
                            {"SFS_LOCK_FD=" + std::to_string(lock_fd) + ":" + std::to_string(dir_fd)});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const int fd : {lock_fd, dir_fd, unrelated_fd, unlocked_fd, removed_fd, log_fd}) ::close(fd);
}

// The sixteenth review's 11: a .lock its user may not open for writing takes no writer's
// token, and a lock handed down with it was taken over without one (two writers). It is
// refused now, as the command's own lock is there. Run as user nobody where the tests run as
// root (root opens any file for writing).
TEST_F(Reliability, ALockHandedDownWithoutItsTokenIsRefused) {
  const fs::path run = copy("read-only-lock");
  const bool root = ::geteuid() == 0;
  const uid_t nobody = 65534;
  ::close(::open((run / ".lock").c_str(), O_RDWR | O_CREAT, 0644));  // (a copy has none)
  if (root) {
    // The child must reach the folder and write it as nobody.
    for (fs::path up = run.parent_path(); up != up.root_path() && up.string().rfind(dir_->path().string(), 0) == 0; up = up.parent_path())
      ::chmod(up.c_str(), 0755);
    bool given = ::chown(run.c_str(), nobody, nobody) == 0;
    for (const auto& e : fs::recursive_directory_iterator(run)) given = given && ::lchown(e.path().c_str(), nobody, nobody) == 0;
    if (!given) GTEST_SKIP() << "root here cannot give files to user nobody (a user namespace?)";
  }
  const int lock_fd = ::open((run / ".lock").c_str(), O_RDONLY), dir_fd = ::open(run.c_str(), O_RDONLY | O_DIRECTORY);
  ASSERT_EQ(::flock(lock_fd, LOCK_EX | LOCK_NB), 0);
  ASSERT_EQ(::flock(dir_fd, LOCK_EX | LOCK_NB), 0);
  const std::string handed = std::to_string(lock_fd) + ":" + std::to_string(dir_fd);
  // The handed-down lock's command, as its user (nobody where the tests run as root).
  const auto take_over = [&] {
    const pid_t pid = ::fork();
    if (pid == 0) {
      if (root && (::setgroups(0, nullptr) != 0 || ::setgid(nobody) != 0 || ::setuid(nobody) != 0)) ::_exit(126);
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1), ::dup2(null, 2);
      ::setenv("SFS_PRESETS_DIR", SFS_SOURCE_DIR "/presets", 1);
      ::setenv("SFS_LOCK_FD", handed.c_str(), 1);
      const std::string folder = run.string();
      char* argv[] = {const_cast<char*>(SFS_BINARY), const_cast<char*>("--quiet"), const_cast<char*>("report"),
                      const_cast<char*>(folder.c_str()), const_cast<char*>("--force"), nullptr};
      ::execv(SFS_BINARY, argv);
      ::_exit(127);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  };
  // The control: with .lock writable, the lock handed down is the command's.
  const int control = take_over();
  if (control == 126) GTEST_SKIP() << "root here cannot become user nobody";
  EXPECT_EQ(control, 0);
  // .lock read-only for its owner: refused (it was taken over, and exited 0).
  ASSERT_EQ(::chmod((run / ".lock").c_str(), 0444), 0);
  EXPECT_EQ(take_over(), 1);
  ::close(lock_fd), ::close(dir_fd);
}

// The seventh review's 10.2, 10.10 and 10.19: where the folder's own lock is held, only its
// holder hands the lock down, whatever is at .lock; and 10.8: a folder moved or replaced under
// a writer gets nothing of its commit.
TEST_F(Reliability, TheLockIsHandedDownOnlyByTheFoldersHolder) {
  const fs::path run = copy("handed");
  const sfs::RunLock held(run);
  // An outsider removes .lock, locks one of its own in its place and names it.
  fs::remove(run / ".lock");
  const int forged = ::open((run / ".lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(forged, 0);
  ASSERT_EQ(::flock(forged, LOCK_EX | LOCK_NB), 0);
  for (const std::string& env : {"SFS_LOCK_FD=" + std::to_string(forged), "SFS_LOCK_FD=" + std::to_string(forged) + ":" + std::to_string(forged)}) {
    const auto r = run_binary({"--quiet", "report", run.string(), "--force"}, -1, {env});
    EXPECT_EQ(r.exit_code, 1) << env << ": " << r.output;
    EXPECT_NE(r.output.find("in use by another sfsreport process"), std::string::npos) << r.output;
  }
  // A descriptor of the folder that does not hold its lock is no lock either.
  const int dir_only = ::open(run.c_str(), O_RDONLY | O_DIRECTORY);
  ASSERT_GE(dir_only, 0);
  auto r = run_binary({"--quiet", "report", run.string(), "--force"}, -1,
                      {"SFS_LOCK_FD=" + std::to_string(forged) + ":" + std::to_string(dir_only)});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  ::close(forged), ::close(dir_only);
  // The holder's own descriptors, handed down, are its child's lock, though .lock is gone
  // (10.19: a sweep's member whose .lock was removed failed as "in use").
  fs::remove(run / ".lock");
  std::vector<int> passed;
  for (const int fd : held.descriptors()) passed.push_back(::dup(fd));  // (dup: without close-on-exec)
  ASSERT_EQ(passed.size(), 2u);
  r = run_binary({"--quiet", "report", run.string(), "--force"}, -1,
                 {"SFS_LOCK_FD=" + std::to_string(passed[0]) + ":" + std::to_string(passed[1])});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const int fd : passed) ::close(fd);

  // 10.8: the folder renamed while its writer runs, and another put at its path: the commit
  // refuses, and neither folder gets the set.
  const fs::path moved = copy("moved");
  {
    const sfs::RunLock writer(moved);
    fs::rename(moved, dir_->path() / "moved.old");
    fs::rename(copy("moved-in"), moved);
    try {  // refused when the set is opened (the eighth review's 10.16), or at the latest at its commit
      sfs::OutputSet set(moved, "report");
      sfs::write_text_atomic(set.staging() / "report.json", "{}");
      set.commit();
      ADD_FAILURE() << "committed into a folder it did not lock";
    } catch (const sfs::RuntimeError& e) {
      EXPECT_NE(std::string(e.what()).find("was moved or replaced while this command ran"), std::string::npos) << e.what();
    }
  }
  EXPECT_NE(sfs::read_text(moved / "report.json"), "{}");
  EXPECT_NE(sfs::read_text(dir_->path() / "moved.old" / "report.json"), "{}");
  // A file written into a folder moved away meanwhile does not make the folder again at its
  // old path (10.16: a render recreated it, empty).
  const fs::path gone = dir_->path() / "gone";
  EXPECT_THROW(sfs::write_text_atomic(gone / ".render.tmp.1" / "figures" / "map.png", "png"), sfs::RuntimeError);
  EXPECT_FALSE(fs::exists(gone));
}

// The sixth review's 10e: a writer's .lock deleted (or replaced by another file) while it runs
// let a second writer lock a fresh .lock beside it. The folder itself is locked as well.
TEST_F(Reliability, TheLockHoldsWhenItsFileIsRemovedOrReplaced) {
  const fs::path partner = copy("lock-partner");
  for (const std::string how : {"removed", "replaced"}) {
    const fs::path run = copy("lock-" + how);
    const fs::path out = dir_->path() / ("lock-compare-" + how);
    {
      const sfs::RunLock held(run);
      if (how == "removed") fs::remove(run / ".lock");
      else sfs::write_text_atomic(run / ".lock", "");  // a new file by rename: another inode
      // A writer, and a reader (report --compare takes a shared lock on each run).
      const auto w = run_binary({"--quiet", "report", run.string(), "--force"});
      EXPECT_EQ(w.exit_code, 1) << how << ": " << w.output;
      EXPECT_NE(w.output.find("its .lock was removed or replaced while that process ran"), std::string::npos) << how << ": " << w.output;
      const auto r = run_binary({"--quiet", "report", "--compare", run.string(), partner.string(), "-o", out.string()});
      EXPECT_EQ(r.exit_code, 1) << how << ": " << r.output;
      EXPECT_NE(r.output.find("in use by another sfsreport process"), std::string::npos) << how << ": " << r.output;
      EXPECT_FALSE(fs::exists(out)) << how;
    }
    // Once the holder is gone, both go ahead.
    const auto w = run_binary({"--quiet", "report", run.string(), "--force"});
    EXPECT_EQ(w.exit_code, 0) << how << ": " << w.output;
    const auto r = run_binary({"--quiet", "report", "--compare", run.string(), partner.string(), "-o", out.string()});
    EXPECT_EQ(r.exit_code, 0) << how << ": " << r.output;
  }
}

namespace {

/// The pids of the processes whose command line names `folder` (a sweep's members).
std::vector<pid_t> processes_naming(const std::string& folder) {
  std::vector<pid_t> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd;
    try {
      cmd = sfs::read_text(e.path() / "cmdline");
    } catch (const std::exception&) {
      continue;
    }
    if (cmd.find(folder) != std::string::npos) out.push_back(static_cast<pid_t>(std::stol(name)));
  }
  return out;
}

/// Whether every member's lock can be taken within `seconds`: no member process is left.
bool members_stop(const fs::path& sweep, int seconds) {
  for (int t = 0; t < 10 * seconds; ++t) {
    try {
      const sfs::RunLock a(sweep / "member-1"), b(sweep / "member-2");
      return true;
    } catch (const sfs::RuntimeError&) {
      ::usleep(100000);
    }
  }
  return false;
}

}  // namespace

TEST(ReliabilityMembers, KillingASweepStopsItsMembers) {
  sfs::test::TempDir tmp;
  // A sweep whose members each run for a minute or more: killed as soon as both build.
  for (const int sig : {SIGKILL, SIGTERM}) {
    const fs::path sweep = tmp / ("sweep-" + std::to_string(sig));
    const pid_t parent = sfs::test::start_binary({"--quiet", "sweep", "-p", "ci", "--set", "run.duration=600", "--set",
                                                  "sampling.t_end=600", "--vary", "seed=1,2", "--jobs", "2", "-o", sweep.string()});
    bool started = false;
    for (int t = 0; t < 600 && !started; ++t) {
      ::usleep(100000);
      started = true;
      for (const char* m : {"member-1", "member-2"}) {
        std::string log;
        try {
          log = sfs::read_text(sweep / m / "run.log");
        } catch (const std::exception&) {
        }
        started = started && log.find(": build in ") != std::string::npos;
      }
    }
    ASSERT_TRUE(started) << "the members did not start: " << sfs::read_text(sweep / "run.log");
    ::kill(parent, sig);
    const auto r = sfs::test::finish_binary(parent);
    EXPECT_EQ(r.exit_code, 128 + sig) << r.output;
    const bool stopped = members_stop(sweep, 15);
    EXPECT_TRUE(stopped) << "signal " << sig << ": a member kept running without its parent";
    for (const pid_t orphan : processes_naming(sweep.string())) ::kill(orphan, SIGKILL);  // none, when it passes
    if (!stopped) (void)members_stop(sweep, 15);
  }
}

TEST_F(FolderKinds, NothingIsWrittenThroughALinkInsideAFolder) {
  // Where each link would have led: a folder (or file) of someone else's, checked untouched.
  const fs::path elsewhere = dir_->path() / "elsewhere";
  const auto refused = [&](const std::vector<std::string>& args, const fs::path& link, const std::string& why) {
    const auto r = run_binary(args);
    EXPECT_EQ(r.exit_code, 2) << why << ": " << r.output;
    EXPECT_NE(r.output.find(link.string() + "' is a symbolic link"), std::string::npos) << why << ": " << r.output;
  };
  const auto fresh_elsewhere = [&] {
    fs::remove_all(elsewhere);
    fs::create_directories(elsewhere);
    sfs::write_text_atomic(elsewhere / "theirs.txt", "theirs");
  };
  const auto elsewhere_untouched = [&](const std::string& why) {
    std::vector<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(elsewhere)) names.push_back(e.path().filename().string());
    EXPECT_EQ(names, std::vector<std::string>{"theirs.txt"}) << why;
    EXPECT_EQ(sfs::read_text(elsewhere / "theirs.txt"), "theirs") << why;
  };
  // The issue's cases: figures/ or checkpoints/ a link to another folder.
  for (const char* sub : {"figures", "checkpoints", ".stamps"}) {
    fresh_elsewhere();
    const fs::path run = copy(std::string("link-") + sub);
    fs::remove_all(run / sub);
    fs::create_directory_symlink(elsewhere, run / sub);
    refused({"--quiet", "render", run.string(), "--force"}, run / sub, sub);
    refused(sfs::test::with_small_ci("simulate", {"-o", run.string(), "--force"}), run / sub, sub);
    elsewhere_untouched(sub);
  }
  // A file the tool writes or appends to, linked to someone else's file (or to a file that
  // does not exist yet, which a write would create).
  for (const char* file : {"run.log", ".lock", "preset.json", "report.json", "figures/manifest.json", "checkpoints/drive.ckpt"}) {
    fresh_elsewhere();
    const fs::path run = copy("link-file");
    fs::remove(run / file);
    fs::create_symlink(elsewhere / (std::string(file) == ".lock" ? "created.lock" : "theirs.txt"), run / file);
    refused({"--quiet", "report", run.string(), "--force"}, run / file, file);
    elsewhere_untouched(file);
  }
  // run.log, the one file appended in place, a hard link to someone else's file (the review's
  // case): the log becomes a file of its own, theirs is untouched.
  fresh_elsewhere();
  const fs::path hard = copy("hard-log");
  fs::remove(hard / "run.log");
  fs::create_hard_link(elsewhere / "theirs.txt", hard / "run.log");
  EXPECT_EQ(run_binary({"--quiet", "report", hard.string(), "--force"}).exit_code, 0);
  elsewhere_untouched("a hard-linked run.log");
  EXPECT_EQ(fs::hard_link_count(hard / "run.log"), 1u);
  EXPECT_NE(sfs::read_text(hard / "run.log").find("report"), std::string::npos);
  // A run.log that is a FIFO (which would block every command) or a folder (which would lose
  // the log) is refused, named (the second review's cases).
  for (const char* kind : {"fifo", "folder"}) {
    const fs::path odd = copy(std::string("odd-log-") + kind);
    fs::remove(odd / "run.log");
    if (kind == std::string("fifo")) {
      ASSERT_EQ(::mkfifo((odd / "run.log").c_str(), 0644), 0);
    } else {
      fs::create_directory(odd / "run.log");
    }
    const auto r = sfs::test::run_binary_within(30, {"--quiet", "report", odd.string(), "--force"});
    EXPECT_EQ(r.exit_code, 2) << kind << ": " << r.output;
    EXPECT_NE(r.output.find("run.log' is not a regular file"), std::string::npos) << kind << ": " << r.output;
  }
  // A sweep's member that is a link to a run folder elsewhere: that run is not written.
  const fs::path sweep = legacy_parent("link-sweep", "sweep", "member-", "sweep.json");
  const fs::path outside = copy("outside-run");
  const std::string outside_preset = sfs::sha256_file(outside / "preset.json");
  fs::remove_all(sweep / "member-2");
  fs::create_directory_symlink(outside, sweep / "member-2");
  refused(sfs::test::with_small_ci("sweep", {"-o", sweep.string(), "--vary", "seed=7,8"}), sweep / "member-2", "member-2");
  EXPECT_EQ(sfs::sha256_file(outside / "preset.json"), outside_preset);
  EXPECT_FALSE(fs::exists(outside / ".lock"));
  // A comparison's figures/a, linked into run A.
  const fs::path a = copy("link-a"), b = copy("link-b"), cmp = dir_->path() / "link-cmp";
  ASSERT_EQ(run_binary({"--quiet", "report", "--compare", a.string(), b.string(), "-o", cmp.string()}).exit_code, 0);
  const std::string a_figures = sfs::sha256_file(a / "figures" / "manifest.json");
  fs::remove_all(cmp / "figures" / "a");
  fs::create_directory_symlink(a / "figures", cmp / "figures" / "a");
  refused({"--quiet", "report", "--compare", a.string(), b.string(), "-o", cmp.string()}, cmp / "figures" / "a", "figures/a");
  EXPECT_EQ(sfs::sha256_file(a / "figures" / "manifest.json"), a_figures);
  // The folder named on the command line may itself be a link (a run on another disk).
  const fs::path real = copy("real-run");
  fs::create_directory_symlink(real, dir_->path() / "linked-run");
  EXPECT_EQ(run_binary({"--quiet", "report", (dir_->path() / "linked-run").string()}).exit_code, 0);
}

TEST_F(FolderKinds, NoOutputFolderNestsInsideAnotherToolFolder) {
  // The twelfth review's F17: a build into RUN/nested, a sweep into RUN/sw, a comparison into
  // SWEEP/cmp were made, and no index listed them (an index lists no folder inside a run). A
  // run and a comparison hold only their outputs, a sweep its member-K, an ensemble its
  // realisation-K: anything else inside one is refused, exit 2, naming the outer folder, and
  // nothing is made.
  const fs::path run = copy("outer"), other = copy("other");
  const fs::path sweep = legacy_parent("sw", "sweep", "member-", "sweep.json");
  const fs::path ensemble = legacy_parent("ens", "build --realisations 2", "realisation-", "ensemble.json");
  ASSERT_EQ(sfs::read_folder_kind(sweep), FolderKind::sweep);
  ASSERT_EQ(sfs::read_folder_kind(ensemble), FolderKind::ensemble);
  const auto refused = [&](const std::vector<std::string>& args, const fs::path& out, const fs::path& outer) {
    const auto r = run_binary(args);
    EXPECT_EQ(r.exit_code, 2) << out << ": " << r.output;
    EXPECT_NE(r.output.find("lies inside"), std::string::npos) << out << ": " << r.output;
    EXPECT_NE(r.output.find("('" + outer.string() + "')"), std::string::npos) << out << ": " << r.output;
    EXPECT_FALSE(fs::exists(out)) << out;
  };
  for (const auto& [out, outer] : std::vector<std::pair<fs::path, fs::path>>{{run / "nested", run},
                                                                            {run / "deeper" / "still", run},
                                                                            {sweep / "other", sweep},
                                                                            {sweep / "member-1" / "nested", sweep / "member-1"},
                                                                            {sweep / "member-x", sweep},
                                                                            {ensemble / "member-1", ensemble},
                                                                            {sweep / "realisation-1", sweep},
                                                                            {sweep / "member-01", sweep},
                                                                            {sweep / "member-0", sweep},
                                                                            {ensemble / "realisation-+2", ensemble}})
    refused(sfs::test::with_small_ci("build", {"-o", out.string()}), out, outer);
  refused(sfs::test::with_small_ci("sweep", {"--vary", "driving.velocity=0.5,0.25", "-o", (run / "sw").string()}), run / "sw", run);
  refused({"--quiet", "report", "--compare", run.string(), other.string(), "-o", (sweep / "cmp").string()}, sweep / "cmp", sweep);
  refused({"--quiet", "lammps", "export", "-p", "ci", "-o", (run / "deck").string()}, run / "deck", run);
  // Through a link to a folder inside the run, too.
  fs::create_directory_symlink(run / "figures", dir_->path() / "into-run");
  const auto linked = run_binary(sfs::test::with_small_ci("build", {"-o", (dir_->path() / "into-run" / "x").string()}));
  EXPECT_EQ(linked.exit_code, 2) << linked.output;
  EXPECT_FALSE(fs::exists(run / "figures" / "x"));
  // A member of its sweep is one still: a member built again in place, by its own name.
  const auto member = run_binary(sfs::test::with_small_ci("build", {"-o", (sweep / "member-1").string()}));
  EXPECT_EQ(member.exit_code, 0) << member.output;
}

// The sixteenth review's 47: --force into a folder of a user's that holds a run made a sweep,
// a run or a comparison nesting it; no index listed the run then, and it could not be built
// again. Refused at any depth, exit 2, naming the folder it holds, and nothing changes.
TEST_F(FolderKinds, ForceMakesNoToolFolderOfOneHoldingAnother) {
  const fs::path a = copy("held-a"), b = copy("held-b");
  const auto foreign_holding = [&](const std::string& name, const fs::path& inner_name, const fs::path& inner_from) {
    const fs::path dir = dir_->path() / name;
    fs::create_directories((dir / inner_name).parent_path());
    fs::copy(inner_from, dir / inner_name, fs::copy_options::recursive);
    sfs::write_text_atomic(dir / "notes.txt", "mine");
    return dir;
  };
  const fs::path sweep = legacy_parent("held-sweep", "sweep", "member-", "sweep.json");
  struct Case {
    fs::path dir, inner;
    std::vector<std::string> args;
  };
  std::vector<Case> cases;
  // The review's three: a sweep, a run and a comparison over a folder holding a run.
  const fs::path s1 = foreign_holding("swf", "foo", a);
  cases.push_back({s1, s1 / "foo", sfs::test::with_small_ci("sweep", {"--vary", "driving.velocity=0.5,0.25", "-o", s1.string(), "--force"})});
  const fs::path r1 = foreign_holding("bf", "sub", a);
  cases.push_back({r1, r1 / "sub", sfs::test::with_small_ci("build", {"-o", r1.string(), "--force"})});
  const fs::path c1 = foreign_holding("cf", "sub", a);
  cases.push_back({c1, c1 / "sub", {"--quiet", "report", "--compare", a.string(), b.string(), "-o", c1.string(), "--force"}});
  // Of my own: deeper down, a sweep held, an ensemble made, a simulate.
  const fs::path r2 = foreign_holding("deep", fs::path("x") / "y" / "run", a);
  cases.push_back({r2, r2 / "x" / "y" / "run", sfs::test::with_small_ci("build", {"-o", r2.string(), "--force"})});
  const fs::path r3 = foreign_holding("holds-sweep", "old-sweep", sweep);
  cases.push_back({r3, r3 / "old-sweep", sfs::test::with_small_ci("build", {"-o", r3.string(), "--force"})});
  const fs::path e1 = foreign_holding("ensf", "member-1", a);
  cases.push_back({e1, e1 / "member-1", sfs::test::with_small_ci("build", {"--realisations", "2", "-o", e1.string(), "--force"})});
  const fs::path r4 = foreign_holding("simf", "inner", a);
  cases.push_back({r4, r4 / "inner", sfs::test::with_small_ci("simulate", {"-o", r4.string(), "--force"})});
  for (const auto& c : cases) {
    const auto before = sfs::test::file_hashes(c.dir);
    const auto r = run_binary(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.dir << ": " << r.output;
    EXPECT_NE(r.output.find("('" + c.inner.string() + "')"), std::string::npos) << c.dir << ": " << r.output;
    EXPECT_EQ(sfs::test::file_hashes(c.dir), before) << c.dir;
    EXPECT_EQ(sfs::read_folder_kind(c.dir), FolderKind::foreign) << c.dir;
  }
  // A folder too large to look through (over 100 000 entries) is refused, not taken unread.
  const fs::path big = dir_->path() / "big";
  fs::create_directories(big / "files");
  for (int i = 0; i <= 100000; ++i) ::close(::open((big / "files" / std::to_string(i)).c_str(), O_WRONLY | O_CREAT, 0644));
  const auto too_big = run_binary(sfs::test::with_small_ci("build", {"-o", big.string(), "--force"}));
  EXPECT_EQ(too_big.exit_code, 2) << too_big.output;
  EXPECT_NE(too_big.output.find("too many to look through"), std::string::npos) << too_big.output;
  EXPECT_FALSE(fs::exists(big / "preset.json"));
  fs::remove_all(big);
  // A link to a run is not followed, and a folder of the user's files alone is still written
  // with --force (the control).
  const fs::path linked = dir_->path() / "linked";
  fs::create_directories(linked);
  sfs::write_text_atomic(linked / "notes.txt", "mine");
  fs::create_directory_symlink(a, linked / "a-run");
  const auto r = run_binary(sfs::test::with_small_ci("build", {"-o", linked.string(), "--force"}));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(sfs::read_text(linked / "notes.txt"), "mine");
}

TEST(FolderNames, AMemberIsNamedAsItsSweepOrEnsembleNamesIt) {
  // The fourteenth review's case 21: member-01 was taken for a member, which no sweep writes.
  for (const char* name : {"member-1", "member-12", "member-999999999"}) EXPECT_TRUE(sfs::is_member_name(name, "member-")) << name;
  for (const char* name : {"member-", "member-0", "member-01", "member-1a", "member--1", "member-+1", "member- 1",
                           "member-1234567890", "Member-1", "realisation-1"})
    EXPECT_FALSE(sfs::is_member_name(name, "member-")) << name;
  EXPECT_TRUE(sfs::is_member_name("realisation-3"));
  EXPECT_TRUE(sfs::is_member_name("member-3"));
  EXPECT_FALSE(sfs::is_member_name("realisation-03"));
  EXPECT_FALSE(sfs::is_member_name("run-3"));
  // The members' presets a sweep or an ensemble keeps (.member-presets/member-K.json) follow the same rule.
  EXPECT_TRUE(sfs::is_member_preset_file("member-2.json"));
  EXPECT_TRUE(sfs::is_member_preset_file("realisation-14.json"));
  for (const char* name : {"member-02.json", "member-0.json", "member-.json", "member-2.json.bak", "member-2", "realisation-1234567890.json"})
    EXPECT_FALSE(sfs::is_member_preset_file(name)) << name;
}

// The seventeenth review's class-4 case: a folder without a record was derived a run from a
// preset.json beside a run.log, .stamps or fields.h5, whatever they held, and a user's config
// and log were built over. Only sfsreport's preset.json (and no other program's run.log)
// makes an earlier revision's run folder now.
TEST_F(FolderKinds, AnotherProgramsPresetAndLogAreNoRunFolder) {
  const fs::path real = copy("real-preset");
  const std::string real_preset = sfs::read_text(real / "preset.json");
  const auto folder = [&](const std::string& name, const std::string& preset, const std::string& log, bool stamps, bool fields) {
    const fs::path dir = dir_->path() / name;
    fs::create_directories(dir);
    sfs::write_text_atomic(dir / "preset.json", preset);
    if (!log.empty()) sfs::write_text_atomic(dir / "run.log", log);
    if (stamps) fs::create_directories(dir / ".stamps");
    if (fields) sfs::write_text_atomic(dir / "fields.h5", "my own data");
    sfs::write_text_atomic(dir / "results.csv", "data");
    return dir;
  };
  const std::string mine = R"({"my": "own config", "threads": 4})", log = "2026-01-01 my program started\n";
  for (const fs::path& dir : {folder("u5", real_preset, log, false, false),  // the review's: sfsreport's preset, another log
                              folder("u6", mine, log, false, false), folder("u7", mine, "", true, false),
                              // of my own: another's preset beside a fields.h5, or sfsreport's own log
                              folder("u8", mine, "", false, true),
                              folder("u9", mine, "2026-12-24T00:00:00Z INFO  sfsreport 0.1.0 (git abc): build in u9\n", false, false),
                              folder("u10", R"({"seed": 7, "geometry": "linear"})", "", true, false)}) {
    EXPECT_EQ(sfs::read_folder_kind(dir), FolderKind::foreign) << dir;
    const auto before = sfs::test::file_hashes(dir);
    for (const std::string command : {"build", "simulate"}) {
      const auto r = run_binary(sfs::test::with_small_ci(command, {"-o", dir.string()}));
      EXPECT_EQ(r.exit_code, 2) << dir << " " << command << ": " << r.output;
      EXPECT_NE(r.output.find("is not an sfsreport folder"), std::string::npos) << dir << ": " << r.output;
    }
    EXPECT_EQ(sfs::test::file_hashes(dir), before) << dir;
  }
  // An earlier revision's run (no record) is one still: sfsreport's preset.json and log.
  fs::remove(real / sfs::folder_kind_file);
  EXPECT_EQ(sfs::read_folder_kind(real), FolderKind::run);
  const auto r = run_binary(sfs::test::with_small_ci("build", {"-o", real.string()}));
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

// The seventeenth review's 48: the cleanup of a killed writer's temporaries went into a user's
// folder inside figures/ or checkpoints/ and removed files of a temporary's name there. It
// stays in the folder's own sub-folders' files now.
TEST_F(FolderKinds, TheCleanupLeavesAUsersFolderInsideTheToolsSubfolders) {
  const fs::path run = copy("user-inside");
  std::vector<fs::path> users;
  for (const fs::path& f : {run / "figures" / "mine" / ".x.tmp.1", run / "checkpoints" / "mine2" / ".y.tmp.2",
                            run / "figures" / "mine" / "deeper" / ".z.tmp.3", run / ".stamps" / "notes" / ".s.tmp.4"}) {
    fs::create_directories(f.parent_path());
    sfs::write_text_atomic(f, "mine");
    users.push_back(f);
  }
  // A killed writer's own temporary in figures/ goes, as before (the control).
  sfs::write_text_atomic(run / "figures" / ".map_theta.png.tmp.99999", "half a figure");
  const auto r = run_binary({"--quiet", "analyze", run.string(), "--force"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const auto& f : users) EXPECT_TRUE(fs::exists(f)) << f;
  EXPECT_FALSE(fs::exists(run / "figures" / ".map_theta.png.tmp.99999"));
}

TEST_F(FolderKinds, ARecordItsFilesContradictIsOneKindToEveryCommand) {
  // The thirteenth review's F3: a run whose kind record was edited to sweep, ensemble or
  // comparison was a run to --compare, export --from and the index (the record its files
  // contradict is not taken), and refused by its own stages with exit 1. Every command now takes
  // it as the run its files say it is, and the next writer records so.
  const fs::path other = copy("kind-other");
  for (const std::string kind : {"sweep", "ensemble", "comparison"}) {
    const fs::path run = copy("kind-" + kind);
    std::string record = sfs::read_text(run / sfs::folder_kind_file);
    record.replace(record.find("\"kind\": \"run\""), std::string("\"kind\": \"run\"").size(), "\"kind\": \"" + kind + "\"");
    sfs::write_text_atomic(run / sfs::folder_kind_file, record);
    EXPECT_EQ(sfs::read_folder_kind(run), FolderKind::run) << kind;
    const auto r = run_binary({"--quiet", "report", run.string(), "--force"});
    EXPECT_EQ(r.exit_code, 0) << kind << ": " << r.output;
    EXPECT_NE(sfs::read_text(run / sfs::folder_kind_file).find("\"kind\": \"run\""), std::string::npos) << kind;
    const auto c = run_binary({"--quiet", "report", "--compare", run.string(), other.string(), "-o", (dir_->path() / ("kind-cmp-" + kind)).string()});
    EXPECT_EQ(c.exit_code, 0) << kind << ": " << c.output;
  }
  // A record no file contradicts stands: a run recorded over an empty sweep's record is refused
  // as bad input (exit 2), naming the record.
  const fs::path empty = dir_->path() / "kind-empty-sweep";
  fs::create_directories(empty);
  sfs::write_text_atomic(empty / sfs::folder_kind_file, sfs::read_text(other / sfs::folder_kind_file));
  std::string record = sfs::read_text(empty / sfs::folder_kind_file);
  record.replace(record.find("\"kind\": \"run\""), std::string("\"kind\": \"run\"").size(), "\"kind\": \"sweep\"");
  sfs::write_text_atomic(empty / sfs::folder_kind_file, record);
  const auto b = run_binary(sfs::test::with_small_ci("build", {"-o", empty.string()}));
  EXPECT_EQ(b.exit_code, 2) << b.output;
  EXPECT_FALSE(fs::exists(empty / "fields.h5"));
}
