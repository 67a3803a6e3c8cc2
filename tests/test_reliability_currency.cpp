// Reliability of readers (README, "Reliability"): a report.json that no longer describes the
// files beside it (fields.h5, analysis.h5 or a figure replaced since) is not compared, summed
// into a sweep or an ensemble, or indexed as the folder's numbers; nor is a sweep's summary
// whose members were re-reported since.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "core/atomic_file.hpp"
#include "reliability_fixture.hpp"
#include "test_util.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using sfs::test::Reliability;
using sfs::test::run_binary;

/// The index row of `path` (relative to the indexed root) in ROOT/index.json.
json index_row(const fs::path& root, const std::string& path) {
  const json index = json::parse(sfs::read_text(root / "index.json"));
  for (const auto& r : index.at("rows"))
    if (r.at("path") == path) return r;
  return json();
}

}  // namespace

TEST_F(Reliability, AReportThatNoLongerDescribesItsFolderIsNotReadAsCurrent) {
  const fs::path root = dir_->path() / "currency";
  fs::create_directories(root);
  const fs::path partner = root / "partner";
  fs::rename(copy("partner"), partner);

  // Each way a stage replaces what report.json was made from, without the report: the
  // review's (new fields under the old report), and others of the kind.
  struct Case {
    std::string name;
    std::vector<std::string> command;  ///< after the folder
    std::string changed;               ///< the file the refusal names
  };
  const std::vector<Case> cases = {
      {"new-fields", {"simulate", "--force", "--set", "seed=8"}, "fields.h5"},
      {"new-analysis", {"analyze", "--set", "analysis.I_cut=6e-5"}, "analysis.h5"},
      {"new-figures", {"render", "--set", "render.width=420"}, "figures/"},
  };
  for (const auto& c : cases) {
    const fs::path run = root / c.name;
    fs::rename(copy(c.name), run);
    std::vector<std::string> argv = {"--quiet", c.command.front(), run.string()};
    argv.insert(argv.end(), c.command.begin() + 1, c.command.end());
    if (c.name == "new-fields")  // the small ci preset's simulation keys, with the new seed
      argv = sfs::test::with_small_ci("simulate", {"-o", run.string(), "--force", "--set", "seed=8"});
    ASSERT_EQ(run_binary(argv).exit_code, 0) << c.name << ": " << sfs::read_text(run / "run.log");

    const fs::path out = root / ("compare-" + c.name);
    auto r = run_binary({"--quiet", "report", "--compare", run.string(), partner.string(), "-o", out.string()});
    EXPECT_EQ(r.exit_code, 1) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find("report.json is out of date: " + c.changed), std::string::npos) << c.name << ": " << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.name;
    // The other side as well.
    r = run_binary({"--quiet", "report", "--compare", partner.string(), run.string(), "-o", out.string()});
    EXPECT_EQ(r.exit_code, 1) << c.name << ": " << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
  // A figure removed by hand, and one edited by hand.
  const fs::path hand = root / "hand-edited";
  fs::rename(copy("hand-edited"), hand);
  const json listed = json::parse(sfs::read_text(hand / "report.json")).at("figures");
  ASSERT_GE(listed.size(), 2u);
  fs::remove(hand / listed.at(0).at("path").get<std::string>());
  sfs::write_text_atomic(hand / listed.at(1).at("path").get<std::string>(), "not the figure");

  // The sixth review's: a number edited in report.json (its hash is in the report's stamp),
  // and a data file the report lists replaced.
  const fs::path forged = root / "forged-number";
  fs::rename(copy("forged-number"), forged);
  json forged_report = json::parse(sfs::read_text(forged / "report.json"));
  forged_report["width_exponent"]["kappa"] = 123.456;
  sfs::write_text_atomic(forged / "report.json", forged_report.dump(2) + "\n");
  // The same number edited, and the stamp that records report.json's hash removed, or made
  // unreadable: a report of this revision without its stamp cannot be shown current.
  std::vector<fs::path> unstamped;
  for (const std::string how : {"stamp-removed", "stamp-unreadable"}) {
    const fs::path run = root / ("forged-" + how);
    fs::rename(copy("forged-" + how), run);
    sfs::write_text_atomic(run / "report.json", forged_report.dump(2) + "\n");
    if (how == "stamp-removed") fs::remove(run / ".stamps" / "report.json");
    else sfs::write_text_atomic(run / ".stamps" / "report.json", "{\"outputs\": [");
    unstamped.push_back(run);
  }
  const fs::path data = root / "new-data-file";
  fs::rename(copy("new-data-file"), data);
  const json data_files = json::parse(sfs::read_text(data / "report.json")).at("data_files");
  ASSERT_FALSE(data_files.empty());
  sfs::write_text_atomic(data / data_files.at(0).at("path").get<std::string>(), "another snapshot");
  for (const auto& [run, said] : std::vector<std::pair<fs::path, std::string>>{
           {forged, "report.json has been changed since `sfsreport report` wrote it"},
           {data, data_files.at(0).at("path").get<std::string>() + " has changed"},
           {unstamped.at(0), "its stamp .stamps/report.json, which records the hash of report.json, is missing"},
           {unstamped.at(1), "its stamp .stamps/report.json, which records the hash of report.json, is missing or unreadable"}}) {
    const fs::path out = root / "compare-forged";
    const auto r = run_binary({"--quiet", "report", "--compare", run.string(), partner.string(), "-o", out.string()});
    EXPECT_EQ(r.exit_code, 1) << run << ": " << r.output;
    EXPECT_NE(r.output.find(said), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
  }

  // The index shows each of them out of date, with what changed, and not their numbers.
  ASSERT_EQ(run_binary({"--quiet", "index", root.string()}).exit_code, 0);
  for (const auto& [path, changed] : std::vector<std::pair<std::string, std::string>>{
           {"new-fields", "fields.h5 has changed"}, {"new-analysis", "analysis.h5 has changed"},
           {"new-figures", "figures/"}, {"hand-edited", "is missing"}, {"forged-number", "report.json has been changed"},
           {"new-data-file", "has changed"}, {"forged-stamp-removed", "is missing or unreadable"},
           {"forged-stamp-unreadable", "is missing or unreadable"}}) {
    const json row = index_row(root, path);
    ASSERT_TRUE(row.is_object()) << path;
    EXPECT_EQ(row.at("state"), "out of date") << path;
    EXPECT_NE(row.at("reason").get<std::string>().find(changed), std::string::npos) << path << ": " << row.dump();
    EXPECT_TRUE(row.at("kappa").at("value").is_null()) << path;
    EXPECT_TRUE(row.at("checks_passed").is_null()) << path;
  }
  EXPECT_EQ(index_row(root, "partner").at("state"), "reported");
  // Each with the remedy that folder takes (the tenth review's F13: "run `sfsreport report`"
  // for edited figures, which report refuses).
  for (const auto& [path, remedy] : std::vector<std::pair<std::string, std::string>>{
           {"new-fields", "run `sfsreport analyze DIR`, `sfsreport render DIR`, then `sfsreport report DIR`"},
           {"new-analysis", "run `sfsreport render DIR`, then `sfsreport report DIR`"},
           {"new-figures", "run `sfsreport render DIR --force`, then `sfsreport report DIR`"},
           {"forged-number", "run `sfsreport report DIR`"}})
    EXPECT_NE(index_row(root, path).at("reason").get<std::string>().find(remedy), std::string::npos) << path << ": " << index_row(root, path).dump();
  // The remedy named for the edited figures makes the folder current.
  ASSERT_EQ(run_binary({"--quiet", "render", (root / "new-figures").string(), "--force"}).exit_code, 0);
  ASSERT_EQ(run_binary({"--quiet", "report", (root / "new-figures").string()}).exit_code, 0);
  ASSERT_EQ(run_binary({"--quiet", "index", root.string()}).exit_code, 0);
  EXPECT_EQ(index_row(root, "new-figures").at("state"), "reported") << index_row(root, "new-figures").dump();

  // Its figures drawn again and `report` make a folder current again, and then it compares.
  ASSERT_EQ(run_binary({"--quiet", "render", (root / "new-analysis").string()}).exit_code, 0);
  ASSERT_EQ(run_binary({"--quiet", "report", (root / "new-analysis").string()}).exit_code, 0);
  const auto r = run_binary({"--quiet", "report", "--compare", (root / "new-analysis").string(), partner.string(), "-o",
                             (root / "compare-current").string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST_F(Reliability, ASweepWhoseMembersWereReReportedIsNotIndexedAsCurrent) {
  const fs::path root = dir_->path() / "sweep-currency";
  const fs::path sweep = root / "sweep";
  fs::create_directories(sweep);
  fs::rename(copy("sweep-member"), sweep / "member-1");
  // A one-member sweep over the shared run's own seed: its fields are taken as they are.
  auto r = run_binary(sfs::test::with_small_ci("sweep", {"-o", sweep.string(), "--vary", "seed=7", "--reuse-fields"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_EQ(run_binary({"--quiet", "index", root.string()}).exit_code, 0);
  EXPECT_EQ(index_row(root, "sweep").at("state"), "reported") << index_row(root, "sweep").dump();

  // The sixth review's C6: sweep.json edited by hand (its shape kept), its page edited, its
  // stamp removed or made unreadable: each indexed out of date, naming what changed.
  const fs::path summary_file = sweep / "sweep.json", page = sweep / "index.html", stamp = sweep / ".stamps" / "sweep.json";
  const std::string summary_text = sfs::read_text(summary_file), page_text = sfs::read_text(page),
                    stamp_text = sfs::read_text(stamp);
  json edited = json::parse(summary_text);
  edited["preset_name"] = "not-the-preset";
  struct Tamper {
    std::string name;
    fs::path file;
    std::string text, said;
  };
  for (const auto& t : std::vector<Tamper>{
           {"summary edited", summary_file, edited.dump(2) + "\n", "sweep.json has been changed since sfsreport wrote it"},
           {"page edited", page, page_text + "<!-- edited -->", "index.html has been changed since sfsreport wrote it"},
           {"stamp unreadable", stamp, "[]", "its stamp .stamps/sweep.json, which records the hash of sweep.json, is missing"}}) {
    sfs::write_text_atomic(t.file, t.text);
    ASSERT_EQ(run_binary({"--quiet", "index", root.string()}).exit_code, 0);
    const json row = index_row(root, "sweep");
    EXPECT_EQ(row.at("state"), "out of date") << t.name << ": " << row.dump();
    EXPECT_NE(row.value("reason", json("")).dump().find(t.said), std::string::npos) << t.name << ": " << row.dump();
    EXPECT_TRUE(row.at("checks_passed").is_null()) << t.name;
    sfs::write_text_atomic(summary_file, summary_text), sfs::write_text_atomic(page, page_text), sfs::write_text_atomic(stamp, stamp_text);
  }
  // The seventh review's C6.1 and C6.2: one of the sweep's own figures replaced, or removed.
  const fs::path figure = sweep / "figures" / "sweep_width.png";
  ASSERT_TRUE(fs::is_regular_file(figure));
  const std::string figure_bytes = sfs::read_text(figure);
  for (const bool remove : {false, true}) {
    if (remove) fs::remove(figure);
    else sfs::write_text_atomic(figure, "another picture");
    ASSERT_EQ(run_binary({"--quiet", "index", root.string()}).exit_code, 0);
    const json row = index_row(root, "sweep");
    EXPECT_EQ(row.at("state"), "out of date") << remove << ": " << row.dump();
    EXPECT_NE(row.at("reason").get<std::string>().find("figures/sweep_width.png"), std::string::npos) << row.dump();
    sfs::write_text_atomic(figure, figure_bytes);
  }
  fs::remove(stamp);
  ASSERT_EQ(run_binary({"--quiet", "index", root.string()}).exit_code, 0);
  EXPECT_EQ(index_row(root, "sweep").at("state"), "out of date") << index_row(root, "sweep").dump();
  sfs::write_text_atomic(stamp, stamp_text);
  ASSERT_EQ(run_binary({"--quiet", "index", root.string()}).exit_code, 0);
  EXPECT_EQ(index_row(root, "sweep").at("state"), "reported") << index_row(root, "sweep").dump();

  // The member analysed and reported again with another I_cut: the sweep's rows are its old numbers.
  const fs::path member = sweep / "member-1";
  ASSERT_EQ(run_binary({"--quiet", "analyze", member.string(), "--set", "analysis.I_cut=6e-5"}).exit_code, 0);
  ASSERT_EQ(run_binary({"--quiet", "index", root.string()}).exit_code, 0);
  json row = index_row(root, "sweep");
  EXPECT_EQ(row.at("state"), "out of date") << row.dump();
  EXPECT_NE(row.at("reason").get<std::string>().find("member-1: analysis.h5 has changed"), std::string::npos) << row.dump();
  ASSERT_EQ(run_binary({"--quiet", "render", member.string()}).exit_code, 0);
  ASSERT_EQ(run_binary({"--quiet", "report", member.string()}).exit_code, 0);
  ASSERT_EQ(run_binary({"--quiet", "index", root.string()}).exit_code, 0);
  row = index_row(root, "sweep");
  EXPECT_EQ(row.at("state"), "out of date") << row.dump();
  EXPECT_NE(row.at("reason").get<std::string>().find("member-1's report.json has changed since"), std::string::npos) << row.dump();

  // A sweep.json of another shape is shown unreadable, with the key named.
  json summary = json::parse(sfs::read_text(sweep / "sweep.json"));
  summary["members"][0]["values"] = 5;
  sfs::write_text_atomic(sweep / "sweep.json", summary.dump());
  ASSERT_EQ(run_binary({"--quiet", "index", root.string()}).exit_code, 0);
  row = index_row(root, "sweep");
  EXPECT_EQ(row.at("state"), "unreadable") << row.dump();
  EXPECT_NE(row.at("reason").get<std::string>().find("key 'members[0].values' (number)"), std::string::npos) << row.dump();
}

// The sixteenth review's 26: analysis.json edited by hand (another I_cut), and render and
// report said "up to date" beside it; a stage that reads the analysis now refuses a set that
// is not as analyze made it, named, and changes nothing. Of my own: analysis.json removed, and
// analysis.h5 grown by a byte.
TEST_F(Reliability, RenderAndReportRefuseAnAnalysisEditedSinceAnalyzeMadeIt) {
  const fs::path root = dir_->path() / "edited-analysis", run = root / "run", partner = root / "partner";
  fs::create_directories(root);
  fs::rename(copy("edited-analysis-run"), run);
  fs::rename(copy("edited-analysis-partner"), partner);
  const std::string json_text = sfs::read_text(run / "analysis.json");
  const auto refused = [&](const std::string& name, const std::string& why) {
    auto before = sfs::test::file_hashes(run);
    for (const char* command : {"render", "report"}) {
      const auto r = run_binary({"--quiet", command, run.string()});
      EXPECT_EQ(r.exit_code, 1) << why << ", " << command << ": " << r.output;
      EXPECT_NE(r.output.find((run / name).string()), std::string::npos) << why << ", " << command << ": " << r.output;
      EXPECT_NE(r.output.find("is not as analyze made it"), std::string::npos) << why << ", " << command << ": " << r.output;
    }
    auto after = sfs::test::file_hashes(run);
    for (const char* made : {"run.log", ".lock"}) after.erase(made), before.erase(made);  // (the refusal logged, the lock taken)
    for (const auto& [file, hash] : after) EXPECT_TRUE(before.count(file)) << why << ": " << file << " is new";
    for (const auto& [file, hash] : before) EXPECT_EQ(after[file], hash) << why << ": " << file;
  };
  json edited = json::parse(json_text);
  edited["provenance"]["edited_by_hand"] = true;
  sfs::write_text_atomic(run / "analysis.json", edited.dump(2));
  refused("analysis.json", "analysis.json edited");
  // Nor is its report read as current by what reads reports: a comparison, and the index,
  // which names what changed and the remedy.
  const auto compared = run_binary({"--quiet", "report", "--compare", run.string(), partner.string(), "-o", (root / "cmp").string()});
  EXPECT_EQ(compared.exit_code, 1) << compared.output;
  EXPECT_NE(compared.output.find("analysis.json has been changed since `sfsreport analyze` wrote it"), std::string::npos) << compared.output;
  // With the remedy that folder takes (the seventeenth review's 23: it named `report`, which refuses).
  EXPECT_NE(compared.output.find("run `sfsreport analyze " + run.string() + " --force`"), std::string::npos) << compared.output;
  EXPECT_FALSE(fs::exists(root / "cmp"));
  ASSERT_EQ(run_binary({"--quiet", "index", root.string()}).exit_code, 0);
  const json row = index_row(root, "run");
  ASSERT_TRUE(row.is_object());
  EXPECT_EQ(row.at("state"), "out of date") << row.dump();
  EXPECT_NE(row.at("reason").get<std::string>().find("run `sfsreport analyze DIR --force`"), std::string::npos) << row.dump();
  EXPECT_EQ(index_row(root, "partner").at("state"), "reported");
  fs::remove(run / "analysis.json");
  refused("analysis.json", "analysis.json removed");
  sfs::write_text_atomic(run / "analysis.json", json_text);
  const std::string h5 = sfs::read_text(run / "analysis.h5");
  sfs::write_text_atomic(run / "analysis.h5", h5 + std::string(1, '\0'));
  refused("analysis.h5", "analysis.h5 grown by a byte");
  sfs::write_text_atomic(run / "analysis.h5", h5);
  // As analyze made them, report runs (up to date here); after analyze --force, render and report.
  const auto as_made = run_binary({"--quiet", "report", run.string()});
  EXPECT_EQ(as_made.exit_code, 0) << as_made.output;
  sfs::write_text_atomic(run / "analysis.json", edited.dump(2));
  EXPECT_EQ(run_binary({"--quiet", "analyze", run.string(), "--force"}).exit_code, 0);
  for (const char* command : {"render", "report"}) {
    const auto r = run_binary({"--quiet", command, run.string()});
    EXPECT_EQ(r.exit_code, 0) << command << ": " << r.output;
  }
}

// The seventeenth review's 66: a run whose preset.json cannot be read (a number past a double,
// or not JSON) was up to date to build, and its report current to report --compare and index,
// where analyze, render and report refused it. Every one of them refuses it now, named.
TEST_F(Reliability, ARunWhosePresetCannotBeReadIsNeitherUpToDateNorCurrent) {
  const fs::path root = dir_->path() / "unreadable-preset";
  fs::create_directories(root);
  const fs::path partner = root / "partner";
  fs::rename(copy("unreadable-partner"), partner);
  const std::string good = sfs::read_text(partner / "preset.json");
  std::vector<std::pair<std::string, std::string>> presets = {{"past-a-double", good}, {"not-json", "{garbage"}};
  const auto at = presets[0].second.find("\"seed\": ");
  ASSERT_NE(at, std::string::npos);
  presets[0].second.replace(at, presets[0].second.find(',', at) - at, "\"seed\": 1e999");
  presets.push_back({"not-an-object", "[1, 2]"});  // of my own
  for (const auto& [name, text] : presets) {
    const fs::path run = root / name;
    fs::rename(copy("unreadable-" + name), run);
    sfs::write_text_atomic(run / "preset.json", text);
    const auto built = run_binary(sfs::test::with_small_ci("build", {"-o", run.string()}));
    EXPECT_EQ(built.exit_code, 2) << name << ": " << built.output;
    EXPECT_NE(built.output.find((run / "preset.json").string() + " cannot be read"), std::string::npos) << name << ": " << built.output;
    EXPECT_EQ(sfs::read_text(run / "preset.json"), text) << name;
    const auto compared = run_binary({"--quiet", "report", "--compare", run.string(), partner.string(), "-o", (root / "cmp").string()});
    EXPECT_EQ(compared.exit_code, 1) << name << ": " << compared.output;
    EXPECT_NE(compared.output.find("preset.json cannot be read as a preset"), std::string::npos) << name << ": " << compared.output;
    EXPECT_FALSE(fs::exists(root / "cmp"));
  }
  ASSERT_EQ(run_binary({"--quiet", "index", root.string()}).exit_code, 0);
  for (const auto& [name, text] : presets) {
    const json row = index_row(root, name);
    ASSERT_TRUE(row.is_object()) << name;
    EXPECT_EQ(row.at("state"), "out of date") << name << ": " << row.dump();
    EXPECT_NE(row.at("reason").get<std::string>().find("restore preset.json"), std::string::npos) << name << ": " << row.dump();
  }
  EXPECT_EQ(index_row(root, "partner").at("state"), "reported");
}
