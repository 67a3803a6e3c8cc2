// Every preset validation rule with a good and a bad case; overrides; CLI exit codes.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/json_text.hpp"
#include "core/preset.hpp"
#include "sim/cell_geometry.hpp"
#include "sim/preset_checks.hpp"
#include "test_util.hpp"

using nlohmann::json;
using sfs::ConfigError;

namespace {

json ci_json() { return sfs::load_preset_json(std::string(SFS_SOURCE_DIR) + "/presets/ci.json", {}); }

/// Validates a preset; returns the error text ("" if valid).
std::string refusal(const json& j) {
  try {
    (void)sfs::sim::validated_preset(j);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

/// Applies one override to the ci preset and validates it; returns the error text ("" if valid).
std::string verdict(const std::string& assignment) {
  auto j = ci_json();
  try {
    sfs::apply_override(j, assignment);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return refusal(j);
}

}  // namespace

TEST(Preset, BundledPresetsAreValid) {
  const auto names = sfs::bundled_presets();
  for (const auto* required : {"quick", "ci", "linear-paper", "cylindrical-paper"})
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  for (const auto& n : names) EXPECT_NO_THROW((void)sfs::sim::validated_preset(sfs::load_preset_json(n, {}))) << n;
}

TEST(Preset, DefaultsAreThePapers) {
  const sfs::Preset p = sfs::parse_preset(json::object());
  EXPECT_DOUBLE_EQ(p.material.kn, 2.0e5);
  EXPECT_DOUBLE_EQ(p.material.kt_over_kn, 2.0 / 7.0);
  EXPECT_DOUBLE_EQ(p.material.gamma_n, 50.0);
  EXPECT_DOUBLE_EQ(p.material.gamma_t, 0.0);
  EXPECT_DOUBLE_EQ(p.material.friction, 0.5);
  EXPECT_DOUBLE_EQ(p.integration.dt, 1.0e-4);
  EXPECT_DOUBLE_EQ(p.sampling.bin, 0.9);
  EXPECT_DOUBLE_EQ(p.analysis.I_cut, 4.0e-5);
  EXPECT_NEAR(p.grain_mass(1.0), 1.0, 1e-15);
}

TEST(Preset, RoundTripThroughEffectiveJson) {
  const auto p = sfs::sim::validated_preset(ci_json());
  const auto j = p.to_json();
  const auto q = sfs::parse_preset(j);
  EXPECT_EQ(q.to_json(), j);
}

struct RuleCase {
  const char* good;
  const char* bad;
  const char* key_in_message;
  const char* rule_in_message;
};

class PresetRule : public ::testing::TestWithParam<RuleCase> {};

TEST_P(PresetRule, GoodPassesBadIsRejectedWithKeyValueAndRule) {
  const auto& c = GetParam();
  EXPECT_EQ(verdict(c.good), "") << c.good;
  const auto msg = verdict(c.bad);
  ASSERT_NE(msg, "") << c.bad << " was accepted";
  EXPECT_NE(msg.find(c.key_in_message), std::string::npos) << msg;
  EXPECT_NE(msg.find(c.rule_in_message), std::string::npos) << msg;
  const std::string value = std::string(c.bad).substr(std::string(c.bad).find('=') + 1);
  if (std::string(c.rule_in_message) != "unknown key") {
    EXPECT_NE(msg.find(value.substr(0, 3)), std::string::npos) << "value not named: " << msg;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Rules, PresetRule,
    ::testing::Values(
        // unknown keys, at every level
        RuleCase{"name=x", "nmae=x", "nmae", "unknown key"},
        RuleCase{"material.kn=3e4", "material.kN=3e4", "material.kN", "unknown key"},
        RuleCase{"geometry.linear.width_x=14", "geometry.linear.width=14", "geometry.linear.width", "unknown key"},
        // wrong types
        RuleCase{"material.kn=3e4", "material.kn=\"stiff\"", "material.kn", "must be a number"},
        RuleCase{"geometry.grains=400", "geometry.grains=400.5", "geometry.grains", "must be an integer"},
        RuleCase{"seed=3", "seed=true", "seed", "must be an integer"},
        RuleCase{"name=x", "name=3", "name", "must be a string"},
        RuleCase{"material={\"kn\":3e4}", "material=[1]", "material", "must be a JSON object"},
        RuleCase{"analysis.I_cut_scan=[1e-5,2e-5]", "analysis.I_cut_scan=[1e-5,-2]", "analysis.I_cut_scan", "non-empty array"},
        // choices
        RuleCase{"geometry.type=linear", "geometry.type=conical", "geometry.type", "must be one of"},
        RuleCase{"sampling.kernel=lucy", "sampling.kernel=tophat", "sampling.kernel", "must be one of"},
        RuleCase{"analysis.pressure=sigma33", "analysis.pressure=mean", "analysis.pressure", "must be one of"},
        RuleCase{"geometry.cylindrical.rotating=outer", "geometry.cylindrical.rotating=lid", "geometry.cylindrical.rotating", "must be one of"},
        // ranges
        RuleCase{"material.kn=1e4", "material.kn=-1", "material.kn", "must be > 0"},
        RuleCase{"material.gamma_n=0", "material.gamma_n=-0.1", "material.gamma_n", "must be >= 0"},
        RuleCase{"material.gamma_t=10", "material.gamma_t=-1", "material.gamma_t", "must be >= 0"},
        RuleCase{"material.friction=0", "material.friction=-0.5", "material.friction", "must be >= 0"},
        RuleCase{"material.polydispersity=0.1", "material.polydispersity=0.7", "material.polydispersity", "must be in"},
        RuleCase{"material.kt_over_kn=0.5", "material.kt_over_kn=1.5", "material.kt_over_kn", "must be in"},
        RuleCase{"material.diameter=1", "material.diameter=2", "material.diameter", "must be in"},
        RuleCase{"integration.skin=0.5", "integration.skin=0", "integration.skin", "must be in"},
        RuleCase{"integration.max_overlap=0.1", "integration.max_overlap=0.9", "integration.max_overlap", "must be in"},
        RuleCase{"geometry.grains=10", "geometry.grains=0", "geometry.grains", "must be in"},
        RuleCase{"sampling.every=100", "sampling.every=0", "sampling.every", "must be >= 1"},
        RuleCase{"sampling.bin=1.0", "sampling.bin=0", "sampling.bin", "must be in"},
        RuleCase{"analysis.I_cut=1e-4", "analysis.I_cut=0", "analysis.I_cut", "must be > 0"},
        RuleCase{"render.width=800", "render.width=10", "render.width", "must be in"},
        RuleCase{"run.duration=6", "run.duration=-4", "run.duration", "must be > 0"},
        // inconsistent combinations
        RuleCase{"integration.dt=1e-3", "integration.dt=0.01", "integration.dt", "t_c/20"},
        RuleCase{"geometry.grains=800", "geometry.grains=5000", "geometry.grains", "holds at most"},
        RuleCase{"sampling.t_end=4", "sampling.t_end=6", "sampling.t_end", "inside the run"},
        RuleCase{"sampling.t_start=3", "sampling.t_start=5", "sampling.t_end", "larger than sampling.t_start"},
        RuleCase{"sampling.every=2000", "sampling.every=20000", "sampling.every", "exceeds the averaging window"},
        RuleCase{"sampling.bin=2", "sampling.bin=4", "sampling.bin", "half the smallest cell"},
        RuleCase{"geometry.linear.length_y=6", "geometry.linear.length_y=2", "geometry.linear.length_y", "3 neighbour cutoffs"},
        RuleCase{"geometry.cylindrical.outer_radius=30", "geometry.cylindrical.outer_radius=20", "geometry.cylindrical.outer_radius", "larger than"},
        RuleCase{"geometry.box_height=20", "geometry.box_height=1.5", "geometry.box_height", "twice"},
        // sizes that would not fit in memory or in a step count: the key that makes them is
        // named, not the one the size is computed from (the fifth review's width_x = 1e300)
        RuleCase{"geometry.linear.width_x=14", "geometry.linear.width_x=1e+300", "geometry.linear.width_x", "lattice sites"},
        RuleCase{"geometry.linear.length_y=6", "geometry.linear.length_y=1e+12", "geometry.linear.length_y", "lattice sites"},
        RuleCase{"geometry.box_height=20", "geometry.box_height=1e+9", "geometry.box_height", "lattice sites"},
        RuleCase{"run.duration=6", "run.duration=1e+14", "run.duration", "steps"},
        RuleCase{"integration.dt=1e-4", "integration.dt=1e-16", "integration.dt", "steps"},
        RuleCase{"preparation.max_settle_time=50", "preparation.max_settle_time=1e+13", "preparation.max_settle_time", "steps"},
        // a drive that moves the plates through the grains (the fifth review's velocity = 1e30)
        RuleCase{"driving.velocity=0.3", "driving.velocity=1e+30", "driving.velocity", "per step"},
        RuleCase{"driving.velocity=-0.3", "driving.velocity=-200", "driving.velocity", "per step"}),
    [](const ::testing::TestParamInfo<RuleCase>& param_info) {
      std::string n = std::to_string(param_info.index) + "_" + param_info.param.bad;
      for (auto& ch : n)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return n.substr(0, 60);
    });

TEST(Preset, AHugeCellIsRefusedWithoutBuildingIt) {
  // The sixth review's: a 3000 d x 3000 d floor was "valid" after 33 s and 6.4 GB, the pour
  // lattice built to count its sites. Now it is counted, bounded, and the width named.
  auto j = ci_json();
  sfs::apply_override(j, "geometry.linear.width_x=3000");
  sfs::apply_override(j, "geometry.linear.length_y=3000");
  const std::string msg = refusal(j);
  EXPECT_NE(msg.find("'geometry.linear.width_x'"), std::string::npos) << "a 3000 x 3000 cell: " << msg;
  EXPECT_NE(msg.find("lattice sites"), std::string::npos) << msg;
  // The bundled presets' lattices are counted as they are built.
  for (const auto& n : sfs::bundled_presets()) {
    const auto p = sfs::sim::validated_preset(sfs::load_preset_json(n, {}));
    EXPECT_EQ(sfs::sim::pour_site_count(p), static_cast<std::int64_t>(sfs::sim::pour_sites(p).size())) << n;
  }
}

TEST(Preset, ACylindersDriveIsBoundedAtItsOuterWall) {
  // The wall furthest from the axis moves fastest: omega R_o dt is what is bounded.
  auto j = sfs::load_preset_json("cylindrical", {});
  EXPECT_NO_THROW((void)sfs::sim::validated_preset(j));
  sfs::apply_override(j, "driving.omega=1e9");
  const std::string msg = refusal(j);
  EXPECT_NE(msg.find("'driving.omega'"), std::string::npos) << "omega = 1e9: " << msg;
  EXPECT_NE(msg.find("per step"), std::string::npos) << msg;
}

TEST(Preset, OverrideCreatesNestedObjectsAndParsesJsonValues) {
  json j = json::object();
  sfs::apply_override(j, "geometry.linear.width_x=14");
  sfs::apply_override(j, "geometry.type=cylindrical");
  sfs::apply_override(j, "analysis.I_cut_scan=[1e-5, 3e-5]");
  EXPECT_EQ(j["geometry"]["linear"]["width_x"], 14);
  EXPECT_EQ(j["geometry"]["type"], "cylindrical");
  EXPECT_EQ(j["analysis"]["I_cut_scan"].size(), 2u);
  EXPECT_THROW(sfs::apply_override(j, "novalue"), ConfigError);
  EXPECT_THROW(sfs::apply_override(j, "a..b=1"), ConfigError);
  EXPECT_THROW(sfs::apply_override(j, "geometry.type.x=1"), ConfigError);
}

TEST(Preset, OverrideWinsOverFile) {
  const auto p = sfs::parse_preset(sfs::load_preset_json("ci", {"material.kn=3e4", "seed=99"}));
  EXPECT_DOUBLE_EQ(p.material.kn, 3e4);
  EXPECT_EQ(p.seed, 99u);
}

TEST(Preset, MissingAndMalformedFilesAreNamed) {
  sfs::test::TempDir dir;
  try {
    (void)sfs::load_preset_json("no-such-preset", {});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-preset"), std::string::npos);
  }
  const auto bad = dir / "bad.json";
  std::ofstream(bad) << "{ \"name\": ";
  try {
    (void)sfs::load_preset_json(bad.string(), {});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not valid JSON"), std::string::npos);
  }
}

TEST(Preset, ASyntaxErrorNamesWhereItIsNotTheKeyBefore) {
  // The ninth review's F5b: a bad key after "grains": 100 was blamed on key 'geometry.grains',
  // whose value is fine. The message says where the parse stopped: in a key's value, after a
  // key's value (a bad next key, a missing comma), or in an object before its first key.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"geometry": {"grains": 100,}})", "after key 'geometry.grains'"},
      {R"({"name": "x" "seed": 1})", "after key 'name'"},
      {R"({"geometry": {"linear": {"length_y": 10, "\q": 2}}})", "after key 'geometry.linear.length_y'"},
      {R"({"geometry": {"grains": }})", "key 'geometry.grains': not valid"},
      {R"({"seed": tru})", "key 'seed': not valid"},
      {R"({"a": {"b": [1, {"c": 2,}]}})", "after key 'a.b[1].c'"},
      {R"({"seed": [1, 2,]})", "key 'seed[2]': not valid"},
      {R"({"geometry": {,}})", "in 'geometry', before its first key"},
      {R"({,})", "at the top level"},
      {R"({"seed": 1)", "after key 'seed'"},
      {R"({"": 1 "seed": 7})", R"(after key '""')"},
  };
  for (const auto& [text, where] : cases) {
    try {
      (void)sfs::parse_strict_json(text, "preset");
      ADD_FAILURE() << text << " was read";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << text << ": " << e.what();
    }
  }
}

// --- command line exit codes -------------------------------------------------

TEST(Cli, VersionNamesTheRevision) {
  const auto r = sfs::test::run_sfsreport("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("git "), std::string::npos) << r.output;
  // The revision is the source tree's HEAD now, not the one the build was configured at
  // (it is found at every build). Only the hash: the dirty mark can change after the build.
  const std::string src = SFS_SOURCE_DIR;
  if (!std::filesystem::exists(src + "/.git") || std::system("command -v git >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "not a git checkout";
  const auto head = sfs::test::run_command("git -C '" + src + "' rev-parse --short=12 HEAD");
  ASSERT_EQ(head.exit_code, 0) << head.output;
  const std::string rev = head.output.substr(0, head.output.find('\n'));
  EXPECT_NE(r.output.find("(git " + rev), std::string::npos) << r.output << " vs HEAD " << rev;
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(sfs::test::run_sfsreport("").exit_code, 2);
  EXPECT_EQ(sfs::test::run_sfsreport("build --no-such-flag").exit_code, 2);
  EXPECT_EQ(sfs::test::run_sfsreport("--threads 0 presets list").exit_code, 2);
}

TEST(Cli, ConfigErrorsExitTwoAndNameTheKey) {
  const auto r = sfs::test::run_sfsreport("presets show ci --set material.kn=-3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("material.kn"), std::string::npos) << r.output;
  EXPECT_EQ(sfs::test::run_sfsreport("presets validate nothing-here").exit_code, 2);
}

TEST(Cli, PresetsListShowValidate) {
  auto r = sfs::test::run_sfsreport("presets list");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("quick"), std::string::npos);
  r = sfs::test::run_sfsreport("presets show ci --set seed=5");
  EXPECT_EQ(r.exit_code, 0);
  const auto j = json::parse(r.output);
  EXPECT_EQ(j["seed"], 5);
  EXPECT_TRUE(j["material"].contains("kt_over_kn"));  // every key written
  EXPECT_EQ(sfs::test::run_sfsreport("presets validate ci quick").exit_code, 0);
}

TEST(Cli, RunStagesOnAFolderWithoutPresetAreBadInput) {
  // A folder that is no run folder given to a stage is bad input (exit 2), as a folder that
  // does not exist is, and as a run's preset.json of a bad shape is.
  sfs::test::TempDir dir;
  const auto r = sfs::test::run_sfsreport("analyze " + dir.path().string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("preset.json"), std::string::npos) << r.output;
}

TEST(Preset, AFolderNamedLikeABundledPresetDoesNotShadowIt) {
  sfs::test::TempDir dir;
  std::filesystem::create_directories(dir / "quick");
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir.path());
  EXPECT_EQ(sfs::load_preset_json("quick", {}).at("name"), "quick");
  EXPECT_THROW((void)sfs::load_preset_json("./quick", {}), sfs::ConfigError);
  std::filesystem::current_path(cwd);
}

TEST(Preset, ADanglingPresetLinkIsNamedWithItsTarget) {
  // The eleventh review's Z6: a link to nothing read as "neither a file nor a bundled preset",
  // and a dangling link among the bundled presets was listed as one.
  sfs::test::TempDir dir;
  const auto link = dir / "gone.json";
  std::filesystem::create_symlink(dir / "moved-away.json", link);
  try {
    (void)sfs::load_preset_json(link.string(), {});
    ADD_FAILURE() << "a dangling link was read";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("is a link to '" + (dir / "moved-away.json").string() + "', which does not exist"),
              std::string::npos)
        << e.what();
  }
  // A loop of links is named as one (the twelfth review's Y2: "a link to 'b', which does not
  // exist", though b did).
  std::filesystem::create_symlink(dir / "b.json", dir / "a.json");
  std::filesystem::create_symlink(dir / "a.json", dir / "b.json");
  try {
    (void)sfs::load_preset_json((dir / "a.json").string(), {});
    ADD_FAILURE() << "a loop of links was read";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("is a link in a loop of links"), std::string::npos) << e.what();
  }
  // Among the bundled presets (SFS_PRESETS_DIR): named as the bundled preset it would be, and
  // not listed as one.
  const auto presets = dir / "presets";
  std::filesystem::create_directories(presets);
  std::filesystem::create_symlink(dir / "nowhere.json", presets / "ghost.json");
  const char* old = std::getenv("SFS_PRESETS_DIR");
  const std::string saved = old ? old : "";
  ::setenv("SFS_PRESETS_DIR", presets.c_str(), 1);
  std::string said;
  try {
    (void)sfs::load_preset_json("ghost", {});
  } catch (const ConfigError& e) {
    said = e.what();
  }
  const auto listed = sfs::bundled_presets();
  if (old) ::setenv("SFS_PRESETS_DIR", saved.c_str(), 1);
  else ::unsetenv("SFS_PRESETS_DIR");
  EXPECT_NE(said.find("the bundled preset 'ghost' (" + (presets / "ghost.json").string() + ") is a link to"), std::string::npos) << said;
  EXPECT_TRUE(listed.empty());
}

TEST(Preset, APresetFileThatIsNoObjectIsNamed) {
  // The twelfth review's PJ3, A1: a preset file (or a run's preset.json) holding [] was refused
  // as "preset key '(top level)'", without the file.
  sfs::test::TempDir dir;
  for (const std::string text : {"[]", "3", "\"linear\"", "null"}) {
    const auto file = dir / "odd.json";
    sfs::write_text_atomic(file, text);
    try {
      (void)sfs::load_preset_json(file.string(), {});
      ADD_FAILURE() << text << " was read as a preset";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("preset file '" + file.string() + "' is not a preset"), std::string::npos) << e.what();
    }
  }
}
