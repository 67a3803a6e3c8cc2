// Reliability of `lammps import` (README, "Reliability"): a dump is trusted for nothing. The
// dumps here are written by the test, from the packing `lammps export` wrote for a small ci
// preset (its grains at rest, no contacts), so that every frame is valid but for the one
// defect each case puts in; the valid set imports, so each refusal is the defect's.
#include <gtest/gtest.h>

#include <algorithm>

#include <tuple>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <sys/stat.h>

#include "core/atomic_file.hpp"
#include "core/preset.hpp"
#include "core/sha256.hpp"
#include "lammps_dumps.hpp"
#include "reliability_fixture.hpp"
#include "test_util.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string g17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

/// A deck folder of the small ci preset and dumps of its sampled steps, as text to edit.
struct Deck {
  fs::path dir;
  long atoms = 0;
  std::vector<long> steps;            ///< the sampled steps
  std::string box;                    ///< the three bound lines of packing.data
  std::vector<std::string> rows;      ///< one atom row each (id ... tqz), at rest, at driven time 0
  std::string atom_columns, contact_columns;
  double dt = 0, half = 0, ly = 0;    ///< the time step, V/2 and the periodic length along y

  /// Row k as frame f has it: free grains at rest, wall grains moved with the drive (the
  /// linear cell's parts 1 and 3 at -V/2 along y, 2 and 4 at +V/2; written out here, not
  /// taken from the engine, as the independent reference the import is checked against).
  [[nodiscard]] std::string row(std::size_t f, long k) const {
    const std::string& r = rows[static_cast<std::size_t>(k)];
    std::istringstream in(r);
    std::vector<std::string> cols;
    for (std::string w; in >> w;) cols.push_back(w);
    const int part = std::stoi(cols[1]) - 1;
    if (part == 0) return r;
    const double t = static_cast<double>(steps[f]) * dt, v = (part == 1 || part == 3) ? -half : half;
    double y = std::stod(cols[5]) + v * t;
    if (!(y >= 0 && y < ly)) y -= ly * std::floor(y / ly);
    cols[5] = g17(y);
    cols[8] = g17(v);  // fix move sets the velocity too
    std::string out;
    for (const auto& w : cols) out += (out.empty() ? "" : " ") + w;
    return out;
  }

  /// The atoms dump: one frame per sampled step.
  [[nodiscard]] std::string atoms_dump() const {
    std::string t;
    for (const long s : steps) {
      t += "ITEM: TIMESTEP\n" + std::to_string(s) + "\nITEM: NUMBER OF ATOMS\n" + std::to_string(atoms) +
           "\nITEM: BOX BOUNDS ff pp ff\n" + box + "ITEM: ATOMS " + atom_columns + "\n";
      for (long k = 0; k < atoms; ++k) t += row(static_cast<std::size_t>(&s - steps.data()), k) + "\n";
    }
    return t;
  }
  /// The contacts dump: no contact (grains at rest on a poured lattice do not touch).
  [[nodiscard]] std::string contacts_dump() const {
    std::string t;
    for (const long s : steps)
      t += "ITEM: TIMESTEP\n" + std::to_string(s) + "\nITEM: NUMBER OF ENTRIES\n0\nITEM: BOX BOUNDS ff pp ff\n" + box +
           "ITEM: ENTRIES " + contact_columns + "\n";
    return t;
  }
  /// The line (1-based) of row k (0-based) of the atoms dump's frame f.
  [[nodiscard]] long atom_line(std::size_t f, long k) const { return static_cast<long>(f) * (9 + atoms) + 10 + k; }
  /// The drive's first frame (write_dump at driven step 0): every atom where the packing has it.
  [[nodiscard]] std::string start_dump() const {
    std::string t = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n" + std::to_string(atoms) + "\nITEM: BOX BOUNDS ff pp ff\n" + box +
                    "ITEM: ATOMS id x y z\n";
    for (const auto& r : rows) {
      std::istringstream in(r);
      std::vector<std::string> cols;
      for (std::string w; in >> w;) cols.push_back(w);
      t += cols[0] + " " + cols[4] + " " + cols[5] + " " + cols[6] + "\n";
    }
    return t;
  }
  void write(const std::string& atoms_text, const std::string& contacts_text) const {
    fs::create_directories(sfs::test::lammps_dumps(dir));
    fs::remove(sfs::test::lammps_dumps(dir) / "atoms.dump");
    sfs::write_text_atomic(sfs::test::lammps_dumps(dir) / "atoms.dump", atoms_text);
    sfs::write_text_atomic(sfs::test::lammps_dumps(dir) / "contacts.dump", contacts_text);
    sfs::write_text_atomic(sfs::test::lammps_dumps(dir) / "start.dump", start_dump());
    // The deck settles the poured cell and writes settled.data, the packing its drive starts
    // from: here the poured lattice as it is (its grains at rest, not touching).
    if (!fs::exists(dir / "settled.data")) fs::copy_file(dir / "packing.data", dir / "settled.data");
  }
};

/// The columns of a `dump NAME ...` line of deck.in, after its file name.
std::string dump_columns(const std::string& deck, const std::string& name) {
  const auto at = deck.find("dump            " + name + " ");
  std::istringstream line(deck.substr(at, deck.find('\n', at) - at));
  std::string w, cols;
  for (int k = 0; k < 6 && line >> w; ++k) {
  }
  while (line >> w) cols += (cols.empty() ? "" : " ") + w;
  return cols;
}

