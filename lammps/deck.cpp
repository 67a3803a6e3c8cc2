#include "lammps/deck.hpp"

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <vector>

#include "core/errors.hpp"
#include "core/json_text.hpp"
#include "core/provenance.hpp"
#include "lammps/io.hpp"

namespace sfs::lammps {

using namespace sfs::sim;  // the bridge speaks the engine's types throughout

namespace {

std::string one_line(std::string s) {
  for (auto& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

std::string joined(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += " " + w;
  return out;
}

}  // namespace

std::vector<std::string> lammps_atom_dump_columns(std::size_t planes) {
  std::vector<std::string> c = {"id", "type", "radius", "mass", "x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz",
                                "omegax", "omegay", "omegaz", "tqx", "tqy", "tqz"};
  // Each flat wall's per-atom contact output (lammps_fix_wall).
  for (std::size_t k = 0; k < planes; ++k)
    for (int n = 1; n <= lammps_plane_contact_columns; ++n) c.push_back("f_" + lammps_plane_fix_id(k) + "[" + std::to_string(n) + "]");
  return c;
}

std::vector<std::string> lammps_contact_dump_columns() {
  const std::string ids = std::string("c_") + lammps_contact_ids_compute, force = std::string("c_") + lammps_contact_force_compute;
  return {ids + "[1]", ids + "[2]", force + "[1]", force + "[2]", force + "[3]", force + "[4]"};
}

LammpsDeckFiles deck_files_for_data(const std::string& data_sha256) {
  LammpsDeckFiles f;
  const std::string folder = "dumps/" + data_sha256.substr(0, 16) + "/";
  f.atoms_dump = folder + "atoms.dump";
  f.contacts_dump = folder + "contacts.dump";
  f.start_dump = folder + "start.dump";
  return f;
}

namespace {
constexpr std::string_view keys_line = "# sfsreport simulation keys: ";
constexpr std::string_view data_line = "# sfsreport data file sha256: ";
}  // namespace

std::string deck_data_sha256(const std::string& deck_text) {
  for (std::size_t at = 0; at < deck_text.size() && deck_text[at] == '#';) {
    const std::size_t end = std::min(deck_text.find('\n', at), deck_text.size());
    const std::string_view line(deck_text.data() + at, end - at);
    if (line.starts_with(data_line)) {
      const auto hex = line.substr(data_line.size());
      return std::string(hex.substr(0, hex.find(' ')));
    }
    at = end + 1;
  }
  return {};
}

nlohmann::json deck_simulation_keys(const std::string& deck_text, const std::string& what) {
  std::size_t at = 0;
  while (at < deck_text.size() && deck_text[at] == '#') {
    const std::size_t end = std::min(deck_text.find('\n', at), deck_text.size());
    const std::string_view line(deck_text.data() + at, end - at);
    if (line.starts_with(keys_line)) {
      // A user's edit, not the tool's fault: named as the record it is. Read strictly, as a
      // preset is: a key given twice is no record of the export's (a reader keeps the last).
      std::string why = "not a JSON object";
      try {
        nlohmann::json keys = parse_strict_json(std::string(line.substr(keys_line.size())), "the record");
        if (keys.is_object()) return keys;
      } catch (const ConfigError& e) {
        why = e.what();
      }
      throw ConfigError("lammps import: " + what + ": its record of the simulation keys ('" + std::string(keys_line) +
                        "...') is not the JSON object the export writes (" + why + "; edited since?); export the deck again and run it");
    }
    at = end + 1;
  }
  return nullptr;
}

namespace {

/// A command as LAMMPS reads it, with the line (1-based) of the deck it starts on.
struct DeckCommand {
  std::string text;
  std::size_t line;
  bool unreadable = false;  ///< not a command: what this reading does not model, at its line
};

std::vector<DeckCommand> commands_with_lines(const std::string& deck_text) {
  // As LAMMPS's Input::file reads a deck: a line whose last printable character is '&' goes
  // on with the next from where the '&' was (no space put in), before anything else; then a
  // '#' starts a comment to the line's end
  // (a comment line ending in '&' takes the next line with it); words are separated by any
  // white space. (Quotes, which may hold a '#', appear in no exported command: a deck that
  // has one compares unequal, which is the safe side.)
  std::vector<DeckCommand> out;
  const auto line_of = [&](std::size_t at) {
    return static_cast<std::size_t>(std::count(deck_text.begin(), deck_text.begin() + static_cast<std::ptrdiff_t>(at), '\n')) + 1;
  };
  // What this reading does not model makes the deck another: LAMMPS reads a line up to a NUL
  // byte and then goes on with the next (fgets, strlen), and joins every line up to a closing
  // triple quote into one, comments included. No exported deck holds either, nor any other
  // control character: a deck that does gets a command no export writes.
  for (std::size_t k = 0; k < deck_text.size(); ++k) {
    const char c = deck_text[k];
    if ((static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t' && c != '\r') || c == 0x7f) {
      out.push_back({"(a control character, byte " + std::to_string(static_cast<unsigned char>(c)) + ")", line_of(k), true});
      return out;
    }
  }
  if (const auto tq = deck_text.find("\"\"\""); tq != std::string::npos) {
    out.push_back({"(a triple quote, which LAMMPS reads across lines)", line_of(tq), true});
    return out;
  }
  auto finish = [&](std::string line, std::size_t first_line) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::string words;
    std::istringstream in(line);
    for (std::string w; in >> w;) words += (words.empty() ? "" : " ") + w;
    if (!words.empty()) out.push_back({words, first_line});
  };
  std::string joined;
  bool joining = false;  // the line before ended in '&'
  std::size_t at = 0, line_no = 0, joined_from = 0;
  while (at < deck_text.size()) {
    const std::size_t end = std::min(deck_text.find('\n', at), deck_text.size());
    const std::string line = deck_text.substr(at, end - at);
    at = end + 1;
    ++line_no;
    if (!joining) joined_from = line_no;
    const auto last = line.find_last_not_of(" \t\r\f\v");
    if (last != std::string::npos && line[last] == '&') {
      joined += line.substr(0, last);  // LAMMPS goes on with the next line where the '&' was
      joining = true;
      continue;
    }
    finish(joined + line, joined_from);
    joined.clear(), joining = false;
  }
  if (joining) finish(joined, joined_from);
  return out;
}

}  // namespace

std::vector<std::string> deck_commands(const std::string& deck_text) {
  std::vector<std::string> out;
  for (auto& c : commands_with_lines(deck_text)) out.push_back(std::move(c.text));
  return out;
}

namespace {

/// Where two commands first differ, by byte: two that print alike (a no-break space for a
/// space) are told apart.
std::string first_difference(const std::string& a, const std::string& b) {
  std::size_t k = 0;
  while (k < a.size() && k < b.size() && a[k] == b[k]) ++k;
  const auto byte = [](const std::string& s, std::size_t at) {
    if (at >= s.size()) return std::string("its end");
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02X", static_cast<unsigned char>(s[at]));
    return std::string("byte ") + hex;
  };
  return ", first different at byte " + std::to_string(k + 1) + ": " + byte(a, k) + " where the export has " + byte(b, k);
}

}  // namespace

std::string deck_commands_differ(const std::string& deck_text, const std::vector<std::string>& exported) {
  const auto with_lines = commands_with_lines(deck_text);
  // What is no command is named at its line, not compared as command 1 (the twelfth review's DD2).
  for (const auto& c : with_lines)
    if (c.unreadable)
      return "its commands are not those sfsreport exports for the folder's preset (line " + std::to_string(c.line) + " holds " +
             c.text.substr(1, c.text.size() - 2) + ", which no exported deck has)";
  std::vector<std::string> commands;
  for (const auto& c : with_lines) commands.push_back(c.text);
  const auto at_line = [&](std::size_t i) { return " (line " + std::to_string(with_lines[i].line) + ")"; };
  std::string closest;
  std::size_t closest_at = 0;
  for (const auto& e : exported) {
    const auto want = deck_commands(e);
    if (commands == want) return {};
    std::size_t i = 0;
    while (i < commands.size() && i < want.size() && commands[i] == want[i]) ++i;
    if (!closest.empty() && i <= closest_at) continue;
    closest_at = i;
    closest = i < commands.size() && i < want.size()
                  ? "command " + std::to_string(i + 1) + at_line(i) + " is '" + commands[i] + "' where the export writes '" + want[i] + "'" +
                        first_difference(commands[i], want[i])
              : i < commands.size() ? "command " + std::to_string(i + 1) + at_line(i) + " ('" + commands[i] + "') is one the export does not write"
                                    : "it ends after command " + std::to_string(i) + ", before the export's '" + want[i] + "'";
  }
  return "its commands are not those sfsreport exports for the folder's preset (" + closest + ")";
}

namespace {

std::string deck_text(const Preset& p, const System& s, bool settled, const LammpsDeckFiles& files, const std::string& note,
                      const nlohmann::json& folder_keys, const std::string& data_sha256);

}  // namespace

std::string lammps_deck(const Preset& p, const System& s, bool settled, const LammpsDeckFiles& files, const std::string& note,
                        const nlohmann::json& folder_keys, const std::string& data_sha256) {
  return deck_text(p, s, settled, files, note, folder_keys, data_sha256);
}

namespace {

std::string deck_text(const Preset& p, const System& s, bool settled, const LammpsDeckFiles& files, const std::string& note,
                      const nlohmann::json& folder_keys, const std::string& data_sha256) {
  std::ostringstream o;
  o << std::setprecision(17);
  const bool linear = p.geometry.type == GeometryType::linear;
  const double dt = p.integration.dt;
  const auto steps = sampling_steps(p);

  o << "# LAMMPS input deck written by sfsreport " << version_string() << " on " << utc_now() << "\n"
    << "# preset '" << one_line(p.name) << "': " << one_line(p.description) << "\n"
    << "# seed " << p.seed << " (the poured packing in " << files.data << " was made with it)\n"
    << (note.empty() ? std::string() : "# NOTE: " + one_line(note) + "\n")
    << (folder_keys.is_null() ? std::string() : std::string(keys_line) + folder_keys.dump() + "\n")
    << (data_sha256.empty() ? std::string() : std::string(data_line) + data_sha256 + " (" + files.data + ")\n")
    << "#\n"
    << "# Run from this folder:   mpirun -np N lmp -in deck.in\n"
    << "# then:                   sfsreport lammps import <this folder>\n"
    << "# Contact law: sfsreport's Silbert/Hertz model (docs/design.md section 4) as pair gran/hertz/history (k_n, k_t,\n"
    << "# gamma_n, gamma_t scaled by 1/sqrt(d/4) for LAMMPS's sqrt(delta R_eff) Hertz factor).\n"
    << "# Atom types: 1 = free grains, 2.. = wall parts (glued grains: fix freeze + fix move).\n\n";

  o << lammps_cell_commands(s, files.data,
                            std::string("newton          off\n") +
                                (linear ? "processors      * 1 1   # a thin periodic cell: split it across x only\n" : ""));
  o << "compute         ke_t free ke\ncompute         ke_r free erotate/sphere\n"
    << "variable        ke_per_grain equal (c_ke_t+c_ke_r)/count(free)\n"
    << "thermo_style    custom step time v_ke_per_grain atoms\n"
    << "thermo          " << p.run.thermo_every << "\n\n";

  if (!settled) {
    const auto& pr = p.preparation;
    const auto max_steps = static_cast<std::int64_t>(std::ceil(pr.max_settle_time / dt));
    const auto quench = static_cast<std::int64_t>(std::llround(pr.quench_after / dt));
    const std::int64_t check = std::max<std::int64_t>(1, static_cast<std::int64_t>(0.1 / dt));
    o << "# ---- settle: pour, then viscous drag until KE per grain < preparation.settle_ke\n"
      << "# (sfsreport's drag also acts on rotation; LAMMPS 2021's fix viscous does not.)\n";
    if (quench > 0) o << "run             " << quench << "\n";
    if (pr.quench_damping > 0)
      o << "fix             drag free viscous " << pr.quench_damping * p.grain_mass(p.material.diameter)
        << "   # gamma = rate x grain mass\n";
    o << "fix             settled free halt " << check << " v_ke_per_grain < " << pr.settle_ke << " error continue\n"
      << "run             " << std::max<std::int64_t>(1, max_steps - quench) << "\n"
      << "unfix           settled\n";
    if (pr.quench_damping > 0) o << "unfix           drag\n";
    o << "write_data      settled.data\n"
      << "reset_timestep  0\n\n";
  }

  o << "# ---- drive: the walls move from driven time 0 (fix move counts from its definition)\n";
  o << lammps_move_commands(s);
  if (p.run.checkpoint_every > 0)
    o << "restart         " << p.run.checkpoint_every << " restart.a.lmp restart.b.lmp   # resume: read_restart, then newton on off\n";

  // Sampling: dumps at every sampling.every-th step of the window [first, last].
  const std::int64_t lo = std::max<std::int64_t>(steps.first, 1);
  const std::int64_t first_dump = ((lo + steps.every - 1) / steps.every) * steps.every;
  const std::int64_t last_dump = (steps.last / steps.every) * steps.every;
  o << "compute         " << lammps_contact_ids_compute << " all property/local patom1 patom2 cutoff radius\n"
    << "compute         " << lammps_contact_force_compute << " all pair/local force p1 p2 p3 cutoff radius\n";
  if (first_dump > last_dump || last_dump > steps.total) {
    o << "run             " << steps.total << "   # no step of the window is sampled\n";
    return o.str();
  }
  // One run from driven time 0 through the window: a LAMMPS `run` starts by recomputing
  // forces with end-of-step velocities, which would shift a velocity-Verlet trajectory
  // (damping) against the engine's; dump_modify delay skips the frames before the window.
  // Every folder above the dumps, outermost first: LAMMPS's mkdir makes one level.
  std::string folders;
  for (std::filesystem::path d = std::filesystem::path(files.atoms_dump).parent_path(); !d.empty(); d = d.parent_path())
    folders = " " + d.string() + folders;
  o << "shell           mkdir" << folders << "\n"
    << "write_dump      all custom " << files.start_dump << " id x y z modify sort id format float %.17g\n"
    << "dump            atoms all custom " << steps.every << " " << files.atoms_dump << joined(lammps_atom_dump_columns(s.planes().size()))
    << "\n"
    << "dump_modify     atoms sort id format float %.17g delay " << first_dump << "\n"
    << "dump            contacts all local " << steps.every << " " << files.contacts_dump << joined(lammps_contact_dump_columns()) << "\n"
    << "dump_modify     contacts format float %.17g delay " << first_dump << "\n"
    << "run             " << last_dump << "\n"
    << "undump          atoms\nundump          contacts\n";
  if (steps.total > last_dump) o << "run             " << steps.total - last_dump << "\n";
  o << "write_data      final.data\n";
  return o.str();
}

}  // namespace

}  // namespace sfs::lammps
