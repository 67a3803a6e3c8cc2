// `build --realisations N`: N run folders of one preset differing only in their seed, built
// by child processes side by side, and the ensemble report (ensemble.json against its JSON
// Schema, index.html linking every realisation's report). Caching works per realisation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/atomic_file.hpp"
#include "test_util.hpp"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;

}  // namespace

TEST(Ensemble, RealisationsOfOnePresetGiveAnEnsembleReport) {
  sfs::test::TempDir dir;
  const auto out = dir / "ens";
  const std::string args = "--quiet build -p ci --set run.duration=3 --set sampling.t_end=3 -o " + out.string() +
                           " --realisations 3 --jobs 2";
  const auto r = sfs::test::run_sfsreport(args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json e = json::parse(sfs::read_text(out / "ensemble.json"));
  ASSERT_EQ(e.at("realisations").size(), 3u);
  const json preset = json::parse(sfs::read_text(out / "preset.json"));
  for (int i = 0; i < 3; ++i) {
    const auto& row = e.at("realisations")[static_cast<std::size_t>(i)];
    EXPECT_EQ(row.at("seed").get<std::uint64_t>(), preset.at("seed").get<std::uint64_t>() + static_cast<std::uint64_t>(i));
    const fs::path folder = out / row.at("folder").get<std::string>();
    EXPECT_TRUE(fs::exists(folder / "report.json")) << folder;
    const json p = json::parse(sfs::read_text(folder / "preset.json"));
    EXPECT_EQ(p.at("seed"), row.at("seed"));
  }
  // W(z) height by height (the fidelity issue): at each height of the realisations' reports,
  // their mean, standard deviation and median error, recomputed here from the three reports.
  std::vector<json> reports;
  for (int i = 1; i <= 3; ++i) reports.push_back(json::parse(sfs::read_text(out / ("realisation-" + std::to_string(i)) / "report.json")));
  const json& profile = e.at("width_profile");
  ASSERT_EQ(profile.size(), reports.front().at("width_profile").size());
  ASSERT_FALSE(profile.empty());
  std::size_t checked = 0;
  for (std::size_t h = 0; h < profile.size(); ++h) {
    std::vector<double> w, err;
    for (const auto& report : reports) {
      const json& at = report.at("width_profile")[h];
      EXPECT_NEAR(at.at("z").get<double>(), profile[h].at("z").get<double>(), 0.005);
      if (at.at("W").is_number()) w.push_back(at.at("W"));
      if (at.at("W_err").is_number()) err.push_back(at.at("W_err"));
    }
    ASSERT_EQ(profile[h].at("n").get<std::size_t>(), w.size()) << h;
    if (w.size() < 3 || err.size() != 3) continue;
    const double mean = (w[0] + w[1] + w[2]) / 3.0;
    const double sd = std::sqrt(((w[0] - mean) * (w[0] - mean) + (w[1] - mean) * (w[1] - mean) + (w[2] - mean) * (w[2] - mean)) / 2.0);
    std::sort(err.begin(), err.end());
    EXPECT_NEAR(profile[h].at("mean").get<double>(), mean, 1e-12 * std::abs(mean)) << h;
    EXPECT_NEAR(profile[h].at("sd").get<double>(), sd, 1e-9 * sd + 1e-15) << h;
    EXPECT_DOUBLE_EQ(profile[h].at("median_block_error").get<double>(), err[1]) << h;
    EXPECT_NEAR(profile[h].at("block_error_over_sd").get<double>(), err[1] / sd, 1e-9 * err[1] / sd) << h;
    ++checked;
  }
  EXPECT_GT(checked, 0u);
  EXPECT_EQ(e.at("error_model").at("width_heights").get<std::size_t>(), profile.size());
  // The κ-precision issue's item 3: each quantity's mean with its systematic error, the mean
  // of the realisations' budgets (not divided by √N), and the total error in quadrature.
  std::size_t combined = 0;
  for (const char* q : {"kappa", "alpha", "alpha_W", "alpha_minus_alpha_W"}) {
    const json& s = e.at("ensemble").at(q);
    std::vector<double> sys;
    for (const auto& row : e.at("realisations"))
      if (row.at(std::string(q) + "_sys").is_number()) sys.push_back(row.at(std::string(q) + "_sys"));
    if (sys.empty() || !s.at("sem").is_number()) continue;
    double mean = 0;
    for (double x : sys) mean += x / static_cast<double>(sys.size());
    EXPECT_NEAR(s.at("sys").get<double>(), mean, 1e-12 * mean + 1e-15) << q;
    EXPECT_NEAR(s.at("total_error").get<double>(), std::hypot(s.at("sem").get<double>(), mean), 1e-12) << q;
    ++combined;
  }
  EXPECT_GT(combined, 0u);
  const std::string html = sfs::read_text(out / "index.html");
  EXPECT_NE(html.find("realisation-2/index.html"), std::string::npos);
  EXPECT_NE(html.find("W(z), height by height"), std::string::npos);
  EXPECT_NE(html.find("mean ± standard error ± systematic"), std::string::npos);
  if (sfs::test::jsonschema_available()) {
    const auto v = sfs::test::validate_json("ensemble.schema.json", out / "ensemble.json");
    EXPECT_EQ(v.exit_code, 0) << v.output;
  }
  // A user's file in the ensemble's .member-presets/ (the realisations' presets) is refused,
  // kept (the tenth review's U12).
  sfs::write_text_atomic(out / ".member-presets" / "mine.json", "{}");
  const auto refused = sfs::test::run_sfsreport(args + " --force");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("mine.json' is not a file sfsreport made"), std::string::npos) << refused.output;
  EXPECT_EQ(sfs::read_text(out / ".member-presets" / "mine.json"), "{}");
  fs::remove(out / ".member-presets" / "mine.json");
  // Built again: every realisation is up to date and skips its stages.
  const auto again = sfs::test::run_sfsreport(args);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  const std::string log = sfs::read_text(out / "realisation-1" / "run.log");
  EXPECT_NE(log.find("simulate: up to date, skipped"), std::string::npos);
}

TEST(Ensemble, AFailedRealisationFailsTheBuildNamingIt) {
  sfs::test::TempDir dir;
  // A time step too large for the contacts: every realisation's simulate fails at validation.
  const auto r = sfs::test::run_sfsreport("--quiet build -p ci --set material.kn=2e7 -o " + (dir / "ens").string() +
                                          " --realisations 2");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("integration.dt"), std::string::npos) << r.output;
}
