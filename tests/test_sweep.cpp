// `sfsreport sweep`: the machinery on the ci preset with two members (driving rates), the
// sweep report validated against its JSON Schema and opened in headless Chromium like the
// run report (every image decodes, no resource or console error).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <nlohmann/json.hpp>

#include "app/sweep.hpp"
#include "browser_probe.hpp"
#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/preset.hpp"
#include "test_util.hpp"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
}  // namespace

TEST(Sweep, VaryParsesValuesAsJsonAndKeepsBracketsTogether) {
  const auto v = sfs::app::parse_variation("analysis.I_cut_scan=[1e-5,2e-5],[3e-5]");
  EXPECT_EQ(v.key, "analysis.I_cut_scan");
  ASSERT_EQ(v.values.size(), 2u);
  EXPECT_EQ(v.values[0], json::parse("[1e-5,2e-5]"));
  const auto w = sfs::app::parse_variation("geometry.cylindrical.rotating=disc,outer");
  EXPECT_EQ(w.values[1], "outer");
  EXPECT_THROW((void)sfs::app::parse_variation("driving.velocity"), sfs::ConfigError);
  EXPECT_THROW((void)sfs::app::parse_variation("driving.velocity=0.5,,0.2"), sfs::ConfigError);
}

// --same-strain: the hand-made 3x run of the linear preset (V = 0.45 against 0.15:
// 140 t0, window 70-140, every 333 steps, I_cut x 3) is what the rule gives, to the digit.
TEST(Sweep, SameStrainScalesTimesAsOneOverTheRateAndICutAsTheRate) {
  const json base = sfs::parse_preset(sfs::load_preset_json("linear", {})).to_json();
  auto member_at = [&](double v) {
    json m = base;
    m["driving"]["velocity"] = v;
    return sfs::app::at_equal_strain(base, m);
  };
  const json fast = member_at(0.45);
  EXPECT_EQ(fast["run"]["duration"].get<double>(), 140.0);
  EXPECT_EQ(fast["sampling"]["t_start"].get<double>(), 70.0);
  EXPECT_EQ(fast["sampling"]["t_end"].get<double>(), 140.0);
  EXPECT_EQ(fast["sampling"]["every"].get<int>(), 333);
  EXPECT_EQ(fast["analysis"]["I_cut"].get<double>(), 0.00309);
  EXPECT_EQ(fast["analysis"]["I_cut_scan"], json({0.00078, 0.00156, 0.00309, 0.0063, 0.0123}));
  const json slow = member_at(0.05);
  EXPECT_EQ(slow["run"]["duration"].get<double>(), 1260.0);
  EXPECT_EQ(slow["sampling"]["t_start"].get<double>(), 630.0);
  EXPECT_EQ(slow["sampling"]["every"].get<int>(), 3000);
  EXPECT_NEAR(slow["analysis"]["I_cut"].get<double>(), 1.03e-3 / 3, 1e-15);
  // Displacement V t is the same for every member.
  for (const json& m : {fast, slow, member_at(0.15)})
    EXPECT_NEAR(m["driving"]["velocity"].get<double>() * m["run"]["duration"].get<double>(), 63.0, 1e-9);
  EXPECT_EQ(member_at(0.15), base);
  // A trimmed analysis window scales with the times it trims.
  json trimmed = base;
  trimmed["analysis"]["window_start"] = 252.0;
  json trimmed_slow = trimmed;
  trimmed_slow["driving"]["velocity"] = 0.05;
  EXPECT_EQ(sfs::app::at_equal_strain(trimmed, trimmed_slow)["analysis"]["window_start"].get<double>(), 756.0);
  // Other keys are left alone.
  EXPECT_EQ(fast["geometry"], base["geometry"]);
  EXPECT_EQ(fast["run"]["checkpoint_every"], base["run"]["checkpoint_every"]);

  // A member that also sets a scaled key is refused, naming it.
  json clash = base;
  clash["driving"]["velocity"] = 0.45;
  clash["run"]["duration"] = 100.0;
  try {
    (void)sfs::app::at_equal_strain(base, clash);
    FAIL() << "a member setting run.duration was accepted";
  } catch (const sfs::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("run.duration"), std::string::npos) << e.what();
  }

  // The rate key the cell does not use is refused, naming the one it does.
  json idle = base;
  idle["driving"]["omega"] = 0.5;
  try {
    (void)sfs::app::at_equal_strain(base, idle);
    FAIL() << "--same-strain accepted driving.omega on a linear cell";
  } catch (const sfs::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("driving.velocity"), std::string::npos) << e.what();
  }
  // A reversed drive runs to the same displacement.
  EXPECT_EQ(member_at(-0.45)["run"]["duration"].get<double>(), 140.0);

  // The cylinder's rate is its angular velocity.
  const json cyl = sfs::parse_preset(sfs::load_preset_json("cylindrical", {})).to_json();
  json turning = cyl;
  turning["driving"]["omega"] = 3 * cyl["driving"]["omega"].get<double>();
  const json c3 = sfs::app::at_equal_strain(cyl, turning);
  EXPECT_NEAR(c3["run"]["duration"].get<double>(), cyl["run"]["duration"].get<double>() / 3, 1e-9);
}

