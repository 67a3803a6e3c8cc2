// The LAMMPS back end end to end (Debian's lmp): `lammps export` of the ci preset from
// a packing settled by the engine, the deck run by lmp, `lammps import` of its dumps,
// compared with the engine's own fields of the same preset and packing. Both drives
// start with relaxed tangential springs (a data file cannot carry them), so the two runs
// are the same trajectory and the fields must agree to round-off.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <numbers>
#include <sstream>
#include <unistd.h>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/fields.hpp"
#include "core/preset.hpp"
#include "core/run_folder.hpp"
#include "lammps_dumps.hpp"
#include "lammps_runner.hpp"
#include "sim/cell_builder.hpp"
#include "cg/coarse_grainer.hpp"
#include "lammps/deck.hpp"
#include "lammps/import.hpp"
#include "sim/preset_checks.hpp"
#include "sim/sampler.hpp"
#include "test_util.hpp"

namespace {

namespace fs = std::filesystem;
using sfs::test::TempDir;

// 400 driven steps, a sample every 40.
const std::vector<std::string> short_drive = {"run.duration=0.1", "sampling.t_start=0", "sampling.t_end=0.1",
                                              "sampling.every=40", "run.thermo_every=200"};
// A small cylindrical cell (the LAMMPS cross-check's): disc of radius 4 d turning at 0.1 rad/t0.
const std::vector<std::string> small_cylinder = {"geometry.type=cylindrical", "geometry.cylindrical.split_radius=4",
                                                 "geometry.cylindrical.outer_radius=6.5", "geometry.grains=500",
                                                 "geometry.box_height=14", "material.polydispersity=0.15",
                                                 "driving.omega=0.1"};

std::string set_args(const std::vector<std::string>& overrides) {
  std::string out;
  for (const auto& o : overrides) out += " --set " + o;
  return out;
}

sfs::Preset short_preset(std::vector<std::string> extra = {}) {
  extra.insert(extra.end(), short_drive.begin(), short_drive.end());
  return sfs::sim::validated_preset(sfs::load_preset_json("ci", extra));
}

/// The engine's fields of the drive from the settled packing, its tangential springs relaxed.
sfs::Fields engine_fields(const sfs::Preset& p, const fs::path& settled) {
  sfs::sim::System loaded(sfs::sim::system_config(p));
  (void)loaded.load(settled);
  sfs::sim::System s(loaded.config());
  s.particles() = loaded.particles();
  s.reset_time();
  sfs::sim::set_driving(s, p);
  s.setup();
  const auto steps = sfs::sim::sampling_steps(p);
  std::unique_ptr<sfs::cg::CoarseGrainer> grainer;
  std::vector<sfs::cg::GrainPoint> grains;
  std::vector<sfs::cg::ContactSegment> contacts;
  while (s.steps() < steps.total) {
    s.step();
    if (!steps.sampled(s.steps())) continue;
    if (!grainer) grainer = std::make_unique<sfs::cg::CoarseGrainer>(sfs::cg::CoarseGrainer::for_preset(p, sfs::sim::pile_top(s) + p.sampling.bin, sfs::sim::block_plan(p)));
    sfs::sim::collect_sample(s, grains, contacts);
    grainer->add_sample(grains, contacts, s.time());
  }
  return grainer->fields();
}

/// Settles the preset in the engine (DIR/eng), exports a deck from that packing (DIR/lmp)
/// and runs it in lmp; empty on success, else what failed.
std::string engine_then_lammps(const fs::path& d, const std::vector<std::string>& extra) {
  std::vector<std::string> all = extra;
  all.insert(all.end(), short_drive.begin(), short_drive.end());
  // A fixed packing (the engine gives the same bits on any thread count; one thread
  // keeps the run light): a packing with a sliding contact within the damping lag of its
  // cap would make the comparison inexact there (lammps/import.hpp).
  auto r = sfs::test::run_sfsreport("simulate -q -j 1 -p ci -o " + (d / "eng").string() + set_args(all));
  if (r.exit_code != 0) return "simulate: " + r.output;
  r = sfs::test::run_sfsreport("lammps export -q -p ci -o " + (d / "lmp").string() + set_args(all) + " --from " + (d / "eng").string());
  if (r.exit_code != 0) return "export: " + r.output;
  const std::string cmd = "cd '" + (d / "lmp").string() + "' && lmp -in deck.in -log log.lammps -screen none";
  if (std::system(cmd.c_str()) != 0) return "lmp failed; see " + (d / "lmp" / "log.lammps").string();
  return "";
}

/// Every required field of `theirs` equals `ours` to round-off (printing the level reached).
/// `copies`: theirs is the full cell of our sector, whose grain counts are that many times ours;
/// `contact_tolerance`: the contact stress's, relative, where the import's one inexact case
/// applies (lammps/import.hpp: a sliding contact whose damping lag raised its cap, up to ~1e-5
/// of its force).
void expect_round_off(const sfs::Fields& ours, const sfs::Fields& theirs, double copies = 1.0, double contact_tolerance = 1e-9) {
  EXPECT_EQ(theirs.samples, ours.samples);
  ASSERT_EQ(theirs.grid.x, ours.grid.x);
  ASSERT_EQ(theirs.grid.z, ours.grid.z);
  for (const char* name : {"grain_samples", "packing_fraction", "velocity", "stress_contact", "stress_kinetic"}) {
    const auto& a = ours.arrays.at(name).values();
    const auto& b = theirs.arrays.at(name).values();
    ASSERT_EQ(a.size(), b.size()) << name;
    const double per_copy = name == std::string("grain_samples") ? 1.0 / copies : 1.0;  // counts, not densities
    double diff = 0.0, scale = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k)
      diff = std::max(diff, std::fabs(a[k] - per_copy * b[k])), scale = std::max(scale, std::fabs(a[k]));
    std::cout << name << ": max |LAMMPS - engine| " << diff << " (max |value| " << scale << ")\n";
    // Round-off: the two engines differ in summation order (1 ulp per operation), grown
    // through 400 steps of contact dynamics and summed over bins (see the output above
    // for the level reached: ~1e-14 relative). A wrong force, branch or half kick gives
    // 1e-6 relative or more (measured on the linear cell: importing LAMMPS's end-of-step
    // forces as they are gives |d sigma| 4e-5 on |sigma| 10; walls at rest in the data
    // file, 7e-5).
    EXPECT_LE(diff, (name == std::string("stress_contact") ? contact_tolerance : 1e-9) * scale) << name;
  }
}

