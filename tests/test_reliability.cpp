// Hostile and damaged inputs, full disks, concurrent writers and unsafe folders: one test
// per class of hole (README, "Reliability"), each run against the real binary on copies of
// one small run folder built once.
#include <H5Cpp.h>
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "analysis/analyze.hpp"
#include "core/atomic_file.hpp"
#include "core/child_process.hpp"
#include "core/errors.hpp"
#include "core/fields.hpp"
#include "core/folder_kind.hpp"
#include "core/run_lock.hpp"
#include "core/sha256.hpp"
#include "reliability_fixture.hpp"
#include "sfs_flow_fixture.hpp"
#include "test_util.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using sfs::test::Reliability;
using sfs::test::run_binary;

/// Flips one byte in the middle of a chunk of an HDF5 dataset (its data, not its metadata).
void flip_byte_in_dataset(const fs::path& file, const std::string& dataset) {
  haddr_t addr = 0;
  hsize_t size = 0;
  {
    H5::H5File f(file.string(), H5F_ACC_RDONLY);
    auto ds = f.openDataSet(dataset);
    auto space = ds.getSpace();
    hsize_t offset[4] = {0, 0, 0, 0};
    unsigned mask = 0;
    ASSERT_GE(H5Dget_chunk_info(ds.getId(), space.getId(), 0, offset, &mask, &addr, &size), 0);
  }
  std::fstream io(file, std::ios::in | std::ios::out | std::ios::binary);
  io.seekg(static_cast<std::streamoff>(addr + size / 2));
  char c = 0;
  io.read(&c, 1);
  c = static_cast<char>(c ^ 0x5a);
  io.seekp(static_cast<std::streamoff>(addr + size / 2));
  io.write(&c, 1);
}

}  // namespace

TEST_F(Reliability, FullDiskKeepsTheEarlierFiles) {
  const auto run = copy("full");
  for (const char* name : {"analysis.h5", "fields.h5"}) {
    const std::string before = sfs::sha256_file(run / name);
    const std::string stage = std::string(name) == "fields.h5" ? "simulate" : "analyze";
    const std::string stamp = sfs::sha256_file(run / ".stamps" / (stage + ".json"));
    std::vector<std::string> args = {"--quiet", stage};
    if (stage == "simulate")
      args.insert(args.end(), {"-p", (run / "preset.json").string(), "-o", run.string(), "--force"});
    else
      args.insert(args.end(), {run.string(), "--force"});
    // Room for the log, not for a whole HDF5 file.
    const auto r = run_binary(args, static_cast<long>(fs::file_size(run / name) / 3));
    EXPECT_NE(r.exit_code, 0) << name << ": " << r.output;
    EXPECT_LT(r.exit_code, 128) << name << " crashed: " << r.output;
    EXPECT_EQ(sfs::sha256_file(run / name), before) << name << " was replaced";
    // The earlier stamp stays, and still describes the earlier files: a failure is not taken
    // as done, and what was done is not undone.
    EXPECT_EQ(sfs::sha256_file(run / ".stamps" / (stage + ".json")), stamp) << "a failed " << stage << " changed its stamp";
  }
  // The tenth review's F1: under a shell's `ulimit -f`, which leaves SIGXFSZ at its default
  // (the runs above ignore it), the limit ended the process by that signal without a word. The
  // tool ignores it itself: the write fails and is named, the earlier file kept.
  {
    const std::string before = sfs::sha256_file(run / "analysis.h5");
    const auto r = sfs::test::run_command("bash -c 'ulimit -f " + std::to_string(fs::file_size(run / "analysis.h5") / 3 / 1024) +
                                          "; SFS_PRESETS_DIR=" SFS_SOURCE_DIR "/presets exec " SFS_BINARY " --quiet analyze " +
                                          run.string() + " --force' 2>&1");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("(disk full?)"), std::string::npos) << r.output;
    EXPECT_EQ(sfs::sha256_file(run / "analysis.h5"), before);
  }
  // And the folder still reports, from the intact files, as up to date.
  const auto again = run_binary({"--quiet", "analyze", run.string()});
  EXPECT_EQ(again.exit_code, 0) << again.output;
  const std::string log = sfs::read_text(run / "run.log");
  EXPECT_NE(log.find("analyze: up to date", log.rfind("sfsreport ")), std::string::npos) << log.substr(log.rfind("sfsreport "));
}

