// The report stage end to end on a small synthetic run folder (tests/sfs_flow_fixture.hpp:
// an erf flow with W ~ z^0.4 and SFS-form stresses with kappa = 1.6), analysed and
// rendered by the real stages: report.json against its JSON Schema (validated by
// Debian's python3-jsonschema, not by our code), completeness, escaping of hostile text,
// headless Chromium loading index.html, and `report --compare`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <regex>
#include <set>

#include "analysis/analyze.hpp"
#include "analysis/resampling.hpp"
#include "browser_probe.hpp"
#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/fields.hpp"
#include "core/prose_numbers.hpp"
#include "core/run_folder.hpp"
#include "core/sha256.hpp"
#include "render/offscreen_window.hpp"
#include "render/render_stage.hpp"
#include "report/compare_report.hpp"
#include "report/run_report.hpp"
#include "sfs_flow_fixture.hpp"
#include "test_util.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using sfs::test::TempDir;


using sfs::test::jsonschema_available;

/// Validates FILE against SCHEMA with the independent validator; returns its exit code.
int validate(const std::string& schema, const fs::path& file) { return sfs::test::validate_json(schema, file).exit_code; }

sfs::Preset small_preset(double velocity = 0.5) {
  auto p = sfs::test::sfs_flow_preset();
  p.name = "synthetic";
  p.description = "synthetic SFS flow for the report tests";
  p.driving.velocity = velocity;
  p.render.width = 400, p.render.height = 300, p.render.font_size = 12;
  return p;
}

/// A run folder as simulate would leave it (fields.h5 with a run block in its
/// provenance), then analysed, rendered and reported by the real stages.
void make_run_from_fields(const fs::path& dir, const sfs::Preset& p, sfs::Fields f) {
  if (!sfs::render::OffscreenWindow::glx_backend()) ::unsetenv("DISPLAY");
  sfs::RunFolder run(dir);
  run.create();
  sfs::write_text_atomic(run.preset(), p.to_json().dump(2));
  f.provenance = {{"tool", "sfsreport"}, {"engine", "synthetic fields (tests/sfs_flow_fixture.hpp)"}, {"seed", p.seed},
                  {"started", "2026-01-01T00:00:00Z"},
                  {"run", {{"grains", 1000}, {"wall_grains", 100}, {"settle_steps", 10}, {"settle_time", 1.0},
                           {"drive_steps", 20}, {"drive_time", 2.0}, {"wall_seconds", 0.5},
                           {"grain_steps_per_second", 60000.0}, {"resumed", false}}}};
  sfs::write_fields(run.fields(), f);
  sfs::analysis::analyze_stage(p, run, run.dir());
  (void)sfs::render::render_stage(p, run, run.figures());
  sfs::report::report_stage(p, run, run.dir());
  // Stamped as `sfsreport report` stamps it (app/stages.cpp): readers check report.json
  // against its stamp (report/report_currency.hpp).
  sfs::record_stage(run, {"report", p.to_json(), {}, {run.report_json(), run.index_html()}});
}

void make_run(const fs::path& dir, const sfs::Preset& p, const sfs::test::SfsFlow& flow) {
  auto f = sfs::test::sfs_flow_fields(flow, p);
  f.t_start = p.sampling.t_start, f.t_end = p.sampling.t_end;
  make_run_from_fields(dir, p, std::move(f));
}

class Report : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    make_run(dir_->path(), small_preset(), sfs::test::SfsFlow{});
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static sfs::RunFolder run() { return sfs::RunFolder(dir_->path()); }
  static json report() { return json::parse(sfs::read_text(run().report_json())); }
  /// A private copy of the run folder, for tests that change it.
  static void copy_to(const fs::path& to) { fs::copy(dir_->path(), to, fs::copy_options::recursive); }
  static std::unique_ptr<TempDir> dir_;
};
std::unique_ptr<TempDir> Report::dir_;

