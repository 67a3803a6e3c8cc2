// The installed tool (issue 35, item 1 and 2): `cmake --install` puts the binary in P/bin
// and its data in P/share/sfsreport; the binary finds them relative to itself, so a tree
// moved elsewhere builds a report from any folder, and a missing data folder is a clear
// error rather than a silent fall-back on the build or source tree. The Debian package is
// checked by scripts/check_package.sh, the script CI runs on its package.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <iterator>
#include <set>
#include <string>

#include "core/data_dir.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using sfs::test::run_command;
using sfs::test::TempDir;

namespace {

std::string shell_quoted(const fs::path& p) {
  std::string s = "'";
  s += p.string();
  s += '\'';
  return s;
}

/// `cmake --install` of this build into PREFIX, stripped as a package's binary is.
sfs::test::CommandResult install_into(const fs::path& prefix) {
  return run_command(std::string(SFS_CMAKE) + " --install " + shell_quoted(SFS_BUILD_DIR) + " --strip --prefix " + shell_quoted(prefix));
}

std::set<std::string> file_names(const fs::path& dir, const std::string& ending = "") {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (e.is_regular_file() && n.size() >= ending.size() && n.compare(n.size() - ending.size(), ending.size(), ending) == 0)
      out.insert(n);
  }
  return out;
}

/// Runs the binary at BIN from folder CWD with no SFS_PRESETS_DIR, quietly.
sfs::test::CommandResult run_from(const fs::path& cwd, const fs::path& bin, const std::string& args) {
  return run_command("cd " + shell_quoted(cwd) + " && env -u SFS_PRESETS_DIR CI=true " + shell_quoted(bin) + " " + args);
}

}  // namespace

TEST(Install, TheBuildTreeHoldsTheDataBesideItsBinary) {
  // The build tree has the installed layout: build/app/sfsreport and build/share/sfsreport.
  const fs::path data = sfs::data_dir_beside(SFS_BINARY);
  EXPECT_EQ(data, (fs::path(SFS_BUILD_DIR) / "share" / "sfsreport").lexically_normal());
  EXPECT_EQ(file_names(data / "presets", ".json"), file_names(fs::path(SFS_SOURCE_DIR) / "presets", ".json"));
  EXPECT_EQ(file_names(data / "schema"), file_names(fs::path(SFS_SOURCE_DIR) / "report" / "schema", ".schema.json"));
  // Relative to the executable wherever it lies, not to the working folder.
  EXPECT_EQ(sfs::data_dir_beside("/opt/x/bin/sfsreport"), fs::path("/opt/x/share/sfsreport"));
}

TEST(Install, AnInstalledTreeMovedElsewhereBuildsAReportThatValidates) {
  TempDir tmp;
  const auto inst = install_into(tmp / "prefix");
  ASSERT_EQ(inst.exit_code, 0) << inst.output;
  const fs::path share = tmp / "prefix" / "share" / "sfsreport";
  EXPECT_TRUE(fs::is_regular_file(tmp / "prefix" / "bin" / "sfsreport"));
  EXPECT_EQ(file_names(share / "presets", ".json"), file_names(fs::path(SFS_SOURCE_DIR) / "presets", ".json"));
  EXPECT_EQ(file_names(share / "schema"), file_names(fs::path(SFS_SOURCE_DIR) / "report" / "schema", ".schema.json"));
  EXPECT_EQ(file_names(share / "templates"), file_names(fs::path(SFS_SOURCE_DIR) / "templates"));
  for (const char* doc : {"README.md", "docs/design.md", "docs/validation.md", "bench/README.md", "scripts/validate_json.py"})
    EXPECT_TRUE(fs::is_regular_file(share / doc)) << doc;
  EXPECT_EQ(fs::is_regular_file(tmp / "prefix" / "share" / "man" / "man1" / "sfsreport.1.gz"), SFS_MAN_PAGE_BUILT != 0);

  // Moved as a whole (the prefix it was installed to is gone), run from an unrelated folder.
  fs::create_directories(tmp / "moved");
  fs::rename(tmp / "prefix", tmp / "moved" / "tree");
  const fs::path bin = tmp / "moved" / "tree" / "bin" / "sfsreport";
  fs::create_directories(tmp / "elsewhere");
  const auto built = run_from(tmp / "elsewhere", bin, "build -p ci -o run");
  ASSERT_EQ(built.exit_code, 0) << built.output;
  ASSERT_TRUE(fs::is_regular_file(tmp / "elsewhere" / "run" / "report.json"));
  ASSERT_TRUE(fs::is_regular_file(tmp / "elsewhere" / "run" / "index.html"));
  if (!sfs::test::jsonschema_available()) GTEST_SKIP() << "python3-jsonschema missing: the report was not validated";
  const fs::path moved_share = tmp / "moved" / "tree" / "share" / "sfsreport";
  const auto v = run_command("/usr/bin/python3 " + shell_quoted(moved_share / "scripts" / "validate_json.py") + " " +
                             shell_quoted(moved_share / "schema" / "report.schema.json") + " " + shell_quoted(tmp / "elsewhere" / "run" / "report.json"));
  EXPECT_EQ(v.exit_code, 0) << v.output;
}

