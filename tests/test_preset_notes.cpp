// A preset's notes quote its keys through placeholders (core/preset_notes.hpp): the run's value
// where the note quotes it, and the note left out where it was written for another value.
#include <gtest/gtest.h>

#include <map>

#include "core/errors.hpp"
#include "core/preset.hpp"
#include "core/preset_notes.hpp"
#include "core/strict_json.hpp"

using nlohmann::json;

namespace {

sfs::Preset with_notes(std::vector<std::string> notes, const std::vector<std::string>& overrides = {}) {
  auto j = sfs::load_preset_json(std::string(SFS_SOURCE_DIR) + "/presets/ci.json", overrides);
  j["notes"] = notes;
  return sfs::parse_preset(j);
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

}  // namespace

TEST(PresetNotes, APlaceholderTakesTheRunsValue) {
  const auto p = with_notes({"The zone is I > {analysis.I_cut}; walls are {geometry.side_walls}."}, {"analysis.I_cut=0.0025"});
  const auto r = sfs::render_notes(p.notes, p.to_json());
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_EQ(r.notes[0], "The zone is I > 0.0025; walls are " + p.geometry.side_walls + ".");
  EXPECT_TRUE(r.left_out.empty());
  // Without the override, the preset's own value.
  const auto q = with_notes({"I > {analysis.I_cut}"});
  EXPECT_EQ(sfs::render_notes(q.notes, q.to_json()).notes.at(0), "I > " + sfs::format_number(q.analysis.I_cut));
}

TEST(PresetNotes, ANoteWrittenForAValueIsLeftOutWhenTheRunHasAnother) {
  const std::vector<std::string> notes = {"I > {analysis.I_cut=1.03e-3}: the paper's 4e-5 scaled to this window.",
                                          "Unrelated note {with braces} and {1, 2}.",
                                          "Margins of {analysis.wall_margin=1.5} d and {analysis.surface_margin=1.5} d."};
  // Written for the run's values (1.03e-3 read as the same number as 0.00103): as written.
  const auto same = with_notes(notes, {"analysis.I_cut=0.00103", "analysis.wall_margin=1.5", "analysis.surface_margin=1.5"});
  const auto r = sfs::render_notes(same.notes, same.to_json());
  ASSERT_EQ(r.notes.size(), 3u) << joined(r.notes);
  EXPECT_EQ(r.notes[0], "I > 1.03e-3: the paper's 4e-5 scaled to this window.");
  EXPECT_EQ(r.notes[1], "Unrelated note {with braces} and {1, 2}.");
  EXPECT_EQ(r.notes[2], "Margins of 1.5 d and 1.5 d.");
  EXPECT_TRUE(r.left_out.empty());
  // --set changes one key of each quoting note: those notes go, named; the others stay.
  const auto changed = with_notes(notes, {"analysis.I_cut=2e-3", "analysis.wall_margin=1.5", "analysis.surface_margin=2"});
  const auto c = sfs::render_notes(changed.notes, changed.to_json());
  ASSERT_EQ(c.notes.size(), 1u) << joined(c.notes);
  EXPECT_EQ(c.notes[0], "Unrelated note {with braces} and {1, 2}.");
  ASSERT_EQ(c.left_out.size(), 2u);
  EXPECT_EQ(c.left_out[0], "analysis.I_cut = 1.03e-3 (this run: 0.002)");
  EXPECT_EQ(c.left_out[1], "analysis.surface_margin = 1.5 (this run: 2)");
  EXPECT_EQ(joined(c.notes).find("1.03e-3"), std::string::npos);
  // Text values compare as text.
  const auto walls = with_notes({"{geometry.side_walls=glued} walls move with their plate."}, {"geometry.side_walls=flat"});
  EXPECT_TRUE(sfs::render_notes(walls.notes, walls.to_json()).notes.empty());
}

TEST(PresetNotes, TheBundledPresetsNotesFollowASet) {
  const std::map<std::string, std::string> i_cut = {{"linear", "1.03e-3"}, {"cylindrical", "3.1e-4"}, {"cylindrical-small", "6e-4"}};
  for (const auto& [name, value] : i_cut) {
    const auto bundled = sfs::parse_preset(sfs::load_preset_json(name, {}));
    const auto own = sfs::render_notes(bundled.notes, bundled.to_json());
    EXPECT_EQ(own.notes.size(), bundled.notes.size()) << name;
    EXPECT_TRUE(own.left_out.empty()) << name;
    EXPECT_NE(joined(own.notes).find("I > " + value), std::string::npos) << joined(own.notes);
    for (const auto& n : own.notes) EXPECT_EQ(n.find('{'), std::string::npos) << n;
    // The case: --set analysis.I_cut, and no note still quotes the bundled I_cut.
    const auto set = sfs::parse_preset(sfs::load_preset_json(name, {"analysis.I_cut=0.002"}));
    const auto r = sfs::render_notes(set.notes, set.to_json());
    EXPECT_EQ(r.notes.size() + 1, set.notes.size()) << name;
    ASSERT_EQ(r.left_out.size(), 1u) << name;
    EXPECT_NE(r.left_out[0].find("this run: 0.002"), std::string::npos) << r.left_out[0];
    EXPECT_EQ(joined(r.notes).find("I > "), std::string::npos) << joined(r.notes);
  }
}

TEST(PresetNotes, APlaceholderThatNamesNoKeyIsRefused) {
  try {
    (void)with_notes({"fine", "I > {analysis.I_cutt}"});
    FAIL() << "a misspelt key was accepted";
  } catch (const sfs::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("notes[1]"), std::string::npos) << what;
    EXPECT_NE(what.find("{analysis.I_cutt}"), std::string::npos) << what;
  }
  EXPECT_THROW((void)with_notes({"{analysis.I_cut.deeper=1}"}), sfs::ConfigError);
}