TEST_F(Report, JsonValidatesAgainstItsSchema) {
  if (!jsonschema_available()) GTEST_SKIP() << "python3-jsonschema missing (scripts/install-deps.sh installs it)";
  EXPECT_EQ(validate("report.schema.json", run().report_json()), 0);
}

TEST_F(Report, SchemaRejectsAReportWithAMissingOrMalformedField) {
  if (!jsonschema_available()) GTEST_SKIP() << "python3-jsonschema missing (scripts/install-deps.sh installs it)";
  TempDir tmp;
  const auto write_mutated = [&](const std::function<void(json&)>& change) {
    json r = report();
    change(r);
    const fs::path p = tmp / "report.json";
    sfs::write_text_atomic(p, r.dump());
    return validate("report.schema.json", p);
  };
  EXPECT_EQ(write_mutated([](json& r) { r.erase("figures"); }), 1);
  EXPECT_EQ(write_mutated([](json& r) { r["figures"][0]["sha256"] = "not-a-hash"; }), 1);
  EXPECT_EQ(write_mutated([](json& r) { r["checks"][0]["pass"] = "yes"; }), 1);
  EXPECT_EQ(write_mutated([](json& r) { r["checks"][0]["status"] = "maybe"; }), 1);
  EXPECT_EQ(write_mutated([](json& r) { r["width_exponent"].erase("kappa_sys"); }), 1);
  EXPECT_EQ(write_mutated([](json& r) { r["paper_comparison"][0]["verdict"] = "maybe"; }), 1);
  EXPECT_EQ(write_mutated([](json& r) { r["schema_version"] = 1; }), 1);
  EXPECT_EQ(write_mutated([](json& r) { r["unexpected"] = 1; }), 1);
}

TEST_F(Report, IsCompleteAndPointsOnlyAtFilesThatExist) {
  const json r = report();
  const json manifest = json::parse(sfs::read_text(run().figures() / "manifest.json"));
  ASSERT_EQ(r.at("figures").size(), manifest.at("figures").size());
  EXPECT_GE(r.at("figures").size(), 15u);
  const std::string html = sfs::read_text(run().index_html());
  for (const auto& f : r.at("figures")) {
    const fs::path p = run().dir() / f.at("path").get<std::string>();
    ASSERT_TRUE(fs::exists(p)) << p;
    EXPECT_EQ(sfs::sha256_file(p), f.at("sha256")) << p;
    // The Fig. 3 composite holds three maps side by side.
    EXPECT_EQ(f.at("width"), f.at("path").get<std::string>().find("fig3_maps") != std::string::npos ? 1200 : 400) << f.at("path");
    EXPECT_NE(html.find("src=\"" + f.at("path").get<std::string>() + "\""), std::string::npos) << f.at("path");
  }
  for (const auto& d : r.at("data_files")) EXPECT_TRUE(fs::exists(run().dir() / d.at("path").get<std::string>()));
  ASSERT_GE(r.at("checks").size(), 6u);
  for (const auto& c : r.at("checks")) {
    EXPECT_TRUE(c.at("value").is_number()) << c.at("name");
    EXPECT_TRUE(c.at("tolerance").is_number()) << c.at("name");
    EXPECT_NE(html.find(c.at("name").get<std::string>()), std::string::npos) << c.at("name");
    // The alpha = alpha_W check says what it could have detected, in report.json and the page.
    if (c.at("name") == "alpha_matches_alpha_W") {
      ASSERT_TRUE(c.at("smallest_detectable_difference").is_number()) << c.dump();
      EXPECT_NE(html.find("the smallest difference it could detect is"), std::string::npos);
    }
  }
  // The comparison with the paper comes before the figures; the departures before both.
  const auto departures = html.find("Departures from the paper"), comparison = html.find("Comparison with the paper"),
             figures = html.find("<h2>Figures</h2>"), fits = html.find("Fits of"), params = html.find("Run parameters"),
             prov = html.find("<h2>Provenance</h2>");
  ASSERT_NE(departures, std::string::npos);
  EXPECT_LT(departures, comparison);
  EXPECT_LT(comparison, figures);
  EXPECT_LT(figures, fits);
  EXPECT_LT(fits, params);
  EXPECT_LT(params, prov);
  // Self-contained: nothing on the page is fetched from elsewhere.
  for (const char* remote : {"src=\"http", "href=\"http", "src=\"//", "href=\"//", "url(http", "@import"})
    EXPECT_EQ(html.find(remote), std::string::npos) << remote;
  // Provenance names the libraries and the seed.
  const auto& prov_j = r.at("provenance");
  EXPECT_EQ(prov_j.at("vtk_version").get<std::string>().substr(0, 3), "9.1");
  EXPECT_FALSE(prov_j.at("hdf5_version").get<std::string>().empty());
  EXPECT_EQ(prov_j.at("seeds").at("preset"), small_preset().seed);
  EXPECT_EQ(r.at("run").at("steps"), 30);
  EXPECT_EQ(r.at("run").at("grains"), 1000);
}