TEST(Install, AMissingDataFolderIsAClearErrorNotAFallBack) {
  TempDir tmp;
  const auto inst = install_into(tmp / "prefix");
  ASSERT_EQ(inst.exit_code, 0) << inst.output;
  const fs::path bin = tmp / "prefix" / "bin" / "sfsreport";
  const fs::path presets = tmp / "prefix" / "share" / "sfsreport" / "presets";
  fs::remove_all(presets);
  // The build and source trees still hold presets: the binary must not find them.
  const auto listed = run_from(tmp.path(), bin, "presets list");
  EXPECT_EQ(listed.exit_code, 2) << listed.output;
  EXPECT_NE(listed.output.find(presets.string()), std::string::npos) << listed.output;
  const auto built = run_from(tmp.path(), bin, "build -p ci -o run");
  EXPECT_EQ(built.exit_code, 2) << built.output;
  EXPECT_NE(built.output.find("preset 'ci'"), std::string::npos) << built.output;
  EXPECT_NE(built.output.find(presets.string()), std::string::npos) << built.output;
  EXPECT_FALSE(fs::exists(tmp / "run")) << "nothing is written before the preset is read";
  // SFS_PRESETS_DIR still names a folder of presets of one's own.
  const auto env = run_command("cd " + shell_quoted(tmp.path()) + " && SFS_PRESETS_DIR=" + shell_quoted(fs::path(SFS_SOURCE_DIR) / "presets") +
                               " " + shell_quoted(bin) + " presets list");
  EXPECT_EQ(env.exit_code, 0) << env.output;
  EXPECT_NE(env.output.find("quick"), std::string::npos) << env.output;
  const auto bad_env = run_command("cd " + shell_quoted(tmp.path()) + " && SFS_PRESETS_DIR=" + shell_quoted(tmp / "nowhere") + " " +
                                   shell_quoted(bin) + " presets show quick");
  EXPECT_EQ(bad_env.exit_code, 2) << bad_env.output;
  EXPECT_NE(bad_env.output.find("SFS_PRESETS_DIR"), std::string::npos) << bad_env.output;
}

TEST(Install, TheInstalledBinaryNamesNoSourceOrBuildPath) {
  TempDir tmp;
  const auto inst = install_into(tmp / "prefix");
  ASSERT_EQ(inst.exit_code, 0) << inst.output;
  std::ifstream in(tmp / "prefix" / "bin" / "sfsreport", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  for (const std::string& path : {std::string(SFS_SOURCE_DIR), fs::canonical(SFS_BUILD_DIR).string()})
    EXPECT_EQ(bytes.find(path), std::string::npos) << "the binary holds " << path;
}

TEST(Package, TheDebianPackageDeclaresItsDependenciesAndHoldsBinaryDataAndManPage) {
  if (!SFS_MAN_PAGE_BUILT) GTEST_SKIP() << "configured with SFS_MAN_PAGE=OFF: a package without its man page is not checked";
  for (const char* tool : {"cpack", "dpkg-deb", "dpkg-shlibdeps", "file", "objdump", "apt-cache"})
    if (run_command(std::string("command -v ") + tool).exit_code != 0) GTEST_SKIP() << tool << " missing (scripts/install-deps.sh)";
  TempDir tmp;
  const fs::path cpack = fs::path(SFS_CMAKE).parent_path() / "cpack";
  const auto made = run_command("cd " + shell_quoted(tmp.path()) + " && " + shell_quoted(cpack) + " -G DEB --config " +
                                shell_quoted(fs::path(SFS_BUILD_DIR) / "CPackConfig.cmake") + " -B " + shell_quoted(tmp / "out"));
  ASSERT_EQ(made.exit_code, 0) << made.output;
  std::string deb;
  for (const auto& e : fs::directory_iterator(tmp / "out"))
    if (e.path().extension() == ".deb") deb = e.path().string();
  ASSERT_FALSE(deb.empty()) << made.output;
  EXPECT_EQ(fs::path(deb).filename().string().rfind("sfsreport_", 0), 0u) << deb;
  const auto checked = run_command("bash " + shell_quoted(fs::path(SFS_SOURCE_DIR) / "scripts" / "check_package.sh") + " " + shell_quoted(deb) +
                                   " " + shell_quoted(SFS_SOURCE_DIR));
  EXPECT_EQ(checked.exit_code, 0) << checked.output;
  std::cout << checked.output;
}
