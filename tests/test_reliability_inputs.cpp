// Reliability against hostile inputs (README, "Reliability"): no library exception reaches the
// user, presets read strictly and alike from every place, and settings checked before a run.
#include <H5Cpp.h>
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sys/stat.h>

#include "core/atomic_file.hpp"
#include "core/folder_kind.hpp"
#include "core/h5_util.hpp"
#include "core/json_text.hpp"
#include "core/run_lock.hpp"
#include "core/sha256.hpp"
#include "core/strict_json.hpp"
#include "reliability_fixture.hpp"
#include "test_util.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using sfs::test::CommandResult;
using sfs::test::Reliability;
using sfs::test::run_binary;

/// Puts a file's new hash into its stage's stamp, as a forger would who edits an output and
/// its stamp alike: what reads the file then meets it unguarded by the stamp.
void forge_stamp(const fs::path& run, const std::string& stage, const std::string& file) {
  const fs::path stamp_file = run / ".stamps" / (stage + ".json");
  json stamp = json::parse(sfs::read_text(stamp_file));
  stamp["outputs"][file] = sfs::sha256_file(run / file);
  sfs::write_text_atomic(stamp_file, stamp.dump());
}

/// No raw library text in a command's output: nlohmann's exception names, a bare bad_alloc.
void expect_own_words(const CommandResult& r, const std::string& why) {
  for (const char* raw : {"json.exception", "bad_alloc", "basic_string", "std::", "internal error"})
    EXPECT_EQ(r.output.find(raw), std::string::npos) << why << ": " << r.output;
}

/// `presets validate FILE` of a preset text written to dir.
CommandResult validate_text(const fs::path& dir, const std::string& name, const std::string& text) {
  const fs::path f = dir / (name + ".json");
  sfs::write_text_atomic(f, text);
  return run_binary({"presets", "validate", f.string()});
}

/// Rewrites a string attribute of an HDF5 file (an analysis.h5's summary, a fields.h5's provenance).
void set_attribute(const fs::path& file, const std::string& name, const std::string& value) {
  H5::H5File f(file.string(), H5F_ACC_RDWR);
  f.removeAttr(name);
  sfs::h5::put_string(f, name, value);
}

}  // namespace

