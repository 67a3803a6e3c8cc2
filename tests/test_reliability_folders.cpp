// Reliability of folders (README, "Reliability"): what a folder is (its kind), and which
// command may write into it.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/folder_kind.hpp"
#include "core/provenance.hpp"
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

  // The case: `build -o SWEEP` turned a sweep into a single run. Refused, --force or
  // not, for a sweep of an earlier revision (kind derived) and a recorded one alike.
  const fs::path sweep = legacy_parent("sweep", "sweep", "member-", "sweep.json");
  EXPECT_EQ(sfs::read_folder_kind(sweep), FolderKind::sweep);
  for (const bool recorded : {false, true}) {
    if (recorded) sfs::record_folder_kind(sweep, FolderKind::sweep);
    for (const bool force : {false, true}) {
      auto args = sfs::test::with_small_ci("build", {"-o", sweep.string()});
      if (force) args.push_back("--force");
      const auto r = run_binary(args);
      EXPECT_EQ(r.exit_code, 2) << r.output;
      EXPECT_NE(r.output.find("is a sweep folder"), std::string::npos) << r.output;
    }
    // Nor may a stage, an ensemble or a comparison write there.
    EXPECT_EQ(run_binary({"--quiet", "analyze", sweep.string()}).exit_code, 2);
    EXPECT_EQ(run_binary(sfs::test::with_small_ci("build", {"-o", sweep.string(), "--realisations", "2"})).exit_code, 2);
    EXPECT_EQ(run_binary({"--quiet", "lammps", "import", sweep.string()}).exit_code, 2);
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
  // The case, `-o A`, and its siblings: inside A, or a folder holding A.
  for (const fs::path& out : {a, a / "cmp", a / "figures", dir_->path(), fs::path(a.string() + "/")}) {
    const auto r = run_binary({"--quiet", "report", "--compare", a.string(), b.string(), "-o", out.string()});
    EXPECT_EQ(r.exit_code, 2) << out << ": " << r.output;
    EXPECT_NE(r.output.find("apart from the inputs"), std::string::npos) << r.output;
  }
  EXPECT_EQ(sfs::read_text(a / "index.html"), page);
  EXPECT_FALSE(fs::exists(a / "compare.json"));
  EXPECT_FALSE(fs::exists(a / "cmp"));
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