TEST_F(Report, CarriesTheSyntheticFlowsKnownExponents) {
  // The fixture's flow has alpha_W = 0.4 and mu = mu0 (1 - kappa theta^2/2) with kappa = 1.6.
  const json r = report();
  const auto& we = r.at("width_exponent");
  EXPECT_NEAR(we.at("alpha_W").get<double>(), 0.4, 0.03);
  // kappa carries the O(h^2) bias of central differences on the 0.9 d grid (measured in
  // tests/test_analyze.cpp, CurvatureConvergesWithTheGrid): within 20 %.
  EXPECT_NEAR(we.at("kappa").get<double>(), 1.6, 0.32);
  bool found = false;
  for (const auto& row : r.at("paper_comparison"))
    if (row.at("symbol") == "α_W (W ∝ z^α_W)") {
      found = true;
      EXPECT_EQ(row.at("ours"), we.at("alpha_W"));
      EXPECT_EQ(row.at("verdict"), "agrees");  // 0.4 lies in the paper's 0.25-0.4
    }
  EXPECT_TRUE(found);
  // The quick-derived preset is soft and fast: the report must say so.
  std::set<std::string> keys;
  for (const auto& d : r.at("departures")) keys.insert(d.at("key").get<std::string>());
  for (const char* k : {"material.kn", "integration.dt", "driving.velocity", "geometry.linear.width_x"})
    EXPECT_TRUE(keys.count(k)) << k;
}