TEST_F(Reliability, NoLibraryExceptionReachesTheUser) {
  const fs::path tmp = dir_->path();
  // The case: a number that overflows a double, named by its key, exit 2; and others
  // of the kind, in arrays and nested objects, in a preset file and a run folder's preset.
  for (const auto& [text, key] : std::vector<std::pair<std::string, std::string>>{
           {"{\"seed\": 1e999}", "seed"},
           {"{\"run\": {\"duration\": -1e400}}", "run.duration"},
           {"{\"analysis\": {\"I_cut_scan\": [1e-5, 2e999]}}", "analysis.I_cut_scan[1]"},
           {"{\"analysis\": {\"tolerances\": {\"zero_ratio\": 1e309}}}", "analysis.tolerances.zero_ratio"},
           // Integers past the signed 64-bit range, which would wrap to negative counts (the review's cases).
           {"{\"run\": {\"thermo_every\": 9223372036854775808}}", "run.thermo_every"},
           {"{\"run\": {\"checkpoint_every\": 18446744073709551615}}", "run.checkpoint_every"},
           {"{\"sampling\": {\"every\": 18446744073709551614}}", "sampling.every"},
           {"{\"analysis\": {\"min_samples\": 9223372036854775809}}", "analysis.min_samples"}}) {
    const auto r = validate_text(tmp, "overflow", text);
    EXPECT_EQ(r.exit_code, 2) << text << ": " << r.output;
    EXPECT_NE(r.output.find("key '" + key + "'"), std::string::npos) << text << ": " << r.output;
    expect_own_words(r, text);
  }
  // The twelfth review's N4: an integer past 64 bits (read as a real number) is out of range,
  // not "no integer"; one written as a real past what a double holds exactly is too.
  for (const char* text : {"{\"seed\": 18446744073709551616}", "{\"seed\": 1e300}", "{\"run\": {\"thermo_every\": 1e16}}"}) {
    const auto r = validate_text(tmp, "range", text);
    EXPECT_EQ(r.exit_code, 2) << text << ": " << r.output;
    EXPECT_NE(r.output.find("out of range for an integer"), std::string::npos) << text << ": " << r.output;
    EXPECT_EQ(r.output.find("must be an integer, got number"), std::string::npos) << text << ": " << r.output;
  }
  // A key or value with a NUL ended the message there (the fourth review's case), and an escape
  // sequence reached the terminal: both are written out, and the message goes on to its end.
  for (const auto& [text, shown] : std::vector<std::pair<std::string, std::string>>{
           {"{\"se\\u0000ed\": 5}", "'se\\x00ed'"}, {"{\"se\\u001b[31med\": 5}", "'se\\x1b[31med'"},
           {"{\"run\": {\"dura\\u0007tion\": 5}}", "'run.dura\\x07tion'"}}) {
    const auto r = validate_text(tmp, "control", text);
    EXPECT_EQ(r.exit_code, 2) << text << ": " << r.output;
    EXPECT_NE(r.output.find("unknown key " + shown), std::string::npos) << text << ": " << r.output;
    EXPECT_NE(r.output.find("(allowed here: "), std::string::npos) << text << ": " << r.output;
    for (const char c : {'\0', '\x1b', '\x07'}) EXPECT_EQ(r.output.find(c), std::string::npos) << text << ": " << r.output;
  }
  const fs::path run = copy("raw");
  json p = json::parse(sfs::read_text(run / "preset.json"));
  std::string text = p.dump();
  text.replace(text.find("\"seed\":7"), 8, "\"seed\":1e999");
  sfs::write_text_atomic(run / "preset.json", text);
  auto r = run_binary({"report", run.string()});
  EXPECT_EQ(r.exit_code, 2) << "a run's preset of a bad shape is bad input, as any preset: " << r.output;
  EXPECT_NE(r.output.find("key 'seed'"), std::string::npos) << r.output;
  expect_own_words(r, "run preset");
  // (the sixth review's: a key given twice in a run's preset.json, for analyze)
  text = p.dump();
  text.replace(text.find("\"seed\":7"), 8, "\"seed\":7,\"seed\":8");
  sfs::write_text_atomic(run / "preset.json", text);
  r = run_binary({"analyze", run.string(), "--force"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("'seed'"), std::string::npos) << r.output;

  // The case: report --compare on a folder whose name is not UTF-8 (its name is a
  // label in compare.json, with the bytes that are not UTF-8 replaced).
  const fs::path latin1 = copy("r\xe9sultat-\xff");
  const fs::path other = copy("other");
  r = run_binary({"report", "--compare", latin1.string(), other.string(), "-o", (tmp / "cmp-latin1").string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  expect_own_words(r, "non-UTF-8 folder");
  EXPECT_NE(json::parse(sfs::read_text(tmp / "cmp-latin1" / "compare.json")).at("runs").at("a").at("folder").get<std::string>().find("\xEF\xBF\xBD"),
            std::string::npos);
  // index over such a folder, and over an empty folder of such a name (the review's cases):
  // the rows' paths are UTF-8 text, the link keeps the bytes, percent-encoded.
  const fs::path group = tmp / "latin1-group";
  fs::create_directories(group / "vide-\xfe");
  fs::rename(latin1, group / latin1.filename());
  r = run_binary({"index", group.string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  expect_own_words(r, "index over non-UTF-8 names");
  EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
  const json index = json::parse(sfs::read_text(group / "index.json"));
  ASSERT_EQ(index.at("rows").size(), 1u);
  EXPECT_NE(index.at("rows").at(0).at("path").get<std::string>().find("\xEF\xBF\xBD"), std::string::npos);
  EXPECT_EQ(index.at("rows").at(0).at("link"), "r%E9sultat-%FF/index.html");
  // A row of such a name that is unreadable (its report.json broken; a run being built): its
  // reason, which quotes the name, is UTF-8 text too (the second review's cases).
  const fs::path broken = group / "cass\xe9";
  fs::rename(copy("broken"), broken);
  sfs::write_text_atomic(broken / "report.json", "{ not json");
  const fs::path busy = group / "occup\xe9";
  fs::rename(copy("busy"), busy);
  const sfs::RunLock building(busy);
  r = run_binary({"index", group.string(), "--force"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
  int unreadable = 0;
  const json again = json::parse(sfs::read_text(group / "index.json"));
  for (const auto& row : again.at("rows")) unreadable += row.at("state") == "unreadable";
  EXPECT_EQ(unreadable, 2) << again.dump(2);

  // The case: a report.json entry without "path"; and a key of another type. The
  // comparison names the file and the key (the report is checked against its schema first).
  for (const auto& [edit, said] : std::vector<std::pair<std::string, std::string>>{
           {"/figures/0/path", "key 'figures[0]' (object): Missing required property 'path'"},
           {"/checks/0/status", "key 'checks[0]' (object): Missing required property 'status'"},
           {"/preset_name", "key 'preset_name' (number)"},
           // (the fifth review's: "cannot use at() with number" named no key)
           {"/width_profile/0", "key 'width_profile[0]' (number)"},
           {"/width_exponent/kappa", "key 'width_exponent.kappa' (string)"},
           {"/extra", "the top level (object)"},
           // (the fourth review's: a format or a schema version of another type was an internal error)
           {"/format", "is not an sfsreport report"}, {"/schema_version", "has schema version \"2\""}}) {
    const fs::path b = copy("broken-report");
    json rep = json::parse(sfs::read_text(b / "report.json"));
    if (edit == "/figures/0/path") rep["figures"][0].erase("path");
    else if (edit == "/checks/0/status") rep["checks"][0].erase("status");
    else if (edit == "/format") rep["format"] = 5;
    else if (edit == "/schema_version") rep["schema_version"] = "2";
    else if (edit == "/width_profile/0") rep["width_profile"][0] = 3;
    else if (edit == "/width_exponent/kappa") rep["width_exponent"]["kappa"] = "2.5";
    else if (edit == "/extra") rep["a_key_sfsreport_does_not_write"] = 1;
    else rep["preset_name"] = 42;
    sfs::write_text_atomic(b / "report.json", rep.dump());
    r = run_binary({"report", "--compare", other.string(), b.string(), "-o", (tmp / "cmp-broken").string()});
    EXPECT_EQ(r.exit_code, 1) << edit << ": " << r.output;
    EXPECT_NE(r.output.find((b / "report.json").string()), std::string::npos) << edit << ": " << r.output;
    EXPECT_NE(r.output.find(said), std::string::npos) << edit << ": " << r.output;
    expect_own_words(r, edit);
  }

  // Other files a command reads: a manifest whose provenance is not an object; an analysis.h5
  // whose summary lacks its fits; a fields.h5 whose provenance is an array; a stamp that is
  // an array (a stamp of nothing: the stage runs).
  const fs::path m = copy("manifest-shape");
  json manifest = json::parse(sfs::read_text(m / "figures" / "manifest.json"));
  manifest["provenance"] = "drawn by hand";
  sfs::write_text_atomic(m / "figures" / "manifest.json", manifest.dump());
  r = run_binary({"report", m.string(), "--force"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("manifest.json"), std::string::npos) << r.output;
  expect_own_words(r, "manifest provenance");

  const fs::path a = copy("summary-shape");
  {
    H5::H5File f((a / "analysis.h5").string(), H5F_ACC_RDONLY);
    json s = json::parse(sfs::h5::get_string(f, "summary"));
    s.erase("fits");
    f.close();
    set_attribute(a / "analysis.h5", "summary", s.dump());
  }
  forge_stamp(a, "analyze", "analysis.h5");  // as a forger would: past render's check of the set
  r = run_binary({"render", a.string(), "--force"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("analysis.h5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'fits'"), std::string::npos) << r.output;
  expect_own_words(r, "summary without fits");

  const fs::path f = copy("provenance-shape");
  set_attribute(f / "fields.h5", "provenance", "[]");
  r = run_binary(sfs::test::with_small_ci("simulate", {"-o", f.string(), "--reuse-fields"}));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("provenance attribute is not a JSON object"), std::string::npos) << r.output;
  expect_own_words(r, "fields provenance");

  const fs::path s = copy("stamp-shape");
  sfs::write_text_atomic(s / ".stamps" / "report.json", "[1, 2]");
  r = run_binary({"--quiet", "report", s.string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  expect_own_words(r, "stamp");

  // Text that is not UTF-8 given to a preset key, as a bare word or a varied value.
  r = run_binary(sfs::test::with_small_ci("build", {"--set", "name=r\xe9sultat", "-o", (tmp / "latin1-name").string()}));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("preset key 'name'"), std::string::npos) << r.output;
  expect_own_words(r, "--set name");
  r = run_binary(sfs::test::with_small_ci("sweep", {"--vary", "description=a,\xff", "-o", (tmp / "latin1-sweep").string()}));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  expect_own_words(r, "--vary");
  EXPECT_FALSE(fs::exists(tmp / "latin1-name"));
}

// The eighth review's 7.6: a run's preset.json with bytes that are not UTF-8 in a note was
// refused naming the key, but the message quoted the raw byte (nlohmann's "last read"). Every
// message is text: such a byte is written as \xHH.
TEST_F(Reliability, MessagesAreTextWhateverTheyQuote) {
  const fs::path run = copy("stray-bytes");
  std::string text = sfs::read_text(run / "preset.json");
  const auto at = text.find("\"notes\": [");
  ASSERT_NE(at, std::string::npos);
  text.insert(at + std::string("\"notes\": [").size(), "\"\xff\xfe\", ");
  sfs::write_text_atomic(run / "preset.json", text);
  const auto r = run_binary({"analyze", run.string(), "--force"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("notes[0]"), std::string::npos) << r.output;
  EXPECT_TRUE(sfs::is_utf8(r.output)) << r.output;
  EXPECT_NE(r.output.find("\\xff"), std::string::npos) << r.output;
  expect_own_words(r, "stray bytes");
  // The ninth review's F5: a --set value of such bytes was quoted as U+FFFD, not \xHH.
  const auto o = run_binary(sfs::test::with_small_ci("build", {"--set", "name=a\xc3\x28", "-o", (dir_->path() / "stray-set").string()}));
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_TRUE(sfs::is_utf8(o.output)) << o.output;
  EXPECT_NE(o.output.find("a\\xc3("), std::string::npos) << o.output;
  // The eleventh review's C1: a newline in a quoted name started a line of its own, which can
  // read as another message ("error: ..."); it is written \x0a, the message one line.
  const auto n = run_binary({"--quiet", "report", "nx\x1b[31mred\nerror: line2"});
  EXPECT_EQ(n.exit_code, 2) << n.output;
  EXPECT_NE(n.output.find("nx\\x1b[31mred\\x0aerror: line2"), std::string::npos) << n.output;
  EXPECT_EQ(std::count(n.output.begin(), n.output.end(), '\n'), 1) << n.output;
}

// The seventh review's: a tool file edited to nest 100000 levels deep parsed (nlohmann's parser
// does not recurse), then crashed the command with a stack overflow (SIGSEGV, no message)
// wherever it was written out again. Every JSON the tool reads of its own is refused beyond
// 64 levels, naming the file (core/json_text.hpp, parse_tool_json).
TEST_F(Reliability, DeeplyNestedJsonInTheToolsFilesIsRefusedNotACrash) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const std::string said = "nests arrays or objects more than 64 levels deep";
  // report.json with a deep value under "preset", its hash put into the report's stamp as a
  // forger would: report --compare and index.
  const fs::path other = copy("deep-other"), b = copy("deep-report");
  std::string text = sfs::read_text(b / "report.json");
  const auto at = text.find("\"preset\": {");
  ASSERT_NE(at, std::string::npos);
  text.insert(at + std::string("\"preset\": {").size(), "\"deep\": " + deep + ", ");
  sfs::write_text_atomic(b / "report.json", text);
  json stamp = json::parse(sfs::read_text(b / ".stamps" / "report.json"));
  stamp["outputs"]["report.json"] = sfs::sha256_file(b / "report.json");
  sfs::write_text_atomic(b / ".stamps" / "report.json", stamp.dump());
  auto r = run_binary({"report", "--compare", other.string(), b.string(), "-o", (dir_->path() / "cmp-deep").string()});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find((b / "report.json").string() + " " + said), std::string::npos) << r.output;
  expect_own_words(r, "deep report.json");
  // fields.h5's provenance and preset, analysis.h5's summary and provenance.
  struct Case {
    std::string name, file, attribute;
    std::vector<std::string> command;  ///< after the folder
  };
  for (const auto& c : std::vector<Case>{{"deep-fields-provenance", "fields.h5", "provenance", {"analyze", "--force"}},
                                         {"deep-fields-preset", "fields.h5", "preset", {"analyze", "--force"}},
                                         {"deep-summary", "analysis.h5", "summary", {"render", "--force"}},
                                         {"deep-analysis-provenance", "analysis.h5", "provenance", {"report", "--force"}}}) {
    const fs::path run = copy(c.name);
    set_attribute(run / c.file, c.attribute, deep);
    if (c.file == "analysis.h5") forge_stamp(run, "analyze", c.file);  // past render's and report's check of the set
    std::vector<std::string> argv = {c.command.front(), run.string()};
    argv.insert(argv.end(), c.command.begin() + 1, c.command.end());
    r = run_binary(argv);
    EXPECT_EQ(r.exit_code, 1) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(said), std::string::npos) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(c.file), std::string::npos) << c.name << ": " << r.output;
    expect_own_words(r, c.name);
  }
}

TEST(ReliabilityPresets, AKeyGivenTwiceIsRefused) {
  sfs::test::TempDir tmp;
  for (const auto& [text, key] : std::vector<std::pair<std::string, std::string>>{
           {"{\"seed\": 1, \"seed\": 2}", "seed"},
           {"{\"run\": {\"duration\": 3, \"thermo_every\": 10, \"duration\": 4}}", "run.duration"},
           {"{\"analysis\": {\"tolerances\": {\"zero_ratio\": 0.1, \"zero_ratio\": 0.2}}}", "analysis.tolerances.zero_ratio"},
           {"{\"geometry\": {\"type\": \"linear\"}, \"geometry\": {\"type\": \"cylindrical\"}}", "geometry"}}) {
    const auto r = validate_text(tmp.path(), "twice", text);
    EXPECT_EQ(r.exit_code, 2) << text << ": " << r.output;
    EXPECT_NE(r.output.find("key '" + key + "' appears twice"), std::string::npos) << text << ": " << r.output;
  }
  // On the command line (the thirteenth review's case 98): the same key given twice, or a key
  // and the object holding it given whole, one of which the other would silently undo.
  for (const auto& [sets, said] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"seed=1", "seed=2"}, "both give preset key 'seed'"},
           {{"analysis.I_cut=1e-4", "analysis={\"I_cut\": 2e-4}"}, "preset key 'analysis' is given whole and a key inside it too"},
           {{"run={\"duration\": 4}", "sampling.t_end=3", "run.duration=5"}, "preset key 'run' is given whole"}}) {
    std::vector<std::string> args = {"presets", "show", "ci"};
    for (const auto& set : sets) args.insert(args.end(), {"--set", set});
    const auto twice = run_binary(args);
    EXPECT_EQ(twice.exit_code, 2) << twice.output;
    EXPECT_NE(twice.output.find(said), std::string::npos) << twice.output;
  }
  // A sweep's --vary, against --set and another --vary (the fourteenth review's 88-92).
  for (const auto& [args, said] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--vary", "seed=1,2", "--set", "seed=3"}, "both give preset key 'seed'"},
           {{"--vary", "seed=1", "--vary", "seed=2"}, "both give preset key 'seed'"},
           {{"--vary", "material.kn=1000,2000", "--set", "material={\"friction\": 0.4}"}, "preset key 'material' is given whole"},
           {{"--vary", "seed=1,1"}, "gives the value 1 twice"}}) {
    std::vector<std::string> a = {"--quiet", "sweep", "-p", "ci", "-o", (tmp / "sweep-twice").string()};
    a.insert(a.end(), args.begin(), args.end());
    const auto r = run_binary(a);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(said), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(tmp / "sweep-twice"));
  }
  // Keys that only share a prefix of their name are apart.
  EXPECT_EQ(run_binary({"presets", "show", "ci", "--set", "analysis.I_cut=1e-4", "--set", "analysis.I_cut_scan=[1e-4]"}).exit_code, 0);
  // In an override's object, and in a run folder's preset.json.
  auto r = run_binary({"presets", "show", "ci", "--set", "analysis={\"I_cut\": 1e-4, \"I_cut\": 2e-4}"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("key 'I_cut' appears twice"), std::string::npos) << r.output;
  const fs::path run = tmp / "run";
  fs::create_directories(run);
  sfs::write_text_atomic(run / "preset.json", "{\"name\": \"ci\", \"seed\": 7, \"seed\": 8}");
  sfs::write_text_atomic(run / "fields.h5", "");
  sfs::record_folder_kind(run, sfs::FolderKind::run);  // (a run's record: such a preset.json alone makes none)
  r = run_binary({"analyze", run.string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("key 'seed' appears twice"), std::string::npos) << r.output;
}

TEST(ReliabilityPresets, ANulByteEndsNoPresetText) {
  // The thirteenth review's F7: the reader ended the text at a NUL byte and took what came
  // before it, so '{"seed":7}\0{"seed":8}' was seed 7, and junk after a NUL in a run's
  // preset.json went unseen. Refused, named, exit 2; the tool's own JSON outputs (a stamp) too.
  sfs::test::TempDir tmp;
  using namespace std::string_literals;
  for (const std::string& text : {"{\"seed\":7}\0{\"seed\":8}"s, "{\"seed\":7}\0"s, "{\"seed\":\0 7}"s}) {
    const auto r = validate_text(tmp.path(), "nul", text);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("a NUL byte at offset"), std::string::npos) << r.output;
  }
  const fs::path run = tmp / "run";
  fs::create_directories(run);
  sfs::write_text_atomic(run / "preset.json", "{\"name\": \"ci\", \"seed\": 7}\0{\"junk\":"s);
  sfs::write_text_atomic(run / "fields.h5", "");
  sfs::record_folder_kind(run, sfs::FolderKind::run);  // (a run's record: such a preset.json alone makes none)
  const auto r = run_binary({"analyze", run.string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("preset.json': a NUL byte at offset 25"), std::string::npos) << r.output;
}

TEST(ReliabilityPresets, NestingTooDeepIsRefusedNamingTheKey) {
  // The sixth review's: the nesting refusal named no key. And a value inside nested arrays is
  // named at its own index (the path counted one past it).
  sfs::test::TempDir tmp;
  const auto deep = [](const std::string& open, const std::string& close, int n) {
    std::string s;
    for (int k = 0; k < n; ++k) s += open;
    s += "1";
    for (int k = 0; k < n; ++k) s += close;
    return s;
  };
  for (const auto& [text, key] : std::vector<std::pair<std::string, std::string>>{
           {"{\"notes\": " + deep("[", "]", 5000) + "}", "key 'notes[0][0][0]"},
           {"{\"geometry\": {\"linear\": " + deep("{\"x\": ", "}", 40) + "}}", "key 'geometry.linear.x.x.x"},
           {"{\"analysis\": {\"I_cut_scan\": [1e-5, [2, 1e999]]}}", "key 'analysis.I_cut_scan[1][1]'"}}) {
    const auto r = validate_text(tmp.path(), "deep", text);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(key), std::string::npos) << r.output;
  }
}

TEST(ReliabilityPresets, EveryPresetIsReadWithTheSameLimits) {
  sfs::test::TempDir presets;
  // The case: a preset found through SFS_PRESETS_DIR was read without -p's limit.
  // A bundled name read whole as a FIFO, a link to /dev/zero or a file over 1 MiB could hang
  // or exhaust the reader; each is refused at once, as the same file given to -p is.
  sfs::write_text_atomic(presets / "big.json", "{\"description\": \"" + std::string(1100000, 'x') + "\"}");
  fs::create_symlink("/dev/zero", presets / "zero.json");
  ASSERT_EQ(::mkfifo((presets / "fifo.json").c_str(), 0644), 0);
  fs::create_directories(presets / "folder.json");
  const std::vector<std::string> env = {"SFS_PRESETS_DIR=" + presets.path().string()};
  for (const char* name : {"big", "zero", "fifo", "folder"}) {
    for (const auto& args : {std::vector<std::string>{"presets", "validate", name}, std::vector<std::string>{"presets", "show", name},
                             std::vector<std::string>{"presets", "validate", (presets / (std::string(name) + ".json")).string()}}) {
      const auto r = sfs::test::run_binary_within(20, args, env);
      EXPECT_EQ(r.exit_code, 2) << name << " " << args.back() << ": " << r.output;
      EXPECT_NE(r.output.find(name), std::string::npos) << r.output;
    }
  }
  const auto list = sfs::test::run_binary_within(20, {"presets", "list"}, env);
  EXPECT_LT(list.exit_code, 100) << list.output;  // it ends: with a message naming the first bad preset
  // A run folder's preset.json that is a FIFO, and a report.json that is one, hang nothing.
  const fs::path run = presets / "run-fifo";
  fs::create_directories(run);
  ASSERT_EQ(::mkfifo((run / "preset.json").c_str(), 0644), 0);
  sfs::write_text_atomic(run / "fields.h5", "");
  const auto r = sfs::test::run_binary_within(20, {"report", run.string()}, env);
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_LT(r.exit_code, 100) << r.output;
}

TEST_F(Reliability, TheAnalysisWindowIsCheckedAtValidation) {
  // The case: a build simulated for its full time and failed only at analyze.
  const fs::path out = dir_->path() / "late-window";
  auto r = run_binary(sfs::test::with_small_ci("build", {"--set", "analysis.window_start=2.99", "-o", out.string()}));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("analysis.window_start"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // Beyond the run, and beyond a one-block window; its limit is the analysis's own: the middle
  // of the last block but one, which analyze takes, and the smallest step beyond it, which
  // validation refuses.
  for (const auto& sets : {std::vector<std::string>{"--set", "analysis.window_start=1000"},
                           std::vector<std::string>{"--set", "sampling.blocks=1", "--set", "analysis.window_start=2.5"}}) {
    auto args = sfs::test::with_small_ci("simulate", {"-o", out.string()});
    args.insert(args.end(), sets.begin(), sets.end());
    r = run_binary(args);
    EXPECT_EQ(r.exit_code, 2) << sets.back() << ": " << r.output;
    EXPECT_NE(r.output.find("analysis.window_start"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
  }
  r = run_binary(sfs::test::with_small_ci("simulate", {"--set", "analysis.window_start=2.99", "-o", out.string()}));
  const auto at = r.output.find("must be at most ");
  ASSERT_NE(at, std::string::npos) << r.output;
  const double limit = std::stod(r.output.substr(at + 16));
  const fs::path run = copy("window");
  r = run_binary({"--quiet", "analyze", run.string(), "--set", "analysis.window_start=" + sfs::format_number(limit, 17)});
  EXPECT_EQ(r.exit_code, 0) << "the limit validation gives is one analyze takes: " << r.output;
  r = run_binary({"analyze", run.string(), "--set", "analysis.window_start=" + sfs::format_number(std::nextafter(limit, 1e9), 17)});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("analysis.window_start"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("analyze: running"), std::string::npos) << "refused before the stage ran: " << r.output;
}