Deck make_deck(const fs::path& dir) {
  Deck d;
  d.dir = dir;
  std::vector<std::string> args = {"--quiet", "lammps", "export"};
  const auto preset = sfs::test::small_ci_preset();
  args.insert(args.end(), preset.begin(), preset.end());
  args.insert(args.end(), {"-o", dir.string()});
  const auto e = sfs::test::run_binary(args);
  if (e.exit_code != 0) throw std::runtime_error("lammps export failed: " + e.output);
  const std::string deck = sfs::read_text(dir / "deck.in");
  d.atom_columns = dump_columns(deck, "atoms");
  d.contact_columns = dump_columns(deck, "contacts");
  // The sampled steps, as the engine and the deck take them (sim::sampling_steps).
  const json p = json::parse(sfs::read_text(dir / "preset.json"));
  const double dt = p.at("integration").at("dt");
  const long every = p.at("sampling").at("every");
  const long first = static_cast<long>(std::ceil(p.at("sampling").at("t_start").get<double>() / dt - 1e-9));
  const long last = static_cast<long>(std::floor(p.at("sampling").at("t_end").get<double>() / dt + 1e-9));
  for (long s = (std::max(first, 1L) + every - 1) / every * every; s <= last; s += every) d.steps.push_back(s);
  d.dt = dt, d.half = 0.5 * p.at("driving").at("velocity").get<double>(), d.ly = p.at("geometry").at("linear").at("length_y").get<double>();
  // packing.data: "N atoms", the box, then "Atoms # sphere" rows "id type diameter density x y z".
  std::ifstream in(dir / "packing.data");
  for (std::string line; std::getline(in, line);) {
    if (line.find(" atoms") != std::string::npos && d.atoms == 0) d.atoms = std::stol(line);
    if (line.find("lo ") != std::string::npos && line.find("hi") != std::string::npos) {
      std::istringstream b(line);
      double lo = 0, hi = 0;
      b >> lo >> hi;
      d.box += g17(lo) + " " + g17(hi) + "\n";
    }
    if (line.starts_with("Atoms")) {
      std::getline(in, line);  // blank
      for (long k = 0; k < d.atoms && std::getline(in, line); ++k) {
        std::istringstream a(line);
        long id = 0, type = 0;
        double dia = 0, rho = 0, x = 0, y = 0, z = 0;
        a >> id >> type >> dia >> rho >> x >> y >> z;
        const double r = 0.5 * dia, m = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
        d.rows.push_back(std::to_string(id) + " " + std::to_string(type) + " " + g17(r) + " " + g17(m) + " " + g17(x) + " " +
                         g17(y) + " " + g17(z) + " 0 0 0 0 0 0 0 0 0 0 0 0");
      }
      break;
    }
  }
  return d;
}

/// Replaces the n-th (0-based) occurrence of `what` in t.
std::string replace_nth(std::string t, const std::string& what, const std::string& with, int n = 0) {
  std::size_t at = 0;
  for (int k = 0; k <= n; ++k) at = t.find(what, k == 0 ? 0 : at + 1);
  if (at == std::string::npos) throw std::runtime_error("no '" + what + "' to replace");
  return t.replace(at, what.size(), with);
}

/// Row k of frame f of an atoms dump with column c (0-based) set to `value`.
std::string with_value(const Deck& d, std::string t, std::size_t f, long k, int c, const std::string& value) {
  const std::string original = d.row(f, k);
  std::istringstream row(original);
  std::vector<std::string> cols;
  for (std::string w; row >> w;) cols.push_back(w);
  cols[static_cast<std::size_t>(c)] = value;
  std::string edited;
  for (const auto& w : cols) edited += (edited.empty() ? "" : " ") + w;
  // The row's text in frame f: find the frame, then the row within it.
  const std::string head = "ITEM: TIMESTEP\n" + std::to_string(d.steps[f]) + "\n";
  const auto frame = t.find(head);
  const auto at = t.find("\n" + original + "\n", frame);
  return t.replace(at + 1, original.size(), edited);
}

/// Row k of frame f of an atoms dump with several columns (0-based) set.
std::string with_values(const Deck& d, std::string t, std::size_t f, long k, const std::vector<std::pair<int, std::string>>& values) {
  const std::string original = d.row(f, k);
  std::istringstream row(original);
  std::vector<std::string> cols;
  for (std::string w; row >> w;) cols.push_back(w);
  for (const auto& [c, v] : values) cols[static_cast<std::size_t>(c)] = v;
  std::string edited;
  for (const auto& w : cols) edited += (edited.empty() ? "" : " ") + w;
  const auto frame = t.find("ITEM: TIMESTEP\n" + std::to_string(d.steps[f]) + "\n");
  const auto at = t.find("\n" + original + "\n", frame);
  return t.replace(at + 1, original.size(), edited);
}

/// contacts with `rows` ("i j fn ft1 ft2 ft3" lines) as the first frame's entries.
std::string with_contacts(const Deck& d, const std::string& contacts, const std::vector<std::string>& rows) {
  std::string text;
  for (const auto& r : rows) text += r + "\n";
  std::string t = replace_nth(contacts, "ENTRIES\n0\n", "ENTRIES\n" + std::to_string(rows.size()) + "\n");
  return t.insert(t.find(d.contact_columns) + d.contact_columns.size() + 1, text);
}

}  // namespace