TEST_F(Report, HostileTextFromThePresetAndTheManifestIsEscaped) {
  TempDir tmp;
  copy_to(tmp / "run");
  sfs::RunFolder r(tmp / "run");
  auto p = small_preset();
  p.name = "<b>bold</b>";
  p.description = "<script>document.title='owned'</script><img src=x onerror=\"console.error('xss')\"> & \"q\" 'a'";
  // Text that comes from a file: a caption in the figure manifest.
  json m = json::parse(sfs::read_text(r.figures() / "manifest.json"));
  m["figures"][0]["caption"] = "</figcaption><script>console.error('caption')</script>";
  sfs::write_text_atomic(r.figures() / "manifest.json", m.dump());
  sfs::report::report_stage(p, r, r.dir());
  if (jsonschema_available()) {
    EXPECT_EQ(validate("report.schema.json", r.report_json()), 0);
  }
  const std::string html = sfs::read_text(r.index_html());
  EXPECT_EQ(html.find("<script>"), std::string::npos);
  EXPECT_EQ(html.find("<img src=x"), std::string::npos);
  EXPECT_EQ(html.find("<b>bold"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;document.title="), std::string::npos);
  EXPECT_NE(html.find("&lt;/figcaption&gt;&lt;script&gt;"), std::string::npos);
  EXPECT_NE(html.find("&amp; &quot;q&quot; &apos;a&apos;"), std::string::npos);
  if (!sfs::test::chromium_available()) GTEST_SKIP() << "chromium missing (scripts/install-deps.sh installs it)";
  const auto probe = sfs::test::probe_page(r.index_html());
  ASSERT_TRUE(probe.ran) << probe.log;
  EXPECT_TRUE(probe.console.empty()) << probe.console.front();
  EXPECT_TRUE(probe.broken.empty()) << probe.broken.front();
}

TEST_F(Report, PresetNotesQuoteTheRunsValuesOrAreLeftOutSayingWhy) {
  TempDir tmp;
  copy_to(tmp / "run");
  sfs::RunFolder r(tmp / "run");
  auto p = small_preset();
  p.notes = {"The zone is I > {analysis.I_cut}.", "Derived for I_cut = {analysis.I_cut=0.5}: a stale derivation.",
             "Side walls: {geometry.side_walls=" + p.geometry.side_walls + "}."};
  sfs::report::report_stage(p, r, r.dir());
  const json notes = json::parse(sfs::read_text(r.report_json())).at("notes");
  const std::string all = notes.dump();
  EXPECT_NE(all.find("The zone is I > " + sfs::prose::format_setting(p.analysis.I_cut) + "."), std::string::npos) << all;
  EXPECT_NE(all.find("Side walls: " + p.geometry.side_walls + "."), std::string::npos) << all;
  EXPECT_EQ(all.find("stale derivation"), std::string::npos) << all;
  EXPECT_NE(all.find("1 of the preset's notes was left out: written for analysis.I_cut = 0.5 (this run: " +
                     sfs::prose::format_setting(p.analysis.I_cut) + ")"),
            std::string::npos)
      << all;
  EXPECT_EQ(all.find("{analysis"), std::string::npos) << all;
  const std::string html = sfs::read_text(r.index_html());
  EXPECT_NE(html.find("The zone is I &gt; " + sfs::prose::format_setting(p.analysis.I_cut) + "."), std::string::npos);
}

TEST(ReportProse, NumbersInItCarryNoUnroundedDigits) {
  // Notes, warnings, checks' reasons, the comparison's comments and the departures' effects:
  // every number is rounded to its error or to three significant digits, or is a setting as
  // written; none carries std::to_string's six decimals ("18.800000", "0.395836"). The run's
  // zone grows for 4 of its 10 blocks, whose times have no short decimal form (a third of t0
  // late), so that the time axis warns, quoting times and autocorrelations.
  const auto p = small_preset();
  sfs::test::SfsFlow s;
  s.blocks = 10;
  auto f = sfs::test::growing_zone_fields(s, p, 4);
  for (auto& b : f.blocks) b.t_start += 1.0 / 3.0, b.t_end += 1.0 / 3.0;
  f = sfs::analysis::window_from(f, f.blocks.front().t_start, "test");
  TempDir tmp;
  make_run_from_fields(tmp / "run", p, std::move(f));
  const json r = json::parse(sfs::read_text(sfs::RunFolder(tmp / "run").report_json()));
  ASSERT_FALSE(r.at("time_axis").at("warnings").empty());
  std::vector<std::string> prose;
  for (const auto& n : r.at("notes")) prose.push_back(n);
  for (const auto& w : r.at("time_axis").at("warnings")) prose.push_back(w);
  for (const auto& c : r.at("checks"))
    if (c.contains("reason") && c.at("reason").is_string()) prose.push_back(c.at("reason"));
  for (const auto& c : r.at("paper_comparison")) prose.push_back(c.at("comment"));
  for (const auto& d : r.at("departures")) prose.push_back(d.at("effect"));
  ASSERT_GT(prose.size(), 10u);
  static const std::regex number("[0-9]+\\.[0-9]+");
  std::size_t numbers = 0;
  for (const auto& text : prose)
    for (std::sregex_iterator it(text.begin(), text.end(), number), end; it != end; ++it, ++numbers) {
      std::string digits = it->str();
      digits.erase(std::remove(digits.begin(), digits.end(), '.'), digits.end());
      digits.erase(0, digits.find_first_not_of('0'));
      EXPECT_LT(digits.size(), 6u) << it->str() << " in: " << text;
    }
  EXPECT_GT(numbers, 5u);
}

TEST(ReportProse, TheNotesSayWhetherTheDataResolveADriftOfMuWithHeight) {
  // mu_eff drifting by 0.004 per d at fixed theta, in noise, is named as a drift the data
  // resolve, with kappa at fixed height; the same flow without the drift is not.
  const auto p = small_preset();
  const auto note_of = [&](double slope, const std::string& name) {
    sfs::test::SfsFlow s;
    s.blocks = 10, s.mu_noise = 0.005, s.seed = 11, s.mu_height_slope = slope;
    TempDir tmp;
    make_run(tmp / name, p, s);
    const json r = json::parse(sfs::read_text(sfs::RunFolder(tmp / name).report_json()));
    for (const auto& n : r.at("notes"))
      if (n.get<std::string>().starts_with("At fixed θ, μ_eff drifts with height")) return n.get<std::string>();
    return std::string();
  };
  const std::string drift = note_of(-0.004, "drift"), none = note_of(0.0, "none");
  EXPECT_NE(drift.find("(a drift the data resolve)"), std::string::npos) << drift;
  EXPECT_NE(drift.find("with the drift fitted beside it, κ = "), std::string::npos) << drift;
  EXPECT_NE(none.find("(no drift the data resolve)"), std::string::npos) << none;
}

TEST_F(Report, AMissingFigureStopsTheReportAndLeavesTheOldOneIntact) {
  TempDir tmp;
  copy_to(tmp / "run");
  sfs::RunFolder r(tmp / "run");
  const std::string before_json = sfs::read_text(r.report_json()), before_html = sfs::read_text(r.index_html());
  fs::remove(r.figures() / "ratio_s23_vs_theta.png");
  try {
    sfs::report::report_stage(small_preset(), r, r.dir());
    FAIL() << "no error for a missing figure";
  } catch (const sfs::RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("ratio_s23_vs_theta.png"), std::string::npos) << e.what();
  }
  EXPECT_EQ(sfs::read_text(r.report_json()), before_json);
  EXPECT_EQ(sfs::read_text(r.index_html()), before_html);
  fs::remove(r.figures() / "manifest.json");
  EXPECT_THROW(sfs::report::report_stage(small_preset(), r, r.dir()), sfs::RuntimeError);
}

TEST_F(Report, OpensInHeadlessChromiumWithEveryImageAndNoConsoleError) {
  if (!sfs::test::chromium_available()) GTEST_SKIP() << "chromium missing (scripts/install-deps.sh installs it)";
  const auto probe = sfs::test::probe_page(run().index_html());
  ASSERT_TRUE(probe.ran) << probe.log;
  EXPECT_EQ(probe.images, static_cast<int>(report().at("figures").size()));
  EXPECT_TRUE(probe.broken.empty()) << probe.broken.front();
  EXPECT_TRUE(probe.errors.empty()) << probe.errors.front();
  EXPECT_TRUE(probe.console.empty()) << probe.console.front();
}

TEST_F(Report, ChromiumProbeCatchesAWrongFigureLink) {
  if (!sfs::test::chromium_available()) GTEST_SKIP() << "chromium missing (scripts/install-deps.sh installs it)";
  TempDir tmp;
  copy_to(tmp / "run");
  sfs::RunFolder r(tmp / "run");
  fs::rename(r.figures() / "ratio_s11_vs_theta.png", r.figures() / "moved.png");
  const auto probe = sfs::test::probe_page(r.index_html());
  ASSERT_TRUE(probe.ran) << probe.log;
  ASSERT_EQ(probe.broken.size(), 1u);
  EXPECT_EQ(probe.broken[0], "figures/ratio_s11_vs_theta.png");
  EXPECT_FALSE(probe.errors.empty());
}

TEST_F(Report, CommandLineMakesTheReportAndRejectsBadUse) {
  TempDir tmp;
  copy_to(tmp / "run");
  fs::remove(tmp / "run" / "report.json");
  auto res = sfs::test::run_sfsreport("report " + (tmp / "run").string() + " --force -q");
  EXPECT_EQ(res.exit_code, 0) << res.output;
  EXPECT_TRUE(fs::exists(tmp / "run" / "report.json"));
  if (jsonschema_available()) {
    EXPECT_EQ(validate("report.schema.json", tmp / "run" / "report.json"), 0);
  }
  res = sfs::test::run_sfsreport("report -q");
  EXPECT_EQ(res.exit_code, 2);
  EXPECT_NE(res.output.find("give a run folder"), std::string::npos) << res.output;
  res = sfs::test::run_sfsreport("report --compare " + (tmp / "run").string() + " " + (tmp / "nowhere").string() + " -o " +
                                 (tmp / "cmp").string());
  EXPECT_EQ(res.exit_code, 1);
  EXPECT_NE(res.output.find("nowhere/report.json is missing"), std::string::npos) << res.output;
  EXPECT_FALSE(fs::exists(tmp / "cmp"));
}

TEST(ReportCompare, TwoDrivingRatesSideBySideWithTheirDifferences) {
  TempDir tmp;
  // Run B: a different driving rate and a different width exponent in its flow.
  sfs::test::SfsFlow fb;
  fb.alpha = 0.3;
  make_run(tmp / "a", small_preset(0.5), sfs::test::SfsFlow{});
  make_run(tmp / "b", small_preset(0.25), fb);
  (void)sfs::report::compare_stage(tmp / "a", tmp / "b", tmp / "cmp");
  const json c = json::parse(sfs::read_text(tmp / "cmp" / "compare.json"));
  if (jsonschema_available()) {
    EXPECT_EQ(validate("compare.schema.json", tmp / "cmp" / "compare.json"), 0);
    EXPECT_EQ(validate("report.schema.json", tmp / "a" / "report.json"), 0);
    EXPECT_EQ(validate("report.schema.json", tmp / "b" / "report.json"), 0);
  }
  bool velocity_listed = false;
  for (const auto& d : c.at("preset_differences")) velocity_listed |= d.at("key") == "driving.velocity";
  EXPECT_TRUE(velocity_listed);
  const json ra = json::parse(sfs::read_text(tmp / "a" / "report.json"));
  const json rb = json::parse(sfs::read_text(tmp / "b" / "report.json"));
  bool alpha_w_seen = false;
  for (const auto& d : c.at("differences")) {
    if (d.at("symbol") != "α_W") continue;
    alpha_w_seen = true;
    const double a = ra.at("width_exponent").at("alpha_W"), b = rb.at("width_exponent").at("alpha_W");
    const double ea = ra.at("width_exponent").at("alpha_W_err"), eb = rb.at("width_exponent").at("alpha_W_err");
    EXPECT_DOUBLE_EQ(d.at("difference").get<double>(), b - a);
    EXPECT_DOUBLE_EQ(d.at("difference_err").get<double>(), std::hypot(ea, eb));
    EXPECT_NEAR(b - a, -0.1, 0.04);
    EXPECT_EQ(d.at("verdict"), "different");
  }
  EXPECT_TRUE(alpha_w_seen);
  EXPECT_GE(c.at("figures").size(), 15u);
  for (const auto& f : c.at("figures")) {
    for (const char* side : {"a", "b"}) {
      EXPECT_TRUE(fs::exists(tmp / "cmp" / f.at(side).at("path").get<std::string>()));
    }
  }
  if (!sfs::test::chromium_available()) GTEST_SKIP() << "chromium missing (scripts/install-deps.sh installs it)";
  const auto probe = sfs::test::probe_page(tmp / "cmp" / "index.html");
  ASSERT_TRUE(probe.ran) << probe.log;
  EXPECT_EQ(probe.images, 2 * static_cast<int>(c.at("figures").size()));
  EXPECT_TRUE(probe.broken.empty()) << probe.broken.front();
  EXPECT_TRUE(probe.console.empty()) << probe.console.front();
}

TEST(ReportCompare, RefusesAFolderWithoutAReport) {
  TempDir tmp;
  fs::create_directories(tmp / "a");
  try {
    (void)sfs::report::build_comparison(tmp / "a", tmp / "a");
    FAIL();
  } catch (const sfs::RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("report.json is missing"), std::string::npos);
  }
}

}  // namespace