TEST_F(Reliability, SecondWriterIsRefused) {
  const auto run = copy("locked");
  const sfs::RunLock held(run);
  const auto r = run_binary({"analyze", run.string(), "--force"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("in use by another sfsreport process"), std::string::npos) << r.output;
  const auto b = run_binary({"build", "-p", "ci", "-o", run.string()});
  EXPECT_EQ(b.exit_code, 1) << b.output;
}

TEST_F(Reliability, StagesRefuseInputsOfAnotherRun) {
  const auto run = copy("mixed");
  // A failed build --set (here refused at validation) leaves the folder's preset as it was.
  const std::string preset_before = sfs::read_text(run / "preset.json");
  EXPECT_EQ(run_binary({"build", "-p", "ci", "--set", "integration.dt=1", "-o", run.string()}).exit_code, 2);
  EXPECT_EQ(sfs::read_text(run / "preset.json"), preset_before);
  // A preset that does not describe fields.h5: analyze refuses and names the key (bad input,
  // exit 2, as every stage that keeps the fields: the thirteenth review's F1).
  json p = json::parse(preset_before);
  p["driving"]["velocity"] = 0.3;
  sfs::write_text_atomic(run / "preset.json", p.dump());
  auto r = run_binary({"analyze", run.string(), "--force"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("driving.velocity"), std::string::npos) << r.output;
  sfs::write_text_atomic(run / "preset.json", preset_before);
  // A fields.h5 newer than the analysis (simulate ran again, analyze did not): render refuses.
  auto f = sfs::read_fields(run / "fields.h5");
  f.at("velocity").values()[0] += 1e-3;
  sfs::write_fields(run / "fields.h5", f);
  r = run_binary({"render", run.string(), "--force"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("another fields.h5"), std::string::npos) << r.output;
  // A figure of another render (an interrupted one): report refuses.
  const auto figs = copy("figures");
  sfs::write_text_atomic(figs / "figures" / "map_theta.png", sfs::read_text(figs / "figures" / "map_sigma33.png"));
  r = run_binary({"report", figs.string(), "--force"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("map_theta.png"), std::string::npos) << r.output;
}

TEST_F(Reliability, ResumeOfAnotherRunIsRefused) {
  const auto run = copy("resume");
  ASSERT_TRUE(fs::exists(run / "checkpoints" / "drive.ckpt"));
  const std::string stamp = sfs::sha256_file(run / ".stamps" / "simulate.json");
  const auto r = run_binary({"simulate", "-p", "ci", "--set", "run.duration=3", "--set", "sampling.t_end=3", "--set",
                             "run.checkpoint_every=4000", "--set", "driving.velocity=0.3", "-o", run.string(), "--resume", "--force"});
  EXPECT_EQ(r.exit_code, 2) << "the preset given contradicts the folder's run: bad input";
  EXPECT_NE(r.output.find("it is of another run"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("driving.velocity"), std::string::npos) << r.output;
  // It names the finished run's checkpoint it read, not the copy it removes again (the sixth
  // review's).
  EXPECT_NE(r.output.find((run / "checkpoints" / "drive.ckpt").string()), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("checkpoints-unfinished"), std::string::npos) << r.output;
  // The refused resume undid nothing (the fourth review's case): the finished run's stamp stays;
  // and it left no copies of the finished run's checkpoints behind (the fifth review's).
  EXPECT_EQ(sfs::sha256_file(run / ".stamps" / "simulate.json"), stamp);
  EXPECT_FALSE(fs::exists(run / "checkpoints-unfinished"));
}

TEST_F(Reliability, ACheckpointOfTheOtherPhaseIsNamedAsSuch) {
  // The eleventh review's Q5: a drive checkpoint copied over settled.ckpt (and the converse)
  // was refused as a run of other keys ("driving, run, sampling differ"); it is named for what
  // it is, exit 2, and nothing of the run changes.
  for (const bool drive_over_settled : {true, false}) {
    const auto run = copy(drive_over_settled ? "drive_over_settled" : "settled_over_drive");
    const auto ck = run / "checkpoints";
    ASSERT_TRUE(fs::exists(ck / "drive.ckpt"));
    if (drive_over_settled) {
      fs::copy_file(ck / "drive.ckpt", ck / "settled.ckpt", fs::copy_options::overwrite_existing);
      fs::remove(ck / "drive.ckpt");
    } else {
      fs::copy_file(ck / "settled.ckpt", ck / "drive.ckpt", fs::copy_options::overwrite_existing);
    }
    const std::string stamp = sfs::sha256_file(run / ".stamps" / "simulate.json");
    const auto r = run_binary({"simulate", "-p", "ci", "--set", "run.duration=3", "--set", "sampling.t_end=3", "--set",
                               "run.checkpoint_every=4000", "-o", run.string(), "--resume", "--force"});
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(drive_over_settled ? "settled.ckpt: it is a checkpoint of the drive, not the settled packing"
                                               : "drive.ckpt: it is a checkpoint of the 'settled' phase, not of the drive"),
              std::string::npos)
        << r.output;
    EXPECT_EQ(r.output.find("differ from the preset"), std::string::npos) << r.output;
    EXPECT_EQ(sfs::sha256_file(run / ".stamps" / "simulate.json"), stamp);
  }
  // The twelfth review's CK1: with drive.ckpt there, the resume went on from it and carried a
  // drive checkpoint in settled.ckpt's place on unread; CK13: lammps export --from blamed it on
  // other keys.
  const auto run = copy("drive_beside_drive");
  const auto ck = run / "checkpoints";
  fs::copy_file(ck / "drive.ckpt", ck / "settled.ckpt", fs::copy_options::overwrite_existing);
  auto r = run_binary({"simulate", "-p", "ci", "--set", "run.duration=3", "--set", "sampling.t_end=3", "--set",
                       "run.checkpoint_every=4000", "-o", run.string(), "--resume", "--force"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("settled.ckpt: it is a checkpoint of the drive, not the settled packing"), std::string::npos) << r.output;
  r = run_binary({"--quiet", "lammps", "export", "-p", (run / "preset.json").string(), "--from", run.string(), "-o",
                  (run.parent_path() / "drive_beside_drive-deck").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("settled.ckpt: it is a checkpoint of the drive, not the settled packing"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(run.parent_path() / "drive_beside_drive-deck" / "deck.in"));
}

TEST_F(Reliability, InterruptedBuildResumesWithoutForce) {
  // What a killed simulation leaves: its log, checkpoints and an empty figures folder.
  const auto run = copy("interrupted");
  std::vector<fs::path> others;
  for (const auto& e : fs::directory_iterator(run))
    if (e.path().filename() != "run.log" && e.path().filename() != "checkpoints") others.push_back(e.path());
  for (const auto& o : others) fs::remove_all(o);
  fs::create_directories(run / "figures");
  ASSERT_TRUE(fs::exists(run / "checkpoints" / "drive.ckpt"));
  const auto r = run_binary({"--quiet", "build", "-p", "ci", "--set", "run.duration=3", "--set", "sampling.t_end=3", "--set",
                             "run.checkpoint_every=4000", "--set", "render.width=400", "--set", "render.height=300", "--set",
                             "render.font_size=12", "-o", run.string(), "--resume"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(run / "report.json"));
  EXPECT_NE(sfs::read_text(run / "run.log").find("resumed from"), std::string::npos);
}

TEST_F(Reliability, ReuseFieldsTakesOnlyTheSameSimulation) {
  const std::vector<std::string> ci = {"-p", "ci", "--set", "run.duration=3", "--set", "sampling.t_end=3", "--set",
                                       "run.checkpoint_every=4000"};
  const auto with = [&](std::vector<std::string> tail) {
    std::vector<std::string> a = {"simulate"};
    a.insert(a.end(), ci.begin(), ci.end());
    a.insert(a.end(), tail.begin(), tail.end());
    return a;
  };
  const auto run = copy("reuse");
  const std::string sha = sfs::sha256_file(run / "fields.h5");
  // What another revision of the tool leaves: a simulate stamp whose key this build does not make.
  json stamp = json::parse(sfs::read_text(run / ".stamps" / "simulate.json"));
  stamp["inputs"] = "made-by-another-revision";
  sfs::write_text_atomic(run / ".stamps" / "simulate.json", stamp.dump());
  // Info lines are read from run.log: CI=true (as CI sets it) keeps them off the terminal.
  const auto log_since = [&](std::size_t from) { return sfs::read_text(run / "run.log").substr(from); };
  std::size_t log_size = sfs::read_text(run / "run.log").size();
  auto r = run_binary(with({"-o", run.string(), "--reuse-fields"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(log_since(log_size).find("taken as made"), std::string::npos) << log_since(log_size);
  EXPECT_EQ(sfs::sha256_file(run / "fields.h5"), sha);
  // The stamp is now this build's: a plain simulate skips.
  log_size = sfs::read_text(run / "run.log").size();
  r = run_binary(with({"-o", run.string()}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(log_since(log_size).find("simulate: up to date"), std::string::npos) << log_since(log_size);
  // Another simulation key, or only another seed: refused, naming the key, and the file kept.
  stamp["inputs"] = "made-by-another-revision";
  sfs::write_text_atomic(run / ".stamps" / "simulate.json", stamp.dump());
  for (const std::string& set : {std::string("driving.velocity=0.3"), std::string("seed=12345")}) {
    r = run_binary(with({"--set", set, "-o", run.string(), "--reuse-fields"}));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("other simulation settings (" + set.substr(0, set.find('=')) + ")"), std::string::npos) << r.output;
    EXPECT_EQ(sfs::sha256_file(run / "fields.h5"), sha);
  }
  // A fields.h5 that is not sfsreport's own simulation (a damaged one here) is refused too.
  const auto damaged = copy("reuse-damaged");
  sfs::write_text_atomic(damaged / "fields.h5", "not HDF5");
  r = run_binary(with({"-o", damaged.string(), "--reuse-fields"}));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--reuse-fields"), std::string::npos) << r.output;
  EXPECT_EQ(sfs::read_text(damaged / "fields.h5"), "not HDF5");
  // --force means simulate again: the two together are refused.
  r = run_binary(with({"-o", run.string(), "--reuse-fields", "--force"}));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;
}

TEST_F(Reliability, FlippedBytesAreRefused) {
  const auto run = copy("flipped");
  flip_byte_in_dataset(run / "fields.h5", "/fields/stress_contact");
  auto r = run_binary({"analyze", run.string(), "--force"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("fields.h5"), std::string::npos) << r.output;
  // A checkpoint with a flipped byte: the resume refuses it.
  const fs::path ckpt = run / "checkpoints" / "drive.ckpt";
  {
    std::fstream io(ckpt, std::ios::in | std::ios::out | std::ios::binary);
    const auto mid = static_cast<std::streamoff>(fs::file_size(ckpt) / 2);
    io.seekg(mid);
    char c = 0;
    io.read(&c, 1);
    c = static_cast<char>(c ^ 1);
    io.seekp(mid);
    io.write(&c, 1);
  }
  r = run_binary({"simulate", "-p", (run / "preset.json").string(), "-o", run.string(), "--resume", "--force"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("SHA-256"), std::string::npos) << r.output;
}

TEST_F(Reliability, FolderNamesNeverReachAShell) {
  if (!sfs::on_path("xvfb-run")) GTEST_SKIP() << "xvfb-run (package xvfb) not installed";
  const auto hostile = copy("x'; touch PWNED; echo '");
  const auto r = run_binary({"render", hostile.string(), "--force"}, -1, {"SFS_OSMESA_DISABLE=1"}, dir_->path());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(dir_->path() / "PWNED"));
  EXPECT_FALSE(fs::exists("PWNED"));
  EXPECT_TRUE(fs::exists(hostile / "figures" / "map_velocity.png"));
}

TEST_F(Reliability, ManifestPathsOutsideTheFolderAreRefused) {
  for (const std::string bad : {"/etc/passwd", "../../report.json", "sub/../../x.png", ".."}) {
    const auto run = copy("manifest");
    json m = json::parse(sfs::read_text(run / "figures" / "manifest.json"));
    m["figures"].push_back({{"file", bad}, {"caption", "hostile"}, {"sha256", std::string(64, '0')}});
    sfs::write_text_atomic(run / "figures" / "manifest.json", m.dump());
    // A manifest edited since render wrote it is named as such (the fifth review's case: a
    // hand-emptied list of figures made a page without them).
    auto r = run_binary({"report", run.string(), "--force"});
    EXPECT_EQ(r.exit_code, 1) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("figures/manifest.json is not as render made it"), std::string::npos) << bad << ": " << r.output;
    // In a folder without render's stamp (copied without .stamps/), each entry is checked.
    fs::remove(run / ".stamps" / "render.json");
    r = run_binary({"report", run.string(), "--force"});
    EXPECT_EQ(r.exit_code, 1) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("not a plain file name inside figures/"), std::string::npos) << bad << ": " << r.output;
  }
  const auto emptied = copy("manifest-emptied");
  json m = json::parse(sfs::read_text(emptied / "figures" / "manifest.json"));
  m["figures"] = json::array();
  sfs::write_text_atomic(emptied / "figures" / "manifest.json", m.dump());
  const auto r = run_binary({"report", emptied.string(), "--force"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("is not as render made it"), std::string::npos) << r.output;
}

TEST_F(Reliability, UnsafeOutputFoldersAreRefused) {
  EXPECT_EQ(run_binary({"build", "-p", "ci", "-o", ""}).exit_code, 2);
  EXPECT_EQ(run_binary({"build", "-p", "ci", "-o", "/"}).exit_code, 2);
  const fs::path mine = dir_->path() / "my-own-folder";
  fs::create_directories(mine);
  sfs::write_text_atomic(mine / "index.html", "mine");
  sfs::write_text_atomic(mine / "preset.json", "{\"mine\": true}");
  const auto r = run_binary({"build", "-p", "ci", "-o", mine.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;
  EXPECT_EQ(sfs::read_text(mine / "index.html"), "mine");
  EXPECT_EQ(sfs::read_text(mine / "preset.json"), "{\"mine\": true}");
  // Another program's run.log and checkpoints/ (common names) are not an interrupted build.
  const fs::path theirs = dir_->path() / "their-training-run";
  fs::create_directories(theirs / "checkpoints");
  sfs::write_text_atomic(theirs / "run.log", "epoch 1 loss 0.3\n");
  sfs::write_text_atomic(theirs / "checkpoints" / "model.pt", "weights");
  const auto t = run_binary({"build", "-p", "ci", "-o", theirs.string(), "--resume"});
  EXPECT_EQ(t.exit_code, 2) << t.output;
  EXPECT_EQ(sfs::read_text(theirs / "run.log"), "epoch 1 loss 0.3\n");
  EXPECT_FALSE(fs::exists(theirs / "index.html"));
  // A folder of sfsreport run folders copied in as a sweep's members is accepted; one with
  // anything else beside them is not.
  const fs::path assembled = dir_->path() / "assembled";
  fs::create_directories(assembled);
  fs::rename(copy("member"), assembled / "member-1");
  EXPECT_NO_THROW(sfs::check_output_folder(assembled, sfs::FolderKind::sweep, false));
  // Only where members are expected (a sweep): not as a build's own folder, nor an ensemble's.
  EXPECT_THROW(sfs::check_output_folder(assembled, sfs::FolderKind::run, false), sfs::ConfigError);
  EXPECT_THROW(sfs::check_output_folder(assembled, sfs::FolderKind::ensemble, false), sfs::ConfigError);
  // A run folder under another name, or a link to one, is not a member.
  fs::create_directory_symlink(assembled / "member-1", assembled / "member-2");
  EXPECT_THROW(sfs::check_output_folder(assembled, sfs::FolderKind::sweep, false), sfs::ConfigError);
  fs::remove(assembled / "member-2");
  fs::rename(copy("member"), assembled / "runs-of-mine");
  EXPECT_THROW(sfs::check_output_folder(assembled, sfs::FolderKind::sweep, false), sfs::ConfigError);
  fs::remove_all(assembled / "runs-of-mine");
  fs::create_directories(assembled / "notes");
  sfs::write_text_atomic(assembled / "notes" / "todo.txt", "mine");
  EXPECT_THROW(sfs::check_output_folder(assembled, sfs::FolderKind::sweep, false), sfs::ConfigError);
}

TEST_F(Reliability, HostilePresetsGetExitTwo) {
  const std::vector<std::string> texts = {
      "[]", "{\"geometry\": []}", "{\"geometry\": {\"linear\": 5}}", "{\"analysis\": {\"tolerances\": []}}",
      "{\"a\": 1", "\xff\xfe{}", std::string(200, '[') + std::string(200, ']'), "{\"run\": {\"duration\": 1e30}}",
      "{\"geometry\": {\"box_height\": 1e12}}", "{\"description\": \"" + std::string(20000, 'x') + "\"}",
      "{\"sampling\": {\"blocks\": 0}}", "{\"notes\": [1]}", "{\"seed\": 1e300}"};
  int k = 0;
  for (const auto& t : texts) {
    const fs::path f = dir_->path() / ("hostile-" + std::to_string(k++) + ".json");
    sfs::write_text_atomic(f, t);
    const auto r = run_binary({"presets", "validate", f.string()});
    EXPECT_EQ(r.exit_code, 2) << t.substr(0, 60) << ": " << r.output;
    EXPECT_EQ(r.output.find("json.exception"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("preset"), std::string::npos) << r.output;
  }
}

TEST_F(Reliability, KilledWritersLeaveNothingBehind) {
  const auto run = copy("killed");
  sfs::write_text_atomic(run / ".fields.h5.tmp.99999", "half a file");
  sfs::write_text_atomic(run / "figures" / ".map_theta.png.tmp.12345", "half a figure");
  ASSERT_EQ(run_binary({"--quiet", "report", run.string(), "--force"}).exit_code, 0);
  EXPECT_FALSE(fs::exists(run / ".fields.h5.tmp.99999"));
  EXPECT_FALSE(fs::exists(run / "figures" / ".map_theta.png.tmp.12345"));
  // A temporary is never an output of a stamp.
  for (const auto& e : fs::directory_iterator(run / ".stamps")) {
    const auto stamp = sfs::read_text(e.path());
    EXPECT_EQ(stamp.find(".tmp."), std::string::npos) << e.path();
  }
  // An empty folder of a staging folder's name (killed before its marker was in) is the
  // tool's; an empty one of another temporary's name is a user's, and stays (the eighth
  // review's 3.5).
  for (const fs::path& f : {run / ".analyze.tmp.99998", run / ".empty.tmp.9", run / ".stamps" / ".empty.tmp.9"})
    fs::create_directories(f);
  ASSERT_EQ(run_binary({"--quiet", "report", run.string(), "--force"}).exit_code, 0);
  EXPECT_FALSE(fs::exists(run / ".analyze.tmp.99998"));
  EXPECT_TRUE(fs::is_directory(run / ".empty.tmp.9"));
  EXPECT_TRUE(fs::is_directory(run / ".stamps" / ".empty.tmp.9"));
}

TEST(ReliabilityAnalysis, NanFieldsGiveNullResultsAndFailedChecks) {
  const sfs::Preset p = sfs::test::sfs_flow_preset();
  auto f = sfs::test::sfs_flow_fields(sfs::test::SfsFlow{}, p);
  for (auto& [name, a] : f.arrays)
    if (name != "grain_samples")
      for (auto& v : a.values()) v = std::nan("");
  const auto r = sfs::analysis::analyze_fields(f, p);
  EXPECT_TRUE(r.summary.at("width_exponent").at("kappa").is_null());
  for (const auto& c : r.summary.at("checks")) {
    if (c.at("status") != "not applicable") {
      EXPECT_EQ(c.at("status"), "fail") << c.at("name");
    }
  }
}
