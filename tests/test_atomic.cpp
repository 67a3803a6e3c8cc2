// Atomic outputs and stage stamps: a failed stage never damages earlier outputs,
// and `build` re-runs exactly the stages whose inputs changed.
#include <gtest/gtest.h>

#include <fstream>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/run_folder.hpp"
#include "core/sha256.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

TEST(AtomicFile, UncommittedWriteLeavesTargetUntouched) {
  sfs::test::TempDir dir;
  const auto target = dir / "out.txt";
  sfs::write_text_atomic(target, "good\n");
  {
    sfs::AtomicFile f(target);
    std::ofstream(f.temp_path()) << "half-writ";
    // no commit: as if the stage threw
  }
  EXPECT_EQ(sfs::read_text(target), "good\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator{}), 1);
}

TEST(AtomicFile, CommitReplaces) {
  sfs::test::TempDir dir;
  const auto target = dir / "sub" / "out.txt";
  sfs::write_text_atomic(target, "one");
  sfs::write_text_atomic(target, "two");
  EXPECT_EQ(sfs::read_text(target), "two");
}

TEST(AtomicFile, UnreadableFileIsNamed) {
  try {
    (void)sfs::read_text("/nonexistent/x.json");
    FAIL();
  } catch (const sfs::RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.json"), std::string::npos);
  }
}

TEST(Sha256, KnownDigest) {
  EXPECT_EQ(sfs::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Stamps, StageIsUpToDateUntilAnInputOrOutputChanges) {
  sfs::test::TempDir dir;
  sfs::RunFolder run(dir.path());
  run.create();
  sfs::write_text_atomic(run.fields(), "fields v1");
  sfs::write_text_atomic(run.analysis(), "analysis v1");
  sfs::StageInputs s{"analyze", {{"analysis", {{"I_cut", 4e-5}}}}, {run.fields()}, {run.analysis()}};
  EXPECT_FALSE(sfs::stage_up_to_date(run, s));
  sfs::record_stage(run, s);
  EXPECT_TRUE(sfs::stage_up_to_date(run, s));

  auto changed_preset = s;
  changed_preset.preset_part["analysis"]["I_cut"] = 8e-5;
  EXPECT_FALSE(sfs::stage_up_to_date(run, changed_preset));

  sfs::write_text_atomic(run.fields(), "fields v2");  // input content changed
  EXPECT_FALSE(sfs::stage_up_to_date(run, s));
  sfs::record_stage(run, s);
  EXPECT_TRUE(sfs::stage_up_to_date(run, s));

  sfs::write_text_atomic(run.analysis(), "tampered");  // output changed by hand
  EXPECT_FALSE(sfs::stage_up_to_date(run, s));
  sfs::record_stage(run, s);
  fs::remove(run.analysis());  // output removed
  EXPECT_FALSE(sfs::stage_up_to_date(run, s));
}

TEST(Stamps, FailingStageLeavesEarlierOutputsByteIdentical) {
  // `analyze` fails here (it is not built yet, or the fields are garbage); whatever the
  // reason, fields.h5, preset.json and an earlier analysis.h5 must be untouched.
  sfs::test::TempDir dir;
  const auto d = dir.path();
  auto r = sfs::test::run_sfsreport("presets show ci");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  sfs::write_text_atomic(d / "preset.json", r.output);
  sfs::write_text_atomic(d / "fields.h5", "not really fields");
  sfs::write_text_atomic(d / "analysis.h5", "earlier analysis");
  const auto before_fields = sfs::sha256_file(d / "fields.h5");
  const auto before_analysis = sfs::sha256_file(d / "analysis.h5");
  const auto before_preset = sfs::sha256_file(d / "preset.json");
  r = sfs::test::run_sfsreport("analyze -q " + d.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(sfs::sha256_file(d / "fields.h5"), before_fields);
  EXPECT_EQ(sfs::sha256_file(d / "analysis.h5"), before_analysis);
  EXPECT_EQ(sfs::sha256_file(d / "preset.json"), before_preset);
}