namespace {

// The LAMMPS back end through the whole pipeline: the ci preset exported unsettled (the
// deck pours, settles and drives it in lmp), imported, analysed, rendered and reported
// by the same stages as an engine run, and the report validates.
TEST(ReportFromLammps, CiPresetRunInLammpsGivesACompleteReport) {
  if (std::system("command -v lmp >/dev/null 2>&1") != 0) GTEST_SKIP() << "lmp (Debian package lammps) not installed";
  TempDir tmp;
  const fs::path run = tmp / "lmp";
  auto r = sfs::test::run_sfsreport("lammps export -q -p ci -o " + run.string() + " --set render.width=400 --set render.height=300 --set render.font_size=12");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_EQ(std::system(("cd '" + run.string() + "' && lmp -in deck.in -log log.lammps -screen none").c_str()), 0)
      << "lmp failed; see " << (run / "log.lammps");
  r = sfs::test::run_sfsreport("lammps import -q " + run.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string imported = sfs::sha256_file(run / "fields.h5");
  fs::copy(run, tmp / "other-seed", fs::copy_options::recursive);
  // `build` (the README's way after an import) takes LAMMPS's run as the folder's simulation,
  // as `analyze`, `render` and `report` would: it simulated over it with the engine before.
  const std::string same = " --set render.width=400 --set render.height=300 --set render.font_size=12";
  r = sfs::test::run_sfsreport("build -q -p ci -o " + run.string() + same);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(sfs::sha256_file(run / "fields.h5"), imported);
  // With other simulation keys it is refused, naming them, and the imported run is kept; the
  // engine simulates over it only when told (--force).
  r = sfs::test::run_sfsreport("build -q -p ci -o " + (tmp / "other-seed").string() + same + " --set seed=99");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("run of other simulation settings (seed)"), std::string::npos) << r.output;
  EXPECT_EQ(sfs::sha256_file(tmp / "other-seed" / "fields.h5"), imported);
  const json rep = json::parse(sfs::read_text(run / "report.json"));
  EXPECT_EQ(rep.at("run").at("engine").get<std::string>().rfind("LAMMPS", 0), 0u);
  EXPECT_EQ(rep.at("run").at("grains"), 500);
  EXPECT_TRUE(rep.at("run").at("settle_steps").is_number());  // from LAMMPS's fix halt
  EXPECT_GT(rep.at("run").at("samples").get<int>(), 10);
  if (jsonschema_available()) {
    EXPECT_EQ(validate("report.schema.json", run / "report.json"), 0);
  }
}

}  // namespace