TEST(Sweep, TwoMembersOfTheCiPresetGiveAValidSweepReport) {
  sfs::test::TempDir dir;
  const auto out = dir / "sweep";
  const auto r = sfs::test::run_sfsreport("--quiet sweep -p ci --set run.duration=3 --set sampling.t_end=3 --set render.width=500 "
                                          "--set render.height=400 --set render.font_size=12 --vary driving.velocity=0.5,0.25 -o " +
                                          out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json s = json::parse(sfs::read_text(out / "sweep.json"));
  ASSERT_EQ(s.at("members").size(), 2u);
  EXPECT_EQ(s.at("members")[1].at("values").at("driving.velocity"), 0.25);
  const json p2 = json::parse(sfs::read_text(out / "member-2" / "preset.json"));
  EXPECT_EQ(p2.at("driving").at("velocity"), 0.25);
  EXPECT_FALSE(s.at("crossover").at("statement").get<std::string>().empty());
  // W(z) is compared against the slower member, recomputed here from the two members'
  // report.json width profiles.
  EXPECT_EQ(s.at("width_collapse").at("reference"), 2);
  const auto& self = s.at("members")[1].at("width_against_reference");
  EXPECT_TRUE(self.at("equal").get<bool>());
  const json slow = json::parse(sfs::read_text(out / "member-2" / "report.json"));
  const json quick = json::parse(sfs::read_text(out / "member-1" / "report.json"));
  int compared = 0, within = 0;
  double worst = 0.0;
  for (const auto& hs : slow.at("width_profile"))
    for (const auto& hq : quick.at("width_profile"))
      if (hs.at("z") == hq.at("z") && hs.at("W").is_number() && hq.at("W").is_number()) {
        const double rel = std::fabs(hq.at("W").get<double>() / hs.at("W").get<double>() - 1.0);
        ++compared, within += rel <= 0.05, worst = std::max(worst, rel);
      }
  const auto& fast = s.at("members")[0].at("width_against_reference");
  ASSERT_GT(compared, 0);
  EXPECT_EQ(fast.at("compared").get<int>(), compared);
  EXPECT_EQ(fast.at("within").get<int>(), within);
  EXPECT_NEAR(fast.at("max_relative_difference").get<double>(), worst, 1e-12);
  // mu_eff(0) against the reference, from the members' own reports.
  const auto& shift = s.at("members")[0].at("mu_eff_at_theta_0_shift");
  const auto& m_slow = slow.at("mu_eff");
  const auto& m_fast = quick.at("mu_eff");
  if (m_slow.at("at_theta_0").is_number() && m_fast.at("at_theta_0").is_number() && m_slow.at("at_theta_0_err").is_number() &&
      m_fast.at("at_theta_0_err").is_number()) {
    const double d = m_fast.at("at_theta_0").get<double>() - m_slow.at("at_theta_0").get<double>();
    const double e = std::hypot(m_fast.at("at_theta_0_err").get<double>(), m_slow.at("at_theta_0_err").get<double>());
    EXPECT_NEAR(shift.at("value").get<double>(), d, 1e-12);
    EXPECT_NEAR(shift.at("err").get<double>(), e, 1e-12);
    EXPECT_EQ(shift.at("beyond_two_errors").get<bool>(), std::fabs(d) > 2 * e);
    const std::string st = s.at("mu_eff_at_theta_0_shift").at("statement");
    EXPECT_NE(st.find(std::fabs(d) > 2 * e ? "first at driving.velocity = 0.5" : "equals the reference"), std::string::npos) << st;
  } else {
    EXPECT_NE(s.at("mu_eff_at_theta_0_shift").at("statement").get<std::string>().find("unknown"), std::string::npos);
  }
  EXPECT_TRUE(s.at("members")[1].at("mu_eff_at_theta_0_shift").at("err").is_null());
  if (sfs::test::jsonschema_available()) {
    const auto v = sfs::test::validate_json("sweep.schema.json", out / "sweep.json");
    EXPECT_EQ(v.exit_code, 0) << v.output;
  }
  if (!sfs::test::chromium_available()) GTEST_SKIP() << "chromium missing (scripts/install-deps.sh installs it)";
  const auto probe = sfs::test::probe_page(out / "index.html");
  ASSERT_TRUE(probe.ran) << probe.log;
  EXPECT_EQ(probe.images, static_cast<int>(s.at("figures").size()));
  EXPECT_TRUE(probe.broken.empty()) << probe.broken.front();
  EXPECT_TRUE(probe.errors.empty()) << probe.errors.front();
  EXPECT_TRUE(probe.console.empty()) << probe.console.front();
}

// --same-strain end to end: the faster member runs half as long, sweep.json lists the
// scaled keys as varied (each member's values) and still validates.
TEST(Sweep, SameStrainMembersRunToTheSameDisplacementAndTheReportSaysSo) {
  sfs::test::TempDir dir;
  const auto out = dir / "sweep";
  const auto r = sfs::test::run_sfsreport("--quiet sweep -p ci --set run.duration=3 --set sampling.t_end=3 --set render.width=500 "
                                          "--set render.height=400 --set render.font_size=12 --vary driving.velocity=0.5,1.0 "
                                          "--same-strain -o " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json p2 = json::parse(sfs::read_text(out / "member-2" / "preset.json"));
  EXPECT_EQ(p2.at("run").at("duration").get<double>(), 1.5);
  EXPECT_EQ(p2.at("sampling").at("t_start").get<double>(), 1.0);
  EXPECT_EQ(p2.at("sampling").at("every").get<int>(), 100);
  EXPECT_EQ(p2.at("analysis").at("I_cut").get<double>(), 8e-05);
  const json s = json::parse(sfs::read_text(out / "sweep.json"));
  std::set<std::string> varied;
  for (const auto& v : s.at("varied")) varied.insert(v.at("key").get<std::string>());
  for (const char* k : {"driving.velocity", "run.duration", "sampling.t_start", "sampling.t_end", "sampling.every",
                        "analysis.I_cut", "analysis.I_cut_scan"})
    EXPECT_TRUE(varied.count(k)) << k;
  EXPECT_EQ(s.at("crossover").at("key"), "driving.velocity");
  EXPECT_EQ(s.at("members")[1].at("values").at("run.duration").get<double>(), 1.5);
  if (sfs::test::jsonschema_available()) {
    const auto v = sfs::test::validate_json("sweep.schema.json", out / "sweep.json");
    EXPECT_EQ(v.exit_code, 0) << v.output;
  }
}