TEST(ReliabilityLammps, AnImportTrustsItsDumpsForNothing) {
  sfs::test::TempDir tmp;
  const Deck d = make_deck(tmp / "deck");
  ASSERT_GT(d.atoms, 100);
  ASSERT_EQ(d.rows.size(), static_cast<std::size_t>(d.atoms));
  ASSERT_GE(d.steps.size(), 3u);
  const std::string atoms = d.atoms_dump(), contacts = d.contacts_dump();
  const auto import = [&] { return sfs::test::run_binary_within(60, {"lammps", "import", d.dir.string()}); };
  // The valid dumps import: what each case below breaks is all that is wrong.
  d.write(atoms, contacts);
  auto r = import();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string fields = sfs::sha256_file(d.dir / "fields.h5");
  const std::string n = std::to_string(d.atoms), s0 = std::to_string(d.steps[0]), s1 = std::to_string(d.steps[1]);
  // The box's lines (x, y, z: "lo hi") with one replaced; x's lo moved 0.25 d inward; z's hi
  // one double lower (within check_box's tolerance, and inside the walls).
  const auto box_lines = [&] {
    std::vector<std::string> lines;
    std::istringstream in(d.box);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
  }();
  const auto every = [](std::string t, const std::string& what, const std::string& with) {
    for (std::size_t at = t.find(what); at != std::string::npos; at = t.find(what, at + with.size())) t.replace(at, what.size(), with);
    return t;
  };
  const auto box_with = [&](std::size_t axis, const std::string& line) {
    std::string t;
    for (std::size_t a = 0; a < box_lines.size(); ++a) t += (a == axis ? line : box_lines[a]) + "\n";
    return t;
  };
  double x_lo = 0, x_hi = 0;
  std::istringstream(box_lines.at(0)) >> x_lo >> x_hi;
  const std::string shifted_x = g17(x_lo + 0.25) + " " + g17(x_hi);
  double z_lo = 0, z_hi = 0;
  std::istringstream(box_lines.at(2)) >> z_lo >> z_hi;
  const std::string last_digit_z = g17(z_lo) + " " + g17(std::nextafter(z_hi, 0.0));
  // A wall grain's row and its x and z (the seventh review's 6.32: another seed's packing has
  // its wall grains elsewhere).
  long wall = -1;
  double wall_x = 0, wall_z = 0;
  for (std::size_t k = 0; k < d.rows.size() && wall < 0; ++k) {
    std::istringstream row(d.rows[k]);
    std::string id, type, radius, mass;
    row >> id >> type >> radius >> mass >> wall_x >> wall_z >> wall_z;  // (x, y, then z)
    if (type != "1") wall = static_cast<long>(k);
  }
  ASSERT_GE(wall, 0);
  // A free grain moved onto that wall grain in the first frame, overlapping it: a pair that
  // touches, as every listed contact must (the dumps of the poured cell have none).
  long free_grain = -1;
  std::string free_id, wall_id;
  double free_r = 0, wall_r = 0, wall_y = 0;
  for (std::size_t k = 0; k < d.rows.size(); ++k) {
    std::istringstream row(d.row(0, static_cast<long>(k)));  // frame 0: the wall grain where the drive has it
    std::string id, type;
    double radius = 0, mass = 0, x = 0, y = 0;
    row >> id >> type >> radius >> mass >> x >> y;
    if (static_cast<long>(k) == wall) wall_id = id, wall_r = radius, wall_y = y;
    if (type == "1" && free_grain < 0) free_grain = static_cast<long>(k), free_id = id, free_r = radius;
  }
  ASSERT_GE(free_grain, 0);
  // The wall grain's y in the second frame: its part is driven along y, so it moved.
  double wall_y1 = 0;
  {
    std::istringstream row(d.row(1, wall));
    std::string id, type;
    double radius = 0, mass = 0, x = 0;
    row >> id >> type >> radius >> mass >> x >> wall_y1;
  }
  ASSERT_NE(wall_y1, wall_y) << "the first wall grain's part is not driven";
  const std::string touching =
      with_values(d, atoms, 0, free_grain, {{4, g17(wall_x)}, {5, g17(wall_y)}, {6, g17(wall_z + 0.999 * (free_r + wall_r))}});
  const std::string touching_pair = free_id + " " + wall_id;
  const std::string low_id = std::to_string(std::min(std::stol(free_id), std::stol(wall_id)));
  const std::string high_id = std::to_string(std::max(std::stol(free_id), std::stol(wall_id)));
  struct Case {
    std::string why, atoms_text, contacts_text;
    std::vector<std::string> said;  ///< the file, the step, the line and the defect, named
  };
  const std::vector<Case> cases = {
      // The cases.
      {"a header count of 10^8 atoms", replace_nth(atoms, "ATOMS\n" + n + "\n", "ATOMS\n100000000\n"), contacts,
       {"atoms.dump", "step " + s0, "line 4:", "holds 100000000 atoms, the preset's cell " + n}},  // the count's own line
      {"an atom id above the preset's count", with_value(d, atoms, 0, d.atoms - 1, 0, std::to_string(d.atoms + 5)), contacts,
       {"atoms.dump", "step " + s0, "line " + std::to_string(d.atom_line(0, d.atoms - 1)), "atom id " + std::to_string(d.atoms + 5)}},
      {"a position that is not a number", with_value(d, atoms, 1, 3, 4, "nan"), contacts,
       {"atoms.dump", "step " + s1, "line " + std::to_string(d.atom_line(1, 3)), "column x is not a finite number"}},
      {"a position far outside the cell", with_value(d, atoms, 1, 3, 6, "1e300"), contacts,
       {"atoms.dump", "step " + s1, "line " + std::to_string(d.atom_line(1, 3)), "outside the cell"}},
      {"a force that is infinite", with_value(d, atoms, 1, 7, 10, "inf"), contacts,
       {"atoms.dump", "step " + s1, "line " + std::to_string(d.atom_line(1, 7)), "column fx is not a finite number"}},
      {"a count written as 1e18", replace_nth(atoms, "ATOMS\n" + n + "\n", "ATOMS\n1e18\n"), contacts,
       {"atoms.dump", "step " + s0, "line 4", "not an integer: '1e18'"}},
      // (the thirteenth review's F8: a count past 64 bits is named out of range)
      {"an atom count past 64 bits", replace_nth(atoms, "ATOMS\n" + n + "\n", "ATOMS\n99999999999999999999\n"),
       contacts, {"atoms.dump", "step " + s0, "line 4", "the integer '99999999999999999999' is out of range (past 64 bits)"}},
      // Of the same kinds.
      {"a velocity that is not a number", with_value(d, atoms, 0, 2, 8, "-nan"), contacts,
       {"atoms.dump", "line " + std::to_string(d.atom_line(0, 2)), "column vy"}},
      {"an atom of another type", with_value(d, atoms, 0, 0, 1, "99"), contacts, {"atoms.dump", "has type 99"}},
      {"a grain of another size", with_value(d, atoms, 1, 5, 2, "3.5"), contacts, {"atoms.dump", "step " + s1, "radius 3.5"}},
      {"an atom id that is not whole", with_value(d, atoms, 0, 4, 0, "4.5"), contacts, {"atoms.dump", "column id is not integer text ('4.5')"}},
      // The twelfth review's V16: ids and types are integer text as LAMMPS writes them, even
      // where the value is the row's own.
      {"an atom id written as a real", with_value(d, atoms, 0, 4, 0, "5.0"), contacts,
       {"atoms.dump", "step " + s0, "line " + std::to_string(d.atom_line(0, 4)), "column id is not integer text ('5.0')"}},
      {"an atom id in exponent form", with_value(d, atoms, 1, 4, 0, "5e0"), contacts, {"atoms.dump", "step " + s1, "column id is not integer text"}},
      {"a type written as a real", with_value(d, atoms, 0, 6, 1, "1.0"), contacts, {"atoms.dump", "column type is not integer text ('1.0')"}},
      {"a step beyond the window", atoms + replace_nth(atoms.substr(0, atoms.find("ITEM: TIMESTEP", 1)), s0, "99999999"),
       contacts, {"atoms.dump", "step 99999999", "outside the preset's sampling window"}},
      {"a box bound that is not a number", replace_nth(atoms, "ITEM: BOX BOUNDS ff pp ff\n", "ITEM: BOX BOUNDS ff pp ff\nnan "), contacts,
       {"atoms.dump", "box bounds"}},
      {"a contact count of 10^12", atoms, replace_nth(contacts, "ENTRIES\n0\n", "ENTRIES\n1000000000000\n"),
       {"contacts.dump", "step " + s0, "1000000000000 contacts"}},
      {"a contact naming atom 0", atoms,
       replace_nth(contacts, "ENTRIES\n0\n", "ENTRIES\n1\n").replace(contacts.find(d.contact_columns) + d.contact_columns.size() + 1, 0,
                                                                     "0 1 1 0 0 0\n"),
       {"contacts.dump", "atom id 0"}},
      {"a step count of 12abc", replace_nth(atoms, "TIMESTEP\n" + s0 + "\n", "TIMESTEP\n" + s0 + "abc\n"), contacts,
       {"atoms.dump", "not an integer"}},
      // The review's cases: finite values no run of the deck can have (a force of 1e300 made
      // stresses of 1e295), a contact counted twice, an endless run of blank lines.
      {"a force far beyond any step's", with_value(d, atoms, 1, 7, 10, "1e300"), contacts,
       {"atoms.dump", "step " + s1, "line " + std::to_string(d.atom_line(1, 7)), "|f| = ", "more than its radius in one time step"}},
      {"a velocity far beyond any step's", with_value(d, atoms, 0, 2, 8, "1e200"), contacts,
       {"atoms.dump", "step " + s0, "line " + std::to_string(d.atom_line(0, 2)), "|v| = "}},
      {"a spin far beyond any step's", with_value(d, atoms, 1, 4, 13, "1e300"), contacts, {"atoms.dump", "step " + s1, "|omega| = "}},
      {"a torque far beyond any step's", with_value(d, atoms, 0, 6, 17, "-1e250"), contacts, {"atoms.dump", "step " + s0, "|tq| = "}},
      {"a contact listed twice", touching, with_contacts(d, contacts, {touching_pair + " 0.5 0 0 0", wall_id + " " + free_id + " 0.5 0 0 0"}),
       {"contacts.dump", "step " + s0, "the contact of atoms " + low_id + " and " + high_id + " is listed twice"}},
      {"a grain in contact with itself", atoms,
       replace_nth(contacts, "ENTRIES\n0\n", "ENTRIES\n1\n").replace(contacts.find(d.contact_columns) + d.contact_columns.size() + 1, 0,
                                                                     "3 3 0.5 0 0 0\n"),
       {"contacts.dump", "atom 3 is listed in contact with itself"}},
      {"a contact force far beyond any step's", touching, with_contacts(d, contacts, {touching_pair + " 1e300 0 0 0"}),
       {"contacts.dump", "step " + s0, "the contact of atoms " + free_id + " and " + wall_id, "|its normal force| = "}},
      // The tenth review's D23, D24: a listed pair that does not touch, or joins two wall grains
      // (which the deck excludes), no entry of the deck's pair/local.
      {"a contact of grains far apart", atoms, with_contacts(d, contacts, {touching_pair + " 1 0 0 0"}),
       {"contacts.dump", "step " + s0, "line 10", "the contact of atoms " + free_id + " and " + wall_id + ": they are", "beyond the sum of their radii"}},
      {"a contact of two wall grains", atoms, with_contacts(d, contacts, {"1 2 1 0 0 0"}),
       {"contacts.dump", "step " + s0, "joins two wall grains"}},
      // D19, D22: a frame's box of another cell, a header word with more after it.
      {"a box of other boundaries", replace_nth(atoms, "ITEM: BOX BOUNDS ff pp ff\n", "ITEM: BOX BOUNDS pp pp ff\n"), contacts,
       {"atoms.dump", "step " + s0, "line 5:", "the box's boundaries are 'pp pp ff', the deck's 'ff pp ff'"}},
      {"a box 17 times wider", replace_nth(atoms, "ITEM: BOX BOUNDS ff pp ff\n" + d.box.substr(0, d.box.find('\n') + 1),
                                           "ITEM: BOX BOUNDS ff pp ff\n-100 100\n"),
       contacts, {"atoms.dump", "step " + s0, "line 6:", "the box's x bounds -100 100 are not the preset's cell"}},
      {"a box of another period", atoms,
       replace_nth(contacts, d.box, d.box.substr(0, d.box.find('\n') + 1) + "0 1000\n" + d.box.substr(d.box.find('\n', d.box.find('\n') + 1) + 1)),
       {"contacts.dump", "step " + s0, "line 7:", "the box's y bounds 0 1000"}},
      // The fifteenth review's 106: one later frame's box edited inside the walls, which LAMMPS
      // never changes in a run; and, of my own, the contacts dump's fixed x bounds in its third
      // frame, and a box edited in the last digit.
      {"a later frame's z bounds inside the walls", replace_nth(atoms, d.box, box_with(2, "-1.9 22.7"), 1), contacts,
       {"atoms.dump", "step " + s1, "line " + std::to_string(d.atom_line(1, 0) - 2) + ":",
        "the box's z bounds -1.9 22.7 are not the run's ("}},
      {"a later contacts frame's x bounds inside the walls", atoms, replace_nth(contacts, d.box, box_with(0, shifted_x), 2),
       {"contacts.dump", "step " + std::to_string(d.steps[2]), "line 24:", "the box's x bounds", "are not the run's ("}},
      {"a box edited in its last digit", replace_nth(atoms, d.box, box_with(2, last_digit_z), 1), contacts,
       {"atoms.dump", "step " + s1, "the box's z bounds", "are not the run's ("}},
      // The sixteenth review's 74: every frame of both dumps with the same edited box, which the
      // first frame no longer tells apart (the start frame, which is the data file's, does).
      {"every frame's z bounds edited alike", every(atoms, d.box, box_with(2, "-1.9 22.7")), every(contacts, d.box, box_with(2, "-1.9 22.7")),
       {"atoms.dump", "step " + s0, "the box's z bounds -1.9 22.7 are not the run's ("}},
      // D37, D38: a frame of a step the deck does not dump, named where it is; and CR LF line
      // ends, a copy's, read as the same lines (below, with the valid dumps).
      {"a frame of a step the deck does not dump", replace_nth(atoms, "TIMESTEP\n" + s0 + "\n", "TIMESTEP\n" + std::to_string(d.steps[0] + 100) + "\n"),
       replace_nth(contacts, "TIMESTEP\n" + s0 + "\n", "TIMESTEP\n" + std::to_string(d.steps[0] + 100) + "\n"),
       {"atoms.dump", "step " + std::to_string(d.steps[0] + 100), "line 2:", "is not a step the deck dumps"}},
      {"a frame left out", replace_nth(atoms, "ITEM: TIMESTEP\n" + s1 + "\n", "ITEM: TIMESTEP\n" + std::to_string(d.steps[2]) + "\n"),
       contacts, {"atoms.dump", "step " + std::to_string(d.steps[2]), "line " + std::to_string(d.atom_line(1, 0) - 8) + ":",
                  "comes where the deck dumps step " + s1}},
      // The eleventh review's D7: a column the deck's dump command does not name.
      {"an extra column", replace_nth(atoms, "ITEM: ATOMS " + d.atom_columns + "\n", "ITEM: ATOMS " + d.atom_columns + " bogus\n"),
       contacts, {"atoms.dump", "step " + s0, "line 9:", "the frame's columns are not the deck's dump command's"}},
      {"a contact column renamed", atoms,
       replace_nth(contacts, "ITEM: ENTRIES " + d.contact_columns + "\n", "ITEM: ENTRIES " + d.contact_columns + "x\n"),
       {"contacts.dump", "step " + s0, "the frame's columns are not the deck's dump command's"}},
      {"a header word with more after it", replace_nth(atoms, "ITEM: TIMESTEP\n", "ITEM: TIMESTEPX\n"), contacts,
       {"atoms.dump", "expected 'ITEM: TIMESTEP', found 'ITEM: TIMESTEPX'"}},
      // The seventh review's 6.32: a wall grain where the preset's cell has none.
      {"a wall grain of another packing's height", with_value(d, atoms, 1, wall, 6, g17(wall_z + 0.05)), contacts,
       {"atoms.dump", "step " + s1, "line " + std::to_string(d.atom_line(1, wall)), "a wall grain, is at", "another seed's"}},
      {"a wall grain moved across the split", with_value(d, atoms, 0, wall, 4, g17(wall_x - 0.3)), contacts,
       {"atoms.dump", "step " + s0, "a wall grain, is at x = "}},
      // The eleventh review's D5: a wall grain that stood still while its part was driven (its
      // second frame's y that of its first), or one frame's wall moved twice as far.
      {"a driven wall grain that stood still", with_value(d, atoms, 1, wall, 5, g17(wall_y)), contacts,
       {"atoms.dump", "step " + s1, "a wall grain, is at", "did not move with the preset's drive"}},
      {"a driven wall grain moved twice as far", with_value(d, atoms, 1, wall, 5, g17(wall_y + 2 * (wall_y1 - wall_y))), contacts,
       {"atoms.dump", "step " + s1, "did not move with the preset's drive"}},
      // The twelfth review's T5: where the drive has it, but at rest.
      {"a driven wall grain at rest", with_value(d, atoms, 1, wall, 8, "0"), contacts,
       {"atoms.dump", "step " + s1, "a wall grain, moves at (0, 0, 0)", "did not move with the preset's drive"}},
      // The twelfth review's V3, V12, V14, V15, S7: a value of 1e300 is a finite size (its square
      // is not); a value is a whole word ("0.1.2" was read as two columns, "0.48abc" as a short
      // row); a repeated frame is named at its own line.
      {"a speed of 1e300", with_value(d, atoms, 1, 3, 7, "1e300"), contacts,
       {"atoms.dump", "step " + s1, "|v| = 1e+300", "would move a grain by more than its radius"}},
      {"two numbers run together", with_value(d, atoms, 1, 3, 4, "0.1.2"), contacts,
       {"atoms.dump", "step " + s1, "line " + std::to_string(d.atom_line(1, 3)), "column x is not a number ('0.1.2')"}},
      {"a number with letters after it", with_value(d, atoms, 1, 3, 4, "0.48abc"), contacts,
       {"atoms.dump", "step " + s1, "column x is not a number ('0.48abc')"}},
      {"a torque written as a difference", with_value(d, atoms, 1, 3, 18, "1-2"), contacts,
       {"atoms.dump", "step " + s1, "column tqz is not a number ('1-2')"}},
      {"the last frame repeated", atoms + atoms.substr(atoms.rfind("ITEM: TIMESTEP\n")), contacts + contacts.substr(contacts.rfind("ITEM: TIMESTEP\n")),
       {"atoms.dump", "line " + std::to_string(static_cast<long>(d.steps.size()) * (9 + d.atoms) + 2) + ":",
        "follows step " + std::to_string(d.steps.back())}},
      // The seventh review's 6.21: a line of 64-128 KiB passed where its second buffer ended it.
      {"a line of 100000 characters", with_value(d, atoms, 1, 3, 4, "0." + std::string(100000, '0') + "1"), contacts,
       {"atoms.dump", "step " + s1, "line " + std::to_string(d.atom_line(1, 3)), "a line longer than 65536 characters"}},
      {"an endless run of blank lines between frames",
       replace_nth(atoms, "ITEM: TIMESTEP\n" + s1 + "\n", std::string(5000, '\n') + "ITEM: TIMESTEP\n" + s1 + "\n"), contacts,
       {"atoms.dump", "more than 1000 blank lines between frames"}},
  };
  for (const auto& c : cases) {
    d.write(c.atoms_text, c.contacts_text);
    r = import();
    EXPECT_EQ(r.exit_code, 1) << c.why << ": " << r.output;
    for (const auto& s : c.said) EXPECT_NE(r.output.find(s), std::string::npos) << c.why << ": '" << s << "' in " << r.output;
    for (const char* raw : {"bad_alloc", "json.exception"}) EXPECT_EQ(r.output.find(raw), std::string::npos) << c.why;
    EXPECT_EQ(sfs::sha256_file(d.dir / "fields.h5"), fields) << c.why << ": fields.h5 was replaced";
  }
  // The case: a dump that never ends hangs nothing. A link to /dev/zero, a FIFO with no
  // writer, a file of one endless line.
  for (const std::string kind : {"zero", "fifo", "endless"}) {
    d.write(atoms, contacts);
    const fs::path dump = sfs::test::lammps_dumps(d.dir) / "atoms.dump";
    fs::remove(dump);
    if (kind == "zero") fs::create_symlink("/dev/zero", dump);
    if (kind == "fifo") {
      ASSERT_EQ(::mkfifo(dump.c_str(), 0644), 0);
    }
    if (kind == "endless") sfs::write_text_atomic(dump, std::string(3 << 20, '7'));
    r = import();
    EXPECT_EQ(r.exit_code, 1) << kind << ": " << r.output;
    EXPECT_NE(r.output.find("atoms.dump"), std::string::npos) << kind << ": " << r.output;
    EXPECT_EQ(sfs::sha256_file(d.dir / "fields.h5"), fields) << kind;
  }
  // NUL bytes after the last frame (the eleventh review's D15): no text dump ends so.
  d.write(atoms + std::string(512, '\0'), contacts);
  r = import();
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("NUL byte"), std::string::npos) << r.output;
  EXPECT_EQ(sfs::sha256_file(d.dir / "fields.h5"), fields);
  // LAMMPS's log beside the deck is trusted for nothing either (the third review's cases): a
  // FIFO there hangs nothing, and a version line of any bytes is text.
  d.write(atoms, contacts);
  ASSERT_EQ(::mkfifo((d.dir / "log.lammps").c_str(), 0644), 0);
  r = import();
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("log.lammps is not a regular file"), std::string::npos) << r.output;
  EXPECT_EQ(sfs::sha256_file(d.dir / "fields.h5"), fields);
  fs::remove(d.dir / "log.lammps");
  sfs::write_text_atomic(d.dir / "log.lammps", "LAMMPS (29 Sep \xff\xfe 2021)\nLoop time of nan on 1 procs for 10 steps with 5 atoms\n"
                                               "Fix halt condition met\n");
  // A few blank lines between frames are no defect.
  d.write(replace_nth(atoms, "ITEM: TIMESTEP\n" + s1 + "\n", "\n\n \nITEM: TIMESTEP\n" + s1 + "\n"), contacts);
  r = import();
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // Nor are CR LF line ends (a copy through another system): the same lines.
  {
    const auto crlf = [](const std::string& t) {
      std::string out;
      for (const char c : t) out += c == '\n' ? std::string("\r\n") : std::string(1, c);
      return out;
    };
    d.write(crlf(atoms), crlf(contacts));
    r = import();
    EXPECT_EQ(r.exit_code, 0) << r.output;
  }
  EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
  // The seventh review's 6.33: preset.json edited after the export (a contact stiffness, a
  // seed) is not the deck's, and the dumps are the deck's run: refused, the keys named. A key
  // of the later stages may change (it is not the deck's).
  d.write(atoms, contacts);
  const std::string preset_text = sfs::read_text(d.dir / "preset.json");
  const std::string imported = sfs::sha256_file(d.dir / "fields.h5");
  for (const auto& [key, value] : std::vector<std::pair<std::string, json>>{{"/material/kn", 40000.0}, {"/seed", 8}}) {
    json edited = json::parse(preset_text);
    edited[json::json_pointer(key)] = value;
    sfs::write_text_atomic(d.dir / "preset.json", edited.dump(2));
    r = import();
    EXPECT_EQ(r.exit_code, 2) << key << ": " << r.output;
    // A stiffness shows in the deck's commands; a seed only in its record of the keys.
    EXPECT_NE(r.output.find(key == "/seed" ? "is not the preset " + (d.dir / "deck.in").string() + " was exported from"
                                           : std::string("its commands are not those sfsreport exports for the folder's preset")),
              std::string::npos)
        << r.output;
    EXPECT_EQ(sfs::sha256_file(d.dir / "fields.h5"), imported) << key;
  }
  json later = json::parse(preset_text);
  later["analysis"]["I_cut"] = 6e-5;
  sfs::write_text_atomic(d.dir / "preset.json", later.dump(2));
  r = import();
  EXPECT_EQ(r.exit_code, 0) << r.output;
  sfs::write_text_atomic(d.dir / "preset.json", preset_text);
  // The eighth review's 6.44: deck.in's physics edited (a stiffer pair_style), run and imported,
  // was recorded as the preset's. The ninth review's F2, F3: with the header's records edited
  // or deleted alongside (a preset.json and a keys line of the stiffer physics), it was still
  // taken. The deck is now compared with the export's commands for the folder's preset, as
  // LAMMPS reads them; a deck without its keys record is refused.
  const std::string deck_text = sfs::read_text(d.dir / "deck.in");
  const auto pair = deck_text.find("pair_style gran/hertz/history ");
  ASSERT_NE(pair, std::string::npos);
  const std::string before = sfs::sha256_file(d.dir / "fields.h5");
  const auto refused = [&](const std::string& edited_deck, const std::string& why, const std::string& message) {
    sfs::write_text_atomic(d.dir / "deck.in", edited_deck);
    r = import();
    EXPECT_EQ(r.exit_code, 2) << why << ": " << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << why << ": " << r.output;
    EXPECT_EQ(sfs::sha256_file(d.dir / "fields.h5"), before) << why;
  };
  const std::string commands_differ = "its commands are not those sfsreport exports for the folder's preset";
  std::string stiffer = deck_text;
  stiffer.replace(pair, std::string("pair_style gran/hertz/history ").size(), "pair_style gran/hertz/history 2");
  refused(stiffer, "a stiffer pair_style", commands_differ + " (command ");
  // The eleventh review's L1: named at its own line of deck.in, not by its number alone.
  const auto line_at = [](const std::string& t, std::size_t at) {
    return "line " + std::to_string(std::count(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(at), '\n') + 1);
  };
  refused(stiffer, "a stiffer pair_style, at its line", "(" + line_at(stiffer, pair) + ") is 'pair_style gran/hertz/history 2");
  const auto keys_line = deck_text.find("# sfsreport simulation keys: ");
  ASSERT_NE(keys_line, std::string::npos);
  const auto keys_end = deck_text.find('\n', keys_line) + 1;
  {
    // The keys record rewritten too, and preset.json with it: the commands still say.
    json stiff = json::parse(preset_text);
    stiff["material"]["kn"] = stiff["material"]["kn"].get<double>() * 3;
    sfs::write_text_atomic(d.dir / "preset.json", stiff.dump(2));
    std::string forged = stiffer;
    forged.replace(keys_line, keys_end - keys_line, "# sfsreport simulation keys: " + sfs::simulation_part(stiff).dump() + "\n");
    refused(forged, "a stiffer pair_style with its records forged", commands_differ);
    sfs::write_text_atomic(d.dir / "preset.json", preset_text);
  }
  std::string no_keys = deck_text;
  no_keys.erase(keys_line, keys_end - keys_line);
  refused(no_keys, "the keys record deleted", "records no simulation keys");
  // A comment line ending in '&' takes the next line with it in LAMMPS: a command hidden so.
  std::string hidden = deck_text;
  hidden.insert(pair, "# a note &\n");
  refused(hidden, "a command commented out by a continued comment", commands_differ);
  // The tenth review's L1-L3: what LAMMPS reads across lines that a line-by-line reading does
  // not (a triple quote joins every line up to the next, comments included; a NUL byte ends a
  // line for fgets, which then goes on with the next), and an '&' that joins with no space.
  const auto integrate = deck_text.find("fix             integrate");
  ASSERT_NE(integrate, std::string::npos);
  std::string quoted = deck_text;
  quoted.insert(quoted.find('\n', integrate), "   # \"\"\"");
  quoted.insert(quoted.find('\n', quoted.find("fix             gravity")) + 1, "# \"\"\"\n");
  refused(quoted, "fix gravity swallowed by a triple-quoted comment", "triple quote");
  // (the eleventh review's L5: a no-break space, which prints as a space, named by its byte)
  std::string nbsp = deck_text;
  nbsp.replace(nbsp.find(' ', nbsp.find("fix             gravity") + 3), 1, "\xc2\xa0");
  refused(nbsp, "a no-break space", "byte 0xC2 where the export has byte 0x20");
  std::string nul = deck_text;
  nul.insert(nul.find('\n', integrate), std::string("   #\0", 5));
  refused(nul, "a NUL byte that joins the next line", line_at(nul, nul.find('\0')) + " holds a control character, byte 0");
  std::string glued = deck_text;
  glued.replace(pair, std::string("pair_style gran/hertz/history ").size(), "pair_style gran/hertz/history&\n");
  refused(glued, "an '&' that glues two words", "(" + line_at(glued, pair) + ") is 'pair_style gran/hertz/history");
  // The records made unreadable: named as the deck's, exit 2, not an internal error.
  // (and the tenth review's L22: a key given twice in it, the last one winning)
  std::string twice = sfs::simulation_part(json::parse(preset_text)).dump();
  twice.insert(1, "\"seed\": 8, ");
  for (const std::string& bad : {std::string("{\"x\":"), sfs::simulation_part(json::parse(preset_text)).dump() + " trailing", twice}) {
    std::string broken = deck_text;
    broken.replace(keys_line, keys_end - keys_line, "# sfsreport simulation keys: " + bad + "\n");
    refused(broken, "a keys record that is not JSON: " + bad.substr(0, 10), "its record of the simulation keys");
    EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
  }
  std::string extra = deck_text + "pair_coeff * *\n";
  refused(extra, "a command added at the end", "(" + line_at(extra, deck_text.size()) + ") ('pair_coeff * *') is one the export does not write");
  std::string cut = deck_text.substr(0, deck_text.rfind("run "));
  refused(cut, "the last run cut", "it ends after command");
  // What LAMMPS reads as the same deck is taken: comments, an inline one included, spacing,
  // and a command split over two lines with '&'.
  std::string same = deck_text + "# a note of the user's\n   # an indented one\n\n";
  same.replace(pair, std::string("pair_style gran/hertz/history ").size(), "pair_style   gran/hertz/history &\n   ");
  const auto stiffness = same.find("gran/hertz/history &\n   ") + std::string("gran/hertz/history &\n   ").size() + 2;
  same.insert(stiffness, "&\n");  // a number split in two, as LAMMPS joins it back
  const auto units = same.find("units");
  same.insert(same.find('\n', units), "   # LJ units, as exported");
  sfs::write_text_atomic(d.dir / "deck.in", same);
  r = import();
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // The data file the deck read (the eleventh review's D13): edited, replaced by another, or
  // gone, it is refused, and so is a deck whose record of its hash was taken out.
  {
    d.write(atoms, contacts);
    const std::string fields_before = sfs::sha256_file(d.dir / "fields.h5");
    const std::string data = sfs::read_text(d.dir / "packing.data"), exported_deck = sfs::read_text(d.dir / "deck.in");
    const auto last = data.rfind(" 0 0 0");  // an image flag of the last row: a one-digit edit
    ASSERT_NE(last, std::string::npos);
    std::string edited = data;
    edited.replace(last, 6, " 0 0 1");
    const std::vector<std::tuple<std::string, std::string, std::string>> spoiled = {
        {"an edited packing.data", edited, "is not the data file exported with"},
        {"a packing.data with a line added", data + "\n", "is not the data file exported with"},
        {"no packing.data", "", "is missing or not a regular file"}};
    for (const auto& [why, text, said] : spoiled) {
      fs::remove(d.dir / "packing.data");
      if (!text.empty()) sfs::write_text_atomic(d.dir / "packing.data", text);
      r = import();
      EXPECT_EQ(r.exit_code, 2) << why << ": " << r.output;
      EXPECT_NE(r.output.find(said), std::string::npos) << why << ": " << r.output;
      EXPECT_NE(r.output.find("packing.data"), std::string::npos) << why << ": " << r.output;
      EXPECT_EQ(sfs::sha256_file(d.dir / "fields.h5"), fields_before) << why;
    }
    sfs::write_text_atomic(d.dir / "packing.data", data);
    const auto record = exported_deck.find("# sfsreport data file sha256: ");
    ASSERT_NE(record, std::string::npos);
    std::string no_record = exported_deck;
    no_record.erase(record, exported_deck.find('\n', record) + 1 - record);
    sfs::write_text_atomic(d.dir / "deck.in", no_record);
    r = import();
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("records no hash of its data file"), std::string::npos) << r.output;
    // The twelfth review's P5: packing.data replaced and the deck's record edited to match. The
    // deck's dumps go to a folder named for the data file it was exported with, so its commands
    // name another folder than this data file's: refused, nothing written.
    {
      const std::string recorded = sfs::sha256_hex(data);
      std::string forged = exported_deck;
      forged.replace(forged.find(recorded), recorded.size(), sfs::sha256_hex(edited));
      sfs::write_text_atomic(d.dir / "packing.data", edited);
      sfs::write_text_atomic(d.dir / "deck.in", forged);
      r = import();
      EXPECT_EQ(r.exit_code, 2) << r.output;
      EXPECT_NE(r.output.find("writes its dumps to dumps/" + recorded.substr(0, 16) + "/"), std::string::npos) << r.output;
      EXPECT_NE(r.output.find("replaced since the export"), std::string::npos) << r.output;
      EXPECT_EQ(sfs::sha256_file(d.dir / "fields.h5"), fields_before);
      sfs::write_text_atomic(d.dir / "packing.data", data);
    }
    sfs::write_text_atomic(d.dir / "deck.in", exported_deck);
    r = import();
    EXPECT_EQ(r.exit_code, 0) << r.output;
    // The twelfth review's X3: dumps of another deck of the same preset (exported from another
    // packing: its dumps folder is named for that data file), or dumps left where no deck of
    // this revision writes them, are not this deck's run: refused, each named.
    {
      const fs::path own = sfs::test::lammps_dumps(d.dir), other = d.dir / "dumps" / "0123456789abcdef";
      for (const fs::path& elsewhere : {other, d.dir / "dumps"}) {
        fs::create_directories(elsewhere);
        for (const char* f : {"atoms.dump", "contacts.dump", "start.dump"}) fs::rename(own / f, elsewhere / f);
        if (elsewhere != other) fs::remove(own);
        r = import();
        EXPECT_EQ(r.exit_code, 1) << r.output;
        EXPECT_NE(r.output.find("no " + (own / "atoms.dump").string()), std::string::npos) << r.output;
        EXPECT_NE(r.output.find(elsewhere == other ? "dumps/ holds dumps/0123456789abcdef" : "dumps/ holds dumps/atoms.dump"), std::string::npos)
            << r.output;
        EXPECT_NE(r.output.find("not this deck's run"), std::string::npos) << r.output;
        fs::create_directories(own);
        for (const char* f : {"atoms.dump", "contacts.dump", "start.dump"}) fs::rename(elsewhere / f, own / f);
        if (elsewhere == other) fs::remove(other);
      }
      // The twelfth review's G4b: a dump and a gzipped one beside it: which is the run cannot be
      // told, and the plain one was read without a word: refused, both named.
      for (const char* f : {"atoms.dump", "contacts.dump"}) {
        sfs::write_text_atomic(own / (std::string(f) + ".gz"), "not gzip");
        r = import();
        EXPECT_EQ(r.exit_code, 1) << f << ": " << r.output;
        EXPECT_NE(r.output.find((own / f).string() + " and " + (own / f).string() + ".gz are both there"), std::string::npos) << r.output;
        fs::remove(own / (std::string(f) + ".gz"));
      }
      r = import();
      EXPECT_EQ(r.exit_code, 0) << r.output;
    }
    // The thirteenth review's F2: another deck's dumps put into this deck's folder under its
    // name start from another packing: the drive's first frame (start.dump, written by the deck
    // at driven step 0) must be the packing it started from, here settled.data (a deck that
    // settles the poured cell). Refused, the atom named; and without the frame or the packing.
    {
      const fs::path own = sfs::test::lammps_dumps(d.dir);
      const std::string start = sfs::read_text(own / "start.dump"), settled = sfs::read_text(d.dir / "settled.data");
      const auto with_data_z = [](std::string text, const std::string& line) {
        const std::size_t at = text.find(" zlo zhi"), begin = text.rfind('\n', at) + 1;
        return text.replace(begin, text.find('\n', at) - begin, line);
      };
      const std::string fields_now = sfs::sha256_file(d.dir / "fields.h5");
      // The first row (the 10th line) moved: its id kept, the grain put elsewhere.
      std::size_t row_at = 0;
      for (int k = 0; k < 9; ++k) row_at = start.find('\n', row_at) + 1;
      const std::string first_id = start.substr(row_at, start.find(' ', row_at) - row_at);
      std::string moved = start;
      moved.replace(row_at, start.find('\n', row_at) - row_at, first_id + " 0.125 0.375 1.5");
      for (const auto& [why, start_text, settled_text, said] : std::vector<std::tuple<std::string, std::string, std::string, std::string>>{
               {"an atom elsewhere", moved, settled, "atom " + first_id + " starts the drive at (0.125, 0.375, 1.5)"},
               {"the frame at another step", replace_nth(start, "TIMESTEP\n0\n", "TIMESTEP\n8\n"), settled, "at step 8, the deck's at driven step 0"},
               {"no start frame", "", settled, "start.dump[.gz]"},
               // The sixteenth review's 75 and 74: the start frame's box, alone or with every
               // frame's, is the data file's.
               {"the start frame's z bounds edited", replace_nth(start, d.box, box_with(2, "-2 30")), settled,
                "the box's z bounds -2 30 are not " + (d.dir / "settled.data").string() + "'s"},
               {"the start frame's x bounds edited", replace_nth(start, d.box, box_with(0, "-9 9")), settled, "the box's x bounds -9 9 are not"},
               {"the start frame's boundaries", replace_nth(start, "BOX BOUNDS ff pp ff", "BOX BOUNDS pp pp pp"), settled,
                "the box's boundaries are 'pp pp pp', the deck's 'ff pp ff'"},
               {"the data file's box edited", start, with_data_z(settled, "-2 30 zlo zhi"),
                "are not " + (d.dir / "settled.data").string() + "'s (-2 30)"},
               {"no settled.data", start, "", "settled.data is missing"}}) {
        fs::remove(own / "start.dump");
        fs::remove(d.dir / "settled.data");
        if (!start_text.empty()) sfs::write_text_atomic(own / "start.dump", start_text);
        if (!settled_text.empty()) sfs::write_text_atomic(d.dir / "settled.data", settled_text);
        r = import();
        EXPECT_NE(r.exit_code, 0) << why << ": " << r.output;
        EXPECT_NE(r.output.find(said), std::string::npos) << why << ": " << r.output;
        EXPECT_EQ(sfs::sha256_file(d.dir / "fields.h5"), fields_now) << why;
      }
      sfs::write_text_atomic(own / "start.dump", start);
      sfs::write_text_atomic(d.dir / "settled.data", settled);
      r = import();
      EXPECT_EQ(r.exit_code, 0) << r.output;
    }
    // The twelfth review's E9: an export into the folder of these dumps wrote a new deck.in and
    // packing.data beside them, whose run import then took them for: refused, nothing written.
    std::vector<std::string> again = {"--quiet", "lammps", "export"};
    const auto preset = sfs::test::small_ci_preset();
    again.insert(again.end(), preset.begin(), preset.end());
    again.insert(again.end(), {"-o", d.dir.string()});
    const auto x = sfs::test::run_binary(again);
    EXPECT_EQ(x.exit_code, 2) << x.output;
    EXPECT_NE(x.output.find("holds dumps/, the run of the deck there"), std::string::npos) << x.output;
    EXPECT_EQ(sfs::read_text(d.dir / "deck.in"), exported_deck);
    EXPECT_EQ(sfs::read_text(d.dir / "packing.data"), data);
  }
}