TEST(ReportChecks, ShearZoneRoomIsMeasuredFromTheZonesCentreToTheNearerWallOrAxis) {
  const auto zone = [](double centre, double width, double span) {
    return nlohmann::json{{"centre_mid", centre}, {"width_mid", width}, {"span_10_90", span}};
  };
  // Linear, 40 d wide: 20 d from the split to a wall; a zone 3 d off centre has 17 d.
  auto lin = sfs::parse_preset({{"geometry", {{"type", "linear"}, {"linear", {{"width_x", 40.0}}}}}});
  EXPECT_EQ(sfs::report::shear_zone_check(zone(0.0, 9.0, 16.0), lin).at("status"), "pass");
  const auto off = sfs::report::shear_zone_check(zone(-3.0, 9.0, 16.0), lin);
  EXPECT_EQ(off.at("status"), "fail");
  EXPECT_NE(off.at("reason").get<std::string>().find("17"), std::string::npos) << off.at("reason");
  EXPECT_EQ(sfs::report::shear_zone_check(zone(0.0, 0.5, 1.0), lin).at("status"), "fail");  // a slip plane
  // Cylinder, R_s 12 d, R_o 16 d: a zone at the split has 4 d to the wall. One that moved in to
  // r = 5.8 d (the reproduction preset's measured zone, W = 8.9 d) has 10.2 d to the wall but
  // only 5.8 d to the axis, which cuts the profile off as well.
  auto cyl = sfs::parse_preset(
      {{"geometry", {{"type", "cylindrical"}, {"cylindrical", {{"split_radius", 12.0}, {"outer_radius", 16.0}}}}}});
  EXPECT_EQ(sfs::report::shear_zone_check(zone(12.0, 1.9, 3.5), cyl).at("status"), "pass");
  EXPECT_EQ(sfs::report::shear_zone_check(zone(12.0, 2.1, 3.8), cyl).at("status"), "fail");
  const auto moved = sfs::report::shear_zone_check(zone(5.8, 8.9, 16.1), cyl);
  EXPECT_EQ(moved.at("status"), "fail");
  EXPECT_NE(moved.at("reason").get<std::string>().find("5.8"), std::string::npos) << moved.at("reason");
  EXPECT_EQ(sfs::report::shear_zone_check(zone(8.0, 3.9, 7.0), cyl).at("status"), "pass");
  EXPECT_EQ(sfs::report::shear_zone_check(zone(5.8, 3.0, 5.4), cyl).at("status"), "fail");
  // A centre outside the cell, or no fitted width: fails, saying so.
  const auto outside = sfs::report::shear_zone_check(zone(-1.2, 3.0, 5.4), cyl);
  EXPECT_EQ(outside.at("status"), "fail");
  EXPECT_NE(outside.at("reason").get<std::string>().find("outside the cell"), std::string::npos) << outside.at("reason");
  auto no_width = zone(0.0, 3.0, 5.4);
  no_width["width_mid"] = nullptr;
  EXPECT_EQ(sfs::report::shear_zone_check(no_width, lin).at("status"), "fail");
}