class LammpsScaleOut : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    if (!sfs::test::have_lammps()) return;
    dir_ = std::make_unique<TempDir>();
    // A failure here is reported by each test (gtest would report the suite as skipped).
    setup_error_ = engine_then_lammps(dir_->path(), {});
  }
  static void TearDownTestSuite() { dir_.reset(); }
  void SetUp() override {
    if (!sfs::test::have_lammps()) GTEST_SKIP() << "lmp (Debian package lammps) not installed";
    ASSERT_TRUE(setup_error_.empty()) << setup_error_;
  }
  static inline std::string setup_error_;
  static fs::path lmp() { return dir_->path() / "lmp"; }
  static fs::path eng() { return dir_->path() / "eng"; }
  /// A copy of the deck folder with its dumps, for tests that spoil them.
  static fs::path copy(const std::string& name) {
    const fs::path to = dir_->path() / name;
    fs::remove_all(to);
    fs::copy(lmp(), to, fs::copy_options::recursive);
    fs::remove(to / "fields.h5");
    return to;
  }
  static std::unique_ptr<TempDir> dir_;
};
std::unique_ptr<TempDir> LammpsScaleOut::dir_;

TEST_F(LammpsScaleOut, ImportedFieldsMatchTheEngineToRoundOff) {
  const auto r = sfs::test::run_sfsreport("lammps import -q " + lmp().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const sfs::Fields ours = engine_fields(short_preset(), eng() / "checkpoints" / "settled.ckpt");
  const sfs::Fields theirs = sfs::read_fields(lmp() / "fields.h5");
  EXPECT_EQ(theirs.samples, 10);
  expect_round_off(ours, theirs);
}



TEST(LammpsScaleOutCylinder, ImportedFieldsMatchTheEngineToRoundOff) {
  if (!sfs::test::have_lammps()) GTEST_SKIP() << "lmp (Debian package lammps) not installed";
  TempDir dir;
  const auto failed = engine_then_lammps(dir.path(), small_cylinder);
  ASSERT_TRUE(failed.empty()) << failed;
  const auto r = sfs::test::run_sfsreport("lammps import -q " + (dir / "lmp").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_round_off(engine_fields(short_preset(small_cylinder), dir / "eng" / "checkpoints" / "settled.ckpt"),
                   sfs::read_fields(dir / "lmp" / "fields.h5"));
}

TEST(LammpsScaleOutFlatWalls, ImportedFieldsMatchTheEngineToRoundOff) {
  // The ci cell with the linear preset's walls: flat side walls sliding with their plates
  // (fix wall/gran ... shear, their contacts read from the fix's per-atom output).
  if (!sfs::test::have_lammps()) GTEST_SKIP() << "lmp (Debian package lammps) not installed";
  const std::vector<std::string> flat = {"geometry.side_walls=flat"};
  TempDir dir;
  const auto failed = engine_then_lammps(dir.path(), flat);
  ASSERT_TRUE(failed.empty()) << failed;
  const auto r = sfs::test::run_sfsreport("lammps import -q " + (dir / "lmp").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The walls must be touched, or the test would not cover their contacts.
  const auto dump = sfs::read_text(sfs::test::lammps_dumps(dir / "lmp") / "atoms.dump");
  EXPECT_NE(dump.find("f_plane1[7]"), std::string::npos);
  const sfs::Fields ours = engine_fields(short_preset(flat), dir / "eng" / "checkpoints" / "settled.ckpt");
  const sfs::Fields theirs = sfs::read_fields(dir / "lmp" / "fields.h5");
  expect_round_off(ours, theirs);
  // The stress next to each wall carries the wall's contacts: without them it would be about half.
  const auto& sc = theirs.arrays.at("stress_contact").values();
  double edge = 0.0;
  for (std::size_t iz = 0; iz < theirs.grid.nz(); ++iz) edge += sc[(iz * theirs.grid.nx() + 0) * 6 + 0];
  EXPECT_GT(edge, 0.0);
}

TEST(LammpsScaleOutSector, TheFullCellRunByLammpsGivesTheSectorsFields) {
  // A quarter sector with an inner wall, settled by the engine, exported as its full cell (the
  // sector and its three turned copies), run by lmp and imported: every copy moves as the
  // sector does, so the full cell's fields, averaged over the whole ring, are the sector's own,
  // to round-off (the annuli's volumes, the seam's contacts and the export's copies with them).
  if (!sfs::test::have_lammps()) GTEST_SKIP() << "lmp (Debian package lammps) not installed";
  const std::vector<std::string> sector = {"geometry.type=cylindrical", "geometry.cylindrical.split_radius=5",
                                           "geometry.cylindrical.outer_radius=7.5", "geometry.cylindrical.sector=90",
                                           "geometry.cylindrical.inner_radius=2.5", "geometry.grains=300",
                                           "geometry.box_height=24", "driving.omega=0.3"};
  TempDir dir;
  const auto failed = engine_then_lammps(dir.path(), sector);
  ASSERT_TRUE(failed.empty()) << failed;
  const auto r = sfs::test::run_sfsreport("lammps import -q " + (dir / "lmp").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const sfs::Fields theirs = sfs::read_fields(dir / "lmp" / "fields.h5");
  EXPECT_DOUBLE_EQ(theirs.grid.extent_y, 2.0 * std::numbers::pi);
  // This sheared pile has sliding contacts whose damping lag raised their cap, which the import
  // recovers only to ~1e-5 of their force (it says how many): measured 3e-7 of the largest
  // stress here. Against the engine's own run of the same full cell the sector agrees to 2e-13.
  expect_round_off(engine_fields(short_preset(sector), dir / "eng" / "checkpoints" / "settled.ckpt"), theirs, 4.0, 1e-5);
}

TEST(LammpsExport, EveryBundledPresetExports) {
  for (const auto& name : sfs::bundled_presets()) {
    TempDir dir;
    const auto r = sfs::test::run_sfsreport("lammps export -q -p " + name + " -o " + (dir / "deck").string());
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.output;
    EXPECT_TRUE(fs::exists(dir / "deck" / "deck.in")) << name;
    EXPECT_TRUE(fs::exists(dir / "deck" / "packing.data")) << name;
  }
}

TEST_F(LammpsScaleOut, GzipDumpsGiveTheSameFields) {
  const fs::path plain = copy("plain"), gz = copy("gz");
  ASSERT_EQ(std::system(("gzip '" + (sfs::test::lammps_dumps(gz) / "atoms.dump").string() + "' '" + (sfs::test::lammps_dumps(gz) / "contacts.dump").string() + "'").c_str()), 0);
  ASSERT_TRUE(fs::exists(sfs::test::lammps_dumps(gz) / "atoms.dump.gz"));
  const sfs::Preset p = short_preset();
  (void)sfs::lammps::lammps_import(p, sfs::RunFolder(plain));
  (void)sfs::lammps::lammps_import(p, sfs::RunFolder(gz));
  const auto a = sfs::read_fields(plain / "fields.h5"), b = sfs::read_fields(gz / "fields.h5");
  for (const auto& [name, arr] : a.arrays) EXPECT_EQ(arr.values(), b.arrays.at(name).values()) << name;
  // A dump in two gzip members (what `cat a.gz b.gz` makes, cut inside a row) is one text.
  const fs::path two = copy("two_members");
  const auto text = sfs::read_text(sfs::test::lammps_dumps(two) / "atoms.dump");
  const auto half = text.size() / 2 + 7;
  sfs::write_text_atomic(two / "first", text.substr(0, half));
  sfs::write_text_atomic(two / "second", text.substr(half));
  const std::string d = two.string(), dumps = sfs::test::lammps_dumps(two).string();
  ASSERT_EQ(std::system(("gzip '" + d + "/first' '" + d + "/second' && cat '" + d + "/first.gz' '" + d + "/second.gz' > '" + dumps +
                         "/atoms.dump.gz' && rm '" + dumps + "/atoms.dump'")
                            .c_str()),
            0);
  (void)sfs::lammps::lammps_import(p, sfs::RunFolder(two));
  const auto c = sfs::read_fields(two / "fields.h5");
  for (const auto& [name, arr] : a.arrays) EXPECT_EQ(arr.values(), c.arrays.at(name).values()) << name;
}

TEST_F(LammpsScaleOut, MalformedDumpsAreRejectedNamingTheFileAndStep) {
  const sfs::Preset p = short_preset();
  const auto expect_error = [&](const fs::path& folder, const std::vector<std::string>& parts) {
    try {
      (void)sfs::lammps::lammps_import(p, sfs::RunFolder(folder));
      ADD_FAILURE() << "no error for " << folder;
    } catch (const sfs::RuntimeError& e) {
      for (const auto& s : parts) EXPECT_NE(std::string(e.what()).find(s), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(folder / "fields.h5"));
  };
  const auto text = sfs::read_text(sfs::test::lammps_dumps(lmp()) / "atoms.dump");
  // Truncated in the middle of the frame of step 200.
  {
    const fs::path d = copy("truncated");
    const auto at = text.find("ITEM: TIMESTEP\n200\n");
    ASSERT_NE(at, std::string::npos);
    sfs::write_text_atomic(sfs::test::lammps_dumps(d) / "atoms.dump", text.substr(0, at + 2000));
    expect_error(d, {"atoms.dump", "step 200", "truncated"});
  }
  // A gzip stream cut short.
  {
    const fs::path d = copy("truncated_gz");
    ASSERT_EQ(std::system(("gzip '" + (sfs::test::lammps_dumps(d) / "atoms.dump").string() + "'").c_str()), 0);
    const auto gz = sfs::read_text(sfs::test::lammps_dumps(d) / "atoms.dump.gz");
    sfs::write_text_atomic(sfs::test::lammps_dumps(d) / "atoms.dump.gz", gz.substr(0, gz.size() / 2));
    expect_error(d, {"atoms.dump.gz"});
  }
  // Garbage after the end of a gzip dump (zlib's own reader ignores it), zeros too.
  for (const std::string& tail : {std::string("garbage\n"), std::string(512, '\0')}) {
    const fs::path d = copy("garbage_gz");
    ASSERT_EQ(std::system(("gzip '" + (sfs::test::lammps_dumps(d) / "atoms.dump").string() + "'").c_str()), 0);
    const auto gz = sfs::read_text(sfs::test::lammps_dumps(d) / "atoms.dump.gz");
    sfs::write_text_atomic(sfs::test::lammps_dumps(d) / "atoms.dump.gz", gz + tail);
    expect_error(d, {"atoms.dump.gz", "after the end of the gzip stream"});
    fs::remove_all(d);
  }
  // A NUL byte inside a row (a C-string reader cut the line there and read on), plain and gzip.
  for (const bool zipped : {false, true}) {
    const fs::path d = copy(zipped ? "nul_gz" : "nul");
    const auto at = text.find("ITEM: TIMESTEP\n200\n");
    ASSERT_NE(at, std::string::npos);
    const auto row = text.find("ITEM: ATOMS", at);
    const auto in_row = text.find('\n', row) + 3;
    std::string t = text;
    t[in_row] = '\0';
    sfs::write_text_atomic(sfs::test::lammps_dumps(d) / "atoms.dump", t);
    if (zipped) {
      ASSERT_EQ(std::system(("gzip '" + (sfs::test::lammps_dumps(d) / "atoms.dump").string() + "'").c_str()), 0);
    }
    expect_error(d, {zipped ? "atoms.dump.gz" : "atoms.dump", "step 200", "NUL byte"});
  }
  // Step 200's frame of a dump: its header up to the rows' line, and its rows.
  struct Frame {
    std::string before, count_line, rows_head;
    std::vector<std::string> rows;
    std::string after;
    [[nodiscard]] std::string text() const {
      std::string t = before + std::to_string(rows.size()) + "\n" + rows_head;
      for (const auto& r : rows) t += r + "\n";
      return t + after;
    }
  };
  const auto frame_200 = [](const std::string& t, const std::string& count_item, const std::string& rows_item) {
    Frame f;
    const auto a = t.find("ITEM: TIMESTEP\n200\n");
    EXPECT_NE(a, std::string::npos);
    auto b = t.find("ITEM: TIMESTEP\n", a + 1);
    if (b == std::string::npos) b = t.size();
    const auto c = t.find(count_item + "\n", a) + count_item.size() + 1;
    const auto c_end = t.find('\n', c) + 1;
    f.before = t.substr(0, c);
    const auto head_end = t.find('\n', t.find(rows_item, c_end)) + 1;
    f.rows_head = t.substr(c_end, head_end - c_end);
    for (auto at_row = head_end; at_row < b;) {
      const auto e = t.find('\n', at_row);
      f.rows.push_back(t.substr(at_row, e - at_row));
      at_row = e + 1;
    }
    f.after = t.substr(b);
    return f;
  };
  const auto fields_of = [](const std::string& row) {
    std::istringstream in(row);
    std::vector<std::string> v;
    for (std::string w; in >> w;) v.push_back(w);
    return v;
  };
  const auto contacts_text = sfs::read_text(sfs::test::lammps_dumps(lmp()) / "contacts.dump");
  // A touching pair missing from the contacts dump: its row taken out, the count mended
  // (the pair pressing hardest, so it touches beyond round-off).
  {
    const fs::path d = copy("missing_contact");
    Frame c = frame_200(contacts_text, "ITEM: NUMBER OF ENTRIES", "ITEM: ENTRIES");
    ASSERT_GT(c.rows.size(), 10u);
    std::size_t hardest = 0;
    for (std::size_t k = 0; k < c.rows.size(); ++k)
      if (std::fabs(std::stod(fields_of(c.rows[k])[2])) > std::fabs(std::stod(fields_of(c.rows[hardest])[2]))) hardest = k;
    const auto ids = fields_of(c.rows[hardest]);
    c.rows.erase(c.rows.begin() + static_cast<std::ptrdiff_t>(hardest));
    sfs::write_text_atomic(sfs::test::lammps_dumps(d) / "contacts.dump", c.text());
    const std::string lo = std::to_string(std::min(std::stol(ids[0]), std::stol(ids[1]))),
                      hi = std::to_string(std::max(std::stol(ids[0]), std::stol(ids[1])));
    expect_error(d, {"contacts.dump", "step 200", "atoms " + lo + " and " + hi, "lists no contact"});
  }
  // Coincident grains: a free grain moved onto another, its own contacts taken out of the
  // contacts dump (so that none of them is the first thing wrong).
  {
    const fs::path d = copy("coincident");
    Frame at = frame_200(text, "ITEM: NUMBER OF ATOMS", "ITEM: ATOMS");
    std::vector<std::size_t> free_rows;
    for (std::size_t k = 0; k < at.rows.size() && free_rows.size() < 2; ++k)
      if (fields_of(at.rows[k])[1] == "1") free_rows.push_back(k);
    ASSERT_EQ(free_rows.size(), 2u);
    auto moved = fields_of(at.rows[free_rows[0]]);
    const auto onto = fields_of(at.rows[free_rows[1]]);
    for (int c = 4; c <= 6; ++c) moved[static_cast<std::size_t>(c)] = onto[static_cast<std::size_t>(c)];
    std::string row;
    for (const auto& w : moved) row += (row.empty() ? "" : " ") + w;
    at.rows[free_rows[0]] = row;
    sfs::write_text_atomic(sfs::test::lammps_dumps(d) / "atoms.dump", at.text());
    Frame c = frame_200(contacts_text, "ITEM: NUMBER OF ENTRIES", "ITEM: ENTRIES");
    std::erase_if(c.rows, [&](const std::string& r) {
      const auto v = fields_of(r);
      return v[0] == moved[0] || v[1] == moved[0];
    });
    sfs::write_text_atomic(sfs::test::lammps_dumps(d) / "contacts.dump", c.text());
    expect_error(d, {"contacts.dump", "step 200", "beyond integration.max_overlap", "coincident"});
  }
  // The contacts dump lacks a frame the atoms dump has.
  {
    const fs::path d = copy("inconsistent");
    const auto c = sfs::read_text(sfs::test::lammps_dumps(lmp()) / "contacts.dump");
    const auto a = c.find("ITEM: TIMESTEP\n120\n"), b = c.find("ITEM: TIMESTEP\n160\n");
    ASSERT_NE(b, std::string::npos);
    sfs::write_text_atomic(sfs::test::lammps_dumps(d) / "contacts.dump", c.substr(0, a) + c.substr(b));
    expect_error(d, {"inconsistent dumps", "step 120", "step 160"});
  }
  // A dump of something else: a column missing.
  {
    const fs::path d = copy("foreign");
    std::string t = text;
    for (std::size_t pos = 0; (pos = t.find(" tqx tqy tqz", pos)) != std::string::npos;) t.replace(pos, 12, "");
    sfs::write_text_atomic(sfs::test::lammps_dumps(d) / "atoms.dump", t);
    expect_error(d, {"atoms.dump", "step 40", "no column 'tqx'"});
  }
  // No dumps at all: the message says how to make them.
  {
    const fs::path d = copy("empty");
    fs::remove_all(d / "dumps");
    expect_error(d, {"lmp -in deck.in"});
  }
}

TEST_F(LammpsScaleOut, TheDeckRunsUnchangedOnTwoMpiRanks) {
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun (package openmpi-bin) not installed";
  const fs::path serial = copy("serial"), mpi = copy("mpi");
  fs::remove_all(mpi / "dumps");
  const std::string root = ::geteuid() == 0 ? "--allow-run-as-root " : "";
  const std::string cmd = "cd '" + mpi.string() + "' && mpirun " + root + "--oversubscribe -np 2 lmp -in deck.in -log log.lammps -screen none >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "mpirun failed; see " << (mpi / "log.lammps");
  EXPECT_NE(sfs::read_text(mpi / "log.lammps").find("on 2 procs"), std::string::npos);
  const sfs::Preset p = short_preset();
  (void)sfs::lammps::lammps_import(p, sfs::RunFolder(serial));
  (void)sfs::lammps::lammps_import(p, sfs::RunFolder(mpi));
  const auto a = sfs::read_fields(serial / "fields.h5"), b = sfs::read_fields(mpi / "fields.h5");
  for (const char* name : {"packing_fraction", "velocity", "stress_contact", "stress_kinetic"}) {
    const auto& x = a.arrays.at(name).values();
    const auto& y = b.arrays.at(name).values();
    double diff = 0.0, scale = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) diff = std::max(diff, std::fabs(x[k] - y[k])), scale = std::max(scale, std::fabs(x[k]));
    EXPECT_LE(diff, 1e-9 * scale) << name;  // two ranks sum in another order: round-off only
  }
}

TEST(LammpsExport, DeckOfAnUnsettledPresetSettlesAndNamesEveryDump) {
  TempDir dir;
  const auto r = sfs::test::run_sfsreport("lammps export -q -p linear-paper -o " + dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto deck = sfs::read_text(dir / "deck.in");
  // Its dumps go to the folder named for its data file (lammps/deck.hpp), which the deck makes.
  const std::string dumps = "dumps/" + sfs::sha256_file(dir / "packing.data").substr(0, 16);
  for (const std::string& s : {"shell           mkdir dumps " + dumps, "dump            atoms all custom 1000 " + dumps + "/atoms.dump",
                              "dump            contacts all local 1000 " + dumps + "/contacts.dump",
                              "write_dump      all custom " + dumps + "/start.dump id x y z modify sort id format float %.17g"})
    EXPECT_NE(deck.find(s), std::string::npos) << s;
  for (const char* s : {"fix             settled free halt", "write_data      settled.data", "reset_timestep  0",
                        "pair_style gran/hertz/history 400000 114285.71428571428 100 0 0.5 0", "boundary        f p f",
                        "property/local patom1 patom2",
                        "timestep        0.0001", "processors      * 1 1"})
    EXPECT_NE(deck.find(s), std::string::npos) << s;
  EXPECT_TRUE(fs::exists(dir / "packing.data"));
  EXPECT_TRUE(fs::exists(dir / "preset.json"));
  // --from a folder that is not there is refused as bad input, naming it; one without a
  // settled packing, naming the packing. (Beside the deck's folder: nothing nests in a run's.)
  TempDir other;
  auto bad = sfs::test::run_sfsreport("lammps export -q -p ci -o " + (other / "x").string() + " --from " + (other / "nowhere").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("nowhere' is not a folder"), std::string::npos) << bad.output;
  fs::create_directories(other / "unsettled");
  sfs::write_text_atomic(other / "unsettled" / "run.log", "sfsreport 0.1.0: simulate in unsettled\n");
  bad = sfs::test::run_sfsreport("lammps export -q -p ci -o " + (other / "y").string() + " --from " + (other / "unsettled").string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("unsettled"), std::string::npos) << bad.output;
}

TEST(LammpsExport, SectorPresetIsExportedAsItsFullCellAndSaysSo) {
  // LAMMPS has no angular periodic boundary: the 45-degree sector of `cylindrical` goes out as its
  // full cell, eight copies of the sector's walls and grains, and preset.json is that cell's.
  TempDir dir;
  // The note is for a user at a terminal: CI=true (as CI sets it) keeps info lines off it, so it is unset here.
  const auto r = sfs::test::run_sfsreport("lammps export -p cylindrical --set geometry.grains=2000 -o " + dir.path().string(), "env -u CI");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("45-degree sector"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("full 360-degree cell"), std::string::npos) << r.output;
  const auto deck = sfs::read_text(dir / "deck.in");
  EXPECT_NE(deck.find("# NOTE: preset 'cylindrical' is a 45-degree sector"), std::string::npos);
  const auto preset = nlohmann::json::parse(sfs::read_text(dir / "preset.json"));
  EXPECT_EQ(preset.at("geometry").at("grains").get<int>(), 16000);
  EXPECT_EQ(preset.at("geometry").at("cylindrical").at("sector").get<double>(), 360.0);
  EXPECT_EQ(preset.at("geometry").at("cylindrical").at("tiled_from").get<double>(), 45.0);
  // That preset builds, grain for grain, the cell the data file holds (what import checks).
  const sfs::sim::System full = sfs::sim::build_cell(sfs::parse_preset(preset));
  // The data file: eight copies of the sector's grains, ids unique, every copy turned by 45 degrees.
  const sfs::Preset sector = sfs::sim::validated_preset(sfs::load_preset_json("cylindrical", {"geometry.grains=2000"}));
  const sfs::sim::System cell = sfs::sim::build_cell(sector);
  std::ifstream data(dir / "packing.data");
  std::string line;
  std::size_t atoms = 0;
  while (std::getline(data, line))
    if (line.find(" atoms") != std::string::npos) atoms = std::stoul(line);
  EXPECT_EQ(atoms, 8 * cell.particles().size());
  data.clear(), data.seekg(0);
  std::map<std::int64_t, std::array<double, 3>> at;
  while (std::getline(data, line) && line.rfind("Atoms", 0) != 0) {}
  std::getline(data, line);
  while (std::getline(data, line) && !line.empty()) {
    std::istringstream row(line);
    std::int64_t id;
    int type;
    double dia, rho, x, y, z;
    row >> id >> type >> dia >> rho >> x >> y >> z;
    EXPECT_TRUE(at.emplace(id - 1, std::array<double, 3>{x, y, z}).second) << "id " << id << " twice";
  }
  ASSERT_EQ(at.size(), atoms);
  ASSERT_EQ(full.particles().size(), atoms);
  for (std::size_t i = 0; i < atoms; ++i) EXPECT_TRUE(at.count(full.particles().id[i])) << "id " << full.particles().id[i];
  const auto n = static_cast<std::int64_t>(cell.particles().size());
  for (std::int64_t i = 0; i < n; i += 97)
    for (int m = 1; m < 8; ++m) {
      const auto& a = at.at(i), &b = at.at(i + m * n);
      const double turn = std::atan2(b[1], b[0]) - std::atan2(a[1], a[0]);
      EXPECT_NEAR(std::remainder(turn - m * std::numbers::pi / 4, 2 * std::numbers::pi), 0.0, 1e-12) << i << " copy " << m;
      EXPECT_NEAR(std::hypot(a[0], a[1]), std::hypot(b[0], b[1]), 1e-12);
      EXPECT_EQ(a[2], b[2]);
    }
}

}  // namespace
