// `sfsreport index DIR` (issue 35, item 5) on a tree of the ci preset's folders as a group's
// runs/ holds them: a run, a sweep and an ensemble (one row each, their members not apart), a
// comparison, a run not yet reported, one whose report.json is malformed, one with a hostile
// name, and folders that are none of these (skipped and counted). index.json against its
// schema by python3-jsonschema, every value in index.html escaped and every link resolving,
// and the folders the command refuses.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "core/atomic_file.hpp"
#include "browser_probe.hpp"
#include "test_util.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using sfs::test::run_sfsreport;

const std::string short_run = " --set run.duration=3 --set sampling.t_end=3 --set render.width=400 --set render.height=300 ";
const std::string hostile = "<img src=x onerror=alert(1)> \"q\" & #frag?";

/// A percent-encoded href back to the path it names.
std::string decoded(const std::string& href) {
  std::string out;
  for (std::size_t i = 0; i < href.size(); ++i)
    if (href[i] == '%' && i + 2 < href.size()) {
      out += static_cast<char>(std::stoi(href.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += href[i];
    }
  return out;
}

/// The tree of folders, built once: ctest runs each test in a process of its own, and the
/// five builds take half a minute, so the aspects below are one test's parts.
struct Tree {
  static void build() {
    dir_ = std::make_unique<sfs::test::TempDir>();
    const fs::path runs = root();
    fs::create_directories(runs / "group");
    const auto ok = [](const sfs::test::CommandResult& r) { ASSERT_EQ(r.exit_code, 0) << r.output; };
    ok(run_sfsreport("--quiet build -p ci" + short_run + "-o " + (runs / "group" / "run-1").string()));
    ok(run_sfsreport("--quiet sweep -p ci" + short_run + "--vary driving.velocity=0.5,0.25 -o " + (runs / "sweep-a").string()));
    ok(run_sfsreport("--quiet build -p ci" + short_run + "--realisations 2 -o " + (runs / "ens").string()));
    ok(run_sfsreport("--quiet report --compare " + (runs / "group" / "run-1").string() + " " + (runs / "ens" / "realisation-1").string() +
                     " -o " + (runs / "cmp").string()));
    const auto copy = [&](const fs::path& to) { fs::copy(runs / "group" / "run-1", to, fs::copy_options::recursive); };
    copy(runs / hostile);
    copy(runs / "unfinished");
    fs::remove(runs / "unfinished" / "report.json");
    copy(runs / "malformed");
    sfs::write_text_atomic(runs / "malformed" / "report.json", R"({"format": "sfsreport-report", "schema_version": 2, "checks": 7})");
    copy(runs / ".hidden");
    fs::create_directories(runs / "empty");
    fs::create_directories(runs / "notes" / "deeper");
    sfs::write_text_atomic(runs / "notes" / "todo.txt", "mine");
    fs::create_directory_symlink(runs / "group" / "run-1", runs / "link");
    const auto r = run_sfsreport("--quiet index " + runs.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static fs::path root() { return dir_->path() / "runs"; }
  static json index() { return json::parse(sfs::read_text(root() / "index.json")); }
  static std::map<std::string, json> rows() {
    std::map<std::string, json> out;
    const json idx = index();  // kept: a range over index().at("rows") would outlive its json
    for (const auto& r : idx.at("rows")) out[r.at("path").get<std::string>()] = r;
    return out;
  }
  static std::unique_ptr<sfs::test::TempDir> dir_;
};
std::unique_ptr<sfs::test::TempDir> Tree::dir_;

fs::path root() { return Tree::root(); }
json index_json() { return Tree::index(); }
std::map<std::string, json> rows() { return Tree::rows(); }

void OneRowPerRunSweepAndEnsembleTheRestSkippedAndCounted() {
  const auto r = rows();
  std::set<std::string> paths;
  for (const auto& [p, row] : r) paths.insert(p);
  EXPECT_EQ(paths, (std::set<std::string>{"ens", "group/run-1", "malformed", "sweep-a", "unfinished", hostile})) << index_json().dump(1);
  const json idx = index_json();
  EXPECT_EQ(idx.at("counts"), json({{"run", 4}, {"sweep", 1}, {"ensemble", 1}}));
  std::map<std::string, std::string> skipped;
  for (const auto& s : idx.at("skipped").at("folders")) skipped[s.at("path")] = s.at("kind");
  EXPECT_EQ(skipped, (std::map<std::string, std::string>{
                         {"cmp", "comparison"}, {"empty", "empty"}, {"link", "link"}, {"notes", "not an sfsreport folder"}}));
  EXPECT_EQ(idx.at("skipped").at("count"), 4);
  if (!sfs::test::jsonschema_available()) return;  // python3-jsonschema missing: said by the test below
  const auto v = sfs::test::validate_json("index.schema.json", root() / "index.json");
  EXPECT_EQ(v.exit_code, 0) << v.output;
}

void ARunsRowCarriesItsReportsNumbers() {
  const json row = rows().at("group/run-1");
  const json rep = json::parse(sfs::read_text(root() / "group" / "run-1" / "report.json"));
  EXPECT_EQ(row.at("kind"), "run");
  EXPECT_EQ(row.at("state"), "reported");
  EXPECT_EQ(row.at("preset"), "ci");
  EXPECT_EQ(row.at("cell"), "linear");
  EXPECT_EQ(row.at("date"), rep.at("provenance").at("finished"));
  EXPECT_EQ(row.at("revision"), rep.at("provenance").at("git_revision"));
  EXPECT_EQ(row.at("link"), "group/run-1/index.html");
  for (const char* k : {"kappa", "alpha", "alpha_W"}) {
    const auto& we = rep.at("width_exponent");
    EXPECT_EQ(row.at(k).at("value"), we.at(k)) << k;
    EXPECT_EQ(row.at(k).at("err"), we.at(std::string(k) + "_err")) << k;
    EXPECT_EQ(row.at(k).at("sys"), we.at(std::string(k) + "_sys")) << k;
  }
  int passed = 0, run = 0;
  for (const auto& c : rep.at("checks"))
    if (c.at("status") != "not applicable") ++run, passed += c.at("status") == "pass";
  EXPECT_EQ(row.at("checks_passed"), passed);
  EXPECT_EQ(row.at("checks_run"), run);
}

void SweepsAndEnsemblesAreOneRowEachWithALink() {
  const auto r = rows();
  const json sweep = r.at("sweep-a"), ens = r.at("ens");
  EXPECT_EQ(sweep.at("kind"), "sweep");
  EXPECT_EQ(sweep.at("members"), 2);
  EXPECT_EQ(sweep.at("link"), "sweep-a/index.html");
  EXPECT_EQ(sweep.at("preset"), "ci");
  EXPECT_EQ(sweep.at("cell"), "linear");
  EXPECT_TRUE(sweep.at("kappa").at("value").is_null());  // per member, on the sweep's page
  EXPECT_EQ(ens.at("kind"), "ensemble");
  EXPECT_EQ(ens.at("members"), 2);
  EXPECT_EQ(ens.at("link"), "ens/index.html");
  const json e = json::parse(sfs::read_text(root() / "ens" / "ensemble.json"));
  EXPECT_EQ(ens.at("kappa").at("value"), e.at("ensemble").at("kappa").at("mean"));
  EXPECT_EQ(ens.at("kappa").at("err"), e.at("ensemble").at("kappa").at("sem"));
  int passed = 0, run = 0;
  for (const auto& m : e.at("realisations")) passed += m.at("checks_passed").get<int>(), run += m.at("checks_applicable").get<int>();
  EXPECT_EQ(ens.at("checks_passed"), passed);
  EXPECT_EQ(ens.at("checks_run"), run);
  for (const auto& [p, row] : r) EXPECT_EQ(p.find("member-"), std::string::npos) << p;
}

void UnfinishedAndMalformedRunsAreRowsThatSaySo() {
  const auto r = rows();
  EXPECT_EQ(r.at("unfinished").at("state"), "not reported");
  EXPECT_EQ(r.at("unfinished").at("preset"), "ci");  // from its preset.json
  EXPECT_NE(r.at("unfinished").at("reason").get<std::string>().find("no report.json"), std::string::npos);
  EXPECT_EQ(r.at("malformed").at("state"), "unreadable");
  EXPECT_NE(r.at("malformed").at("reason").get<std::string>().find("report.json"), std::string::npos);
  EXPECT_TRUE(r.at("malformed").at("kappa").at("value").is_null());
  // And on the terminal, not only in index.json (the twelfth review's RJ).
  const auto again = run_sfsreport("index " + root().string(), "env -u CI");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("warning: index: malformed: unreadable: "), std::string::npos) << again.output;
  EXPECT_NE(again.output.find(" unreadable), "), std::string::npos) << again.output;
}

void EveryValueIsEscapedAndEveryLinkResolves() {
  const std::string html = sfs::read_text(root() / "index.html");
  EXPECT_EQ(html.find("<img src=x"), std::string::npos);
  EXPECT_NE(html.find("&lt;img src=x onerror=alert(1)&gt; &quot;q&quot; &amp; #frag?"), std::string::npos);
  static const std::regex link("href=\"([^\"]*)\"");
  std::size_t links = 0;
  for (std::sregex_iterator it(html.begin(), html.end(), link), end; it != end; ++it, ++links) {
    const std::string h = (*it)[1].str();
    EXPECT_EQ(h.find_first_of(":#?\"<> &"), std::string::npos) << h;  // relative, no fragment or query
    EXPECT_TRUE(fs::is_regular_file(root() / decoded(h))) << h;
  }
  EXPECT_EQ(links, 6u);  // every row has its folder's page
  if (!sfs::test::chromium_available()) return;  // chromium missing: said by the test below
  const auto probe = sfs::test::probe_page(root() / "index.html");
  ASSERT_TRUE(probe.ran) << probe.log;
  EXPECT_TRUE(probe.console.empty()) << probe.console.front();
}

void SfsreportFoldersAreRefusedAndForeignPagesKept() {
  for (const char* own : {"group/run-1", "sweep-a", "ens", "cmp"}) {
    const auto r = run_sfsreport("index " + (root() / own).string());
    EXPECT_EQ(r.exit_code, 2) << own << ": " << r.output;
    EXPECT_NE(r.output.find("is itself a"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(root() / own / "index.json")) << own;
  }
  const auto missing = run_sfsreport("index " + (root() / "nowhere").string());
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  // A folder with a page of its own: kept unless --force; indexed again: replaced.
  const fs::path mine = Tree::dir_->path() / "mine";
  fs::create_directories(mine);
  fs::copy(root() / "group" / "run-1", mine / "run", fs::copy_options::recursive);
  sfs::write_text_atomic(mine / "index.html", "my page");
  const auto kept = run_sfsreport("index " + mine.string());
  EXPECT_EQ(kept.exit_code, 2) << kept.output;
  EXPECT_NE(kept.output.find("--force"), std::string::npos) << kept.output;
  EXPECT_EQ(sfs::read_text(mine / "index.html"), "my page");
  EXPECT_EQ(run_sfsreport("--quiet index --force " + mine.string()).exit_code, 0);
  const auto again = run_sfsreport("index " + mine.string());
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(json::parse(sfs::read_text(mine / "index.json")).at("counts").at("run"), 1);
  // An index.json edited into another shape is no longer the tool's, and the refusal says
  // where it departs (the sixth review's case named no key).
  json edited = json::parse(sfs::read_text(mine / "index.json"));
  edited["counts"]["run"] = "many";
  sfs::write_text_atomic(mine / "index.json", edited.dump());
  const auto foreign = run_sfsreport("index " + mine.string());
  EXPECT_EQ(foreign.exit_code, 2) << foreign.output;
  EXPECT_NE(foreign.output.find("key 'counts.run' (string)"), std::string::npos) << foreign.output;
}

/// The sixth review's C6, for an ensemble: its ensemble.json edited by hand (the shape kept)
/// is indexed out of date, as is one whose stamp is gone; the copy as it was is current.
void AnEnsembleSummaryEditedByHandIsIndexedOutOfDate() {
  const fs::path mine = Tree::dir_->path() / "edited-ensemble";
  fs::create_directories(mine);
  fs::copy(root() / "ens", mine / "ens", fs::copy_options::recursive);
  const auto ensemble_row = [&] {
    const auto indexed = run_sfsreport("--quiet index " + mine.string());
    EXPECT_EQ(indexed.exit_code, 0) << indexed.output;
    const json idx = json::parse(sfs::read_text(mine / "index.json"));  // kept: the rows outlive no temporary
    for (const auto& r : idx.at("rows"))
      if (r.at("path") == "ens") return r;
    ADD_FAILURE() << "no row of ens in " << sfs::read_text(mine / "index.json");
    return json::object({{"state", nullptr}, {"reason", ""}, {"kappa", {{"value", nullptr}}}});
  };
  EXPECT_EQ(ensemble_row().at("state"), "reported");
  const fs::path summary = mine / "ens" / "ensemble.json";
  const std::string text = sfs::read_text(summary);
  json e = json::parse(text);
  e["ensemble"]["kappa"]["mean"] = 2.5;
  sfs::write_text_atomic(summary, e.dump(2) + "\n");
  json row = ensemble_row();
  EXPECT_EQ(row.at("state"), "out of date") << row.dump();
  EXPECT_NE(row.at("reason").get<std::string>().find("ensemble.json has been changed since sfsreport wrote it"), std::string::npos)
      << row.dump();
  EXPECT_TRUE(row.at("kappa").at("value").is_null()) << row.dump();
  sfs::write_text_atomic(summary, text);
  fs::remove(mine / "ens" / ".stamps" / "ensemble.json");
  row = ensemble_row();
  EXPECT_EQ(row.at("state"), "out of date") << row.dump();
  EXPECT_NE(row.at("reason").get<std::string>().find("is missing or unreadable"), std::string::npos) << row.dump();
}

}  // namespace

TEST(Index, OverAGroupsRunsFolder) {
  Tree::build();
  ASSERT_TRUE(fs::is_regular_file(root() / "index.json"));
  {
    SCOPED_TRACE("OneRowPerRunSweepAndEnsembleTheRestSkippedAndCounted");
    OneRowPerRunSweepAndEnsembleTheRestSkippedAndCounted();
  }
  {
    SCOPED_TRACE("ARunsRowCarriesItsReportsNumbers");
    ARunsRowCarriesItsReportsNumbers();
  }
  {
    SCOPED_TRACE("SweepsAndEnsemblesAreOneRowEachWithALink");
    SweepsAndEnsemblesAreOneRowEachWithALink();
  }
  {
    SCOPED_TRACE("UnfinishedAndMalformedRunsAreRowsThatSaySo");
    UnfinishedAndMalformedRunsAreRowsThatSaySo();
  }
  {
    SCOPED_TRACE("EveryValueIsEscapedAndEveryLinkResolves");
    EveryValueIsEscapedAndEveryLinkResolves();
  }
  {
    SCOPED_TRACE("SfsreportFoldersAreRefusedAndForeignPagesKept");
    SfsreportFoldersAreRefusedAndForeignPagesKept();
  }
  {
    SCOPED_TRACE("AnEnsembleSummaryEditedByHandIsIndexedOutOfDate");
    AnEnsembleSummaryEditedByHandIsIndexedOutOfDate();
  }
  if (!sfs::test::jsonschema_available()) GTEST_SKIP() << "python3-jsonschema missing: index.json was not validated";
  if (!sfs::test::chromium_available()) GTEST_SKIP() << "chromium missing: index.html was not opened";
}