// A run that overrides a bundled preset says so beside the preset's notes, whose prose
// quotes the bundled values (the linear preset's note quotes its I_cut).
TEST(ReportNotes, ARunThatChangesABundledPresetNamesEachChangedKey) {
  using sfs::load_preset_json;
  using sfs::parse_preset;
  const auto bundled = parse_preset(load_preset_json("linear", {}));
  EXPECT_EQ(sfs::report::changes_from_bundled_note(bundled), "");

  const auto slow = parse_preset(load_preset_json("linear", {"driving.velocity=0.05", "analysis.I_cut=3.43e-4"}));
  const std::string note = sfs::report::changes_from_bundled_note(slow);
  EXPECT_NE(note.find("bundled preset 'linear'"), std::string::npos) << note;
  EXPECT_NE(note.find("driving.velocity = 0.05 (bundled: 0.15)"), std::string::npos) << note;
  EXPECT_NE(note.find("analysis.I_cut = 0.000343 (bundled: 0.00103)"), std::string::npos) << note;
  EXPECT_EQ(note.find("sampling"), std::string::npos) << note;  // unchanged keys are not listed
  // Realisations differ by their seed, which no prose quotes: no note.
  EXPECT_EQ(sfs::report::changes_from_bundled_note(parse_preset(load_preset_json("linear", {"seed=7"}))), "");

  auto renamed = load_preset_json("linear", {"driving.velocity=0.05"});
  renamed["name"] = "my-linear";  // not a bundled name: nothing to compare with
  EXPECT_EQ(sfs::report::changes_from_bundled_note(parse_preset(renamed)), "");
}
