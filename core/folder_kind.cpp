#include "core/folder_kind.hpp"

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/json_text.hpp"
#include "core/folder_links.hpp"
#include "core/provenance.hpp"

namespace sfs {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr FolderKind recorded_kinds[] = {FolderKind::run, FolderKind::sweep, FolderKind::ensemble, FolderKind::comparison};

/// The first line of a regular file, read no further than 4 KiB (a folder being looked at may
/// hold anything: a FIFO, a link to /dev/zero); empty when there is none.
std::string first_line(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return "";
  std::ifstream in(file, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head.substr(0, head.find('\n'));
}

/// The command an sfsreport run.log begins with: a command's first line is
/// "TIME INFO  sfsreport VERSION (git REV): COMMAND in DIR", a member's "member K of N of DIR:
/// ..." ("member"). Empty when the log is not sfsreport's.
std::string first_logged_command(const fs::path& log) {
  const std::string line = first_line(log);
  if (line.starts_with("member ")) return "member";
  const auto at = line.find(" INFO  sfsreport ");
  if (at == std::string::npos) return "";
  const auto colon = line.find("): ", at);
  return colon == std::string::npos ? std::string("sfsreport") : line.substr(colon + 3);
}

bool holds(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

/// Whether file is a preset.json sfsreport wrote: a JSON object (1 MiB at most, strictly read)
/// with the effective preset's seed, geometry (with its type) and material. Another program's
/// preset.json is not.
bool is_sfsreport_preset_file(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec) || fs::is_symlink(file, ec) || fs::file_size(file, ec) > (1u << 20)) return false;
  try {
    const json j = parse_tool_json(read_text(file), file.string());
    return j.is_object() && j.contains("seed") && j.contains("geometry") && j.at("geometry").is_object() &&
           j.at("geometry").contains("type") && j.contains("material") && j.at("material").is_object();
  } catch (const std::exception&) {
    return false;
  }
}

/// A folder an earlier revision took for a run folder: sfsreport's preset.json beside
/// sfsreport's run.log, or beside .stamps or fields.h5 and no other program's run.log (a run's
/// own files, copied without its log); or sfsreport's own log beside checkpoints-unfinished/
/// or (an earlier revision's) checkpoints/: an interrupted simulation, before preset.json.
/// Another program's preset.json and run.log are not a run (the seventeenth review: a
/// folder of a user's config and log was built over).
bool holds_a_run(const fs::path& dir, const std::string& logged) {
  std::error_code ec;
  const bool foreign_log = holds(dir / "run.log") && logged.empty();
  return (!foreign_log && is_sfsreport_preset_file(dir / "preset.json") &&
          (!logged.empty() || holds(dir / ".stamps") || holds(dir / "fields.h5"))) ||
         (!logged.empty() && (fs::is_directory(dir / "checkpoints-unfinished", ec) || fs::is_directory(dir / "checkpoints", ec)));
}

/// A member run folder of a sweep or an ensemble (named PREFIX-K, a real folder, not a link, a
/// run folder whose log sfsreport began): finished runs copied in to be members.
bool is_member_folder(const fs::directory_entry& e, std::string_view prefix) {
  std::error_code ec;
  return is_member_name(e.path().filename().string(), prefix) && !e.is_symlink(ec) && e.is_directory(ec) &&
         read_folder_kind(e.path()) == FolderKind::run && !first_logged_command(e.path() / "run.log").empty();
}

/// What a refused or failed sfsreport start leaves: the lock, its log, an empty figures/.
bool is_leftover(const fs::directory_entry& e) {
  std::error_code ec;
  const std::string name = e.path().filename().string();
  if (name == ".lock") return true;
  if (name == "run.log") return !first_logged_command(e.path()).empty();
  return name == "figures" && e.is_directory(ec) && !e.is_symlink(ec) && fs::is_empty(e.path(), ec);
}

/// The kind a folder of an earlier revision (no record) has, from what it holds.
FolderKind derived_kind(const fs::path& dir) {
  std::error_code ec;
  std::size_t leftovers = 0, entries = 0, sweep_members = 0, ensemble_members = 0;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    ++entries;
    if (is_leftover(*it)) ++leftovers;
    else if (is_member_folder(*it, "member-")) ++sweep_members;
    else if (is_member_folder(*it, "realisation-")) ++ensemble_members;
  }
  if (ec) return FolderKind::foreign;  // unreadable: nothing to write into
  if (entries == leftovers) return FolderKind::absent;
  const std::string logged = first_logged_command(dir / "run.log");
  if (holds(dir / "sweep.json") || logged.starts_with("sweep")) return FolderKind::sweep;
  if (holds(dir / "ensemble.json") || logged.starts_with("build --realisations")) return FolderKind::ensemble;
  if (holds(dir / "compare.json") || logged.starts_with("report --compare")) return FolderKind::comparison;
  if (holds_a_run(dir, logged)) return FolderKind::run;
  // Finished runs copied in as members, before the sweep or ensemble first ran there.
  const std::size_t others = entries - leftovers;
  if (sweep_members == others) return FolderKind::sweep;
  if (ensemble_members == others) return FolderKind::ensemble;
  return FolderKind::foreign;
}

/// The recorded kind; absent when there is no record, foreign when it is unreadable or names a
/// kind this revision does not know (a later revision's: nothing here may write into it).
FolderKind recorded_kind(const fs::path& dir) {
  const fs::path file = dir / folder_kind_file;
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(file, ec))) return FolderKind::absent;
  if (fs::is_symlink(fs::symlink_status(file, ec)) || !fs::is_regular_file(file, ec) || fs::file_size(file, ec) > 65536)
    return FolderKind::foreign;
  try {
    // Strictly: a key given twice is no record of this tool's (a reader would keep the last).
    const json j = parse_strict_json(read_text(file), file.string());
    const std::string kind = j.at("kind").get<std::string>();
    for (const auto k : recorded_kinds)
      if (kind == to_string(k) && string_value(j, "format") == "sfsreport-folder" && j.value("schema_version", json()) == 1) return k;
  } catch (const std::exception&) {
  }
  return FolderKind::foreign;
}

/// Why what dir holds contradicts its record of `kind` (a record edited, or copied in from a
/// folder of another kind): another kind's own summary file, or a run's fields.h5 in a parent;
/// empty when nothing does. The record alone would turn a sweep into a run (the tenth review's
/// K4.7).
std::string record_contradiction(const fs::path& dir, FolderKind kind) {
  const std::pair<const char*, FolderKind> summaries[] = {
      {"sweep.json", FolderKind::sweep}, {"ensemble.json", FolderKind::ensemble}, {"compare.json", FolderKind::comparison}};
  for (const auto& [file, owner] : summaries)
    if (owner != kind && holds(dir / file)) return std::string("it holds ") + file + ", which only a " + to_string(owner) + " folder has";
  if (kind != FolderKind::run && holds(dir / "fields.h5")) return "it holds fields.h5, which only a run folder has";
  // A parent's own files under a run's record (its sweep.json gone): its members' presets.
  if (kind == FolderKind::run && holds(dir / ".member-presets"))
    return "it holds .member-presets/, which only a sweep or an ensemble folder has";
  return "";
}

std::string made_by(FolderKind k) {
  switch (k) {
    case FolderKind::run: return "a run folder";
    case FolderKind::sweep: return "a sweep folder (made by `sfsreport sweep`)";
    case FolderKind::ensemble: return "an ensemble folder (made by `sfsreport build --realisations`)";
    case FolderKind::comparison: return "a comparison folder (made by `sfsreport report --compare`)";
    case FolderKind::foreign: return "not an sfsreport folder";
    case FolderKind::absent: return "empty";
  }
  return "";
}

}  // namespace

bool is_member_name(const std::string& name, std::string_view prefix) {
  // Sweeps and ensembles number their members from 1 with std::to_string: no sign, no
  // leading zero, and at most 9 digits, so that every K fits an int.
  if (!name.starts_with(prefix)) return false;
  const std::string_view k = std::string_view(name).substr(prefix.size());
  return !k.empty() && k.size() <= 9 && k.front() != '0' && k.find_first_not_of("0123456789") == std::string_view::npos;
}

bool is_member_name(const std::string& name) { return is_member_name(name, "member-") || is_member_name(name, "realisation-"); }

std::string to_string(FolderKind k) {
  switch (k) {
    case FolderKind::absent: return "new";
    case FolderKind::foreign: return "not an sfsreport folder";
    case FolderKind::run: return "run";
    case FolderKind::sweep: return "sweep";
    case FolderKind::ensemble: return "ensemble";
    case FolderKind::comparison: return "comparison";
  }
  return "not an sfsreport folder";
}

FolderKind read_folder_kind(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return FolderKind::absent;
  if (!fs::is_directory(dir, ec)) return FolderKind::foreign;
  const FolderKind recorded = recorded_kind(dir);
  if (recorded == FolderKind::absent) return derived_kind(dir);
  // A record that what the folder holds contradicts is not taken: the folder is of the kind its
  // files say, as one without a record (a sweep whose record says "run" is still a sweep).
  if (recorded != FolderKind::foreign && !record_contradiction(dir, recorded).empty()) return derived_kind(dir);
  return recorded;
}

/// Why a folder is foreign when it has a kind record: that record, named.
std::string foreign_record_text(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(dir / folder_kind_file, ec))) return "";
  const FolderKind recorded = recorded_kind(dir);
  if (recorded != FolderKind::foreign)
    if (const std::string why = record_contradiction(dir, recorded); !why.empty())
      return " (its kind record '" + (dir / folder_kind_file).string() + "' says " + to_string(recorded) + ", but " + why +
             ": the record is not taken)";
  return " (its kind record '" + (dir / folder_kind_file).string() + "' is unreadable or of another sfsreport: a file of format " +
         "sfsreport-folder, schema 1, naming run, sweep, ensemble or comparison once)";
}

void record_folder_kind(const fs::path& dir, FolderKind kind) {
  if (kind == FolderKind::absent || kind == FolderKind::foreign)
    throw RuntimeError("record_folder_kind: '" + to_string(kind) + "' is not a kind a folder records");
  const FolderKind now = recorded_kind(dir);
  if (now == kind) return;
  // A record its files contradict is not taken by any reader (read_folder_kind): a folder whose
  // files say it is of this kind gets the record that says so, as every other command takes it
  // (the thirteenth review's F3: a run whose record was edited to "sweep" was a run to
  // --compare and the index, and refused with exit 1 by its own stages). One that stands is
  // another kind of folder: bad input, exit 2.
  if (now != FolderKind::absent && !(now != FolderKind::foreign && !record_contradiction(dir, now).empty() && derived_kind(dir) == kind))
    throw ConfigError("'" + dir.string() + "' records that it is " + made_by(now) +
                      (now == FolderKind::foreign ? foreign_record_text(dir) : std::string()) + "; it is not made " + made_by(kind));
  const json record = {{"format", "sfsreport-folder"}, {"schema_version", 1}, {"kind", to_string(kind)},
                       {"provenance", provenance()}};
  write_text_atomic(dir / folder_kind_file, record.dump(2) + "\n");
}

void require_folder_kind(const fs::path& dir, FolderKind kind, const std::string& command) {
  const FolderKind k = read_folder_kind(dir);
  if (k == kind) return;
  std::error_code ec;
  const std::string what = !fs::exists(dir, ec) ? "it does not exist"
                                                : "it is " + made_by(k) + (k == FolderKind::foreign ? foreign_record_text(dir) : "");
  throw ConfigError(command + ": '" + dir.string() + "' is not " + made_by(kind) + ": " + what);
}

namespace {
/// An absolute, normal path with its links resolved as far as they exist.
fs::path resolved_path(const fs::path& abs) {
  std::error_code ec;
  const fs::path resolved = fs::weakly_canonical(abs, ec);
  return ec ? abs : resolved;
}
}  // namespace

void refuse_inside_tool_subfolder(const fs::path& dir) {
  // Inside a folder's own subfolders (a run's figures/, checkpoints/, ...), which a stage
  // replaces or removes as a whole, an output would go with them: refused, --force or not.
  for (fs::path p = resolved_path(fs::absolute(dir).lexically_normal()); p.has_relative_path() && p != p.parent_path(); p = p.parent_path()) {
    const std::string name = p.filename().string();
    const bool own = is_tool_subfolder(name) || is_temporary_name(p);
    const FolderKind parent = own ? read_folder_kind(p.parent_path()) : FolderKind::absent;
    if (parent != FolderKind::absent && parent != FolderKind::foreign)
      throw ConfigError("output folder '" + dir.string() + "' lies inside " + name + "/ of " + made_by(parent) + " ('" +
                        p.parent_path().string() + "'), which its stages replace as a whole: choose a folder of its own");
  }
}

namespace {

/// Refuses a foreign folder that holds an sfsreport folder (a run, a sweep, ...) at any depth:
/// --force writes the tool's outputs among a user's files, but does not make a tool folder
/// that nests another (the sixteenth review's 47: a sweep, a run and a comparison made over a
/// folder holding a run, which no index then listed and which could no longer be built). Links
/// are not followed. A folder too large to look through is refused as well, rather than taken
/// unread.
void refuse_nested_tool_folders(const fs::path& dir) {
  constexpr std::size_t most_entries = 100000;
  std::size_t seen = 0;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (++seen > most_entries)
      throw ConfigError("output folder '" + dir.string() + "' is not an sfsreport folder and holds over " + std::to_string(most_entries) +
                        " files and folders, too many to look through for sfsreport folders of their own: choose another folder");
    std::error_code kind_ec;
    if (it->is_symlink(kind_ec) || !it->is_directory(kind_ec)) continue;
    const FolderKind inner = read_folder_kind(it->path());
    if (inner == FolderKind::absent || inner == FolderKind::foreign) continue;
    throw ConfigError("output folder '" + dir.string() + "' is not an sfsreport folder and holds " + made_by(inner) + " ('" +
                      it->path().string() + "'): an sfsreport folder holds none but its own members, --force or not; "
                      "move it out, or choose another folder");
  }
}

}  // namespace

void check_output_folder(const fs::path& dir, FolderKind kind, bool force) {
  if (dir.empty() || dir.string().find_first_not_of(' ') == std::string::npos)
    throw ConfigError("output folder: an empty name is not a folder (give -o DIR)");
  const fs::path abs = fs::absolute(dir).lexically_normal();
  if (abs == abs.root_path() || abs.relative_path().empty())
    throw ConfigError("output folder '" + dir.string() + "' is the file system's root: give a folder of its own");
  std::error_code ec;
  refuse_inside_tool_subfolder(dir);
  const fs::path resolved = resolved_path(abs);
  // A name of the tool's temporaries (.NAME.tmp.DIGITS) is removed by the next command in the
  // folder above it: never an output folder, nor inside one, as named or through links.
  for (const fs::path& named : {abs, resolved})
    for (fs::path p = named; p.has_relative_path() && p != p.parent_path(); p = p.parent_path())
      if (is_temporary_name(p))
        throw ConfigError("output folder '" + dir.string() + "': '" + p.filename().string() + "' has the form of sfsreport's " +
                          "temporaries (.NAME.tmp.DIGITS), which a command in the folder above removes: choose another name");
  // Nothing nests in a tool's folder but its own members (the twelfth review's F17: a build
  // into RUN/nested, a sweep into RUN/sw, a comparison into SWEEP/cmp were made, and no index
  // ever listed them, as it lists no folder inside a run): a run and a comparison hold only
  // their outputs, a sweep its member-K, an ensemble its realisation-K. As named or through links.
  for (const fs::path& named : {abs, resolved})
    for (fs::path child = named, p = named.parent_path(); p.has_relative_path() && p != child; child = p, p = p.parent_path()) {
      const FolderKind outer = read_folder_kind(p);
      if (outer != FolderKind::run && outer != FolderKind::sweep && outer != FolderKind::ensemble && outer != FolderKind::comparison)
        continue;
      const std::string prefix = outer == FolderKind::sweep ? "member-" : "realisation-";
      if (child == named && (outer == FolderKind::sweep || outer == FolderKind::ensemble) && kind == FolderKind::run &&
          is_member_name(child.filename().string(), prefix))
        break;  // a member of its sweep or ensemble
      throw ConfigError("output folder '" + dir.string() + "' lies inside " + made_by(outer) + " ('" + p.string() + "'), which holds " +
                        (outer == FolderKind::sweep       ? "only its members (member-K)"
                         : outer == FolderKind::ensemble  ? "only its realisations (realisation-K)"
                                                          : "only its own outputs") +
                        ": choose a folder outside it");
    }
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec)) throw ConfigError("output folder '" + dir.string() + "' exists and is not a folder");
  const FolderKind k = read_folder_kind(dir);
  if (k == kind || k == FolderKind::absent) return;
  if (k != FolderKind::foreign)
    throw ConfigError("output folder '" + dir.string() + "' is " + made_by(k) + ", and this command makes " + made_by(kind) +
                      ": choose another folder (--force does not change what a folder is)");
  if (force) return refuse_nested_tool_folders(dir);
  std::string first;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec))
    if (!is_leftover(*it)) {
      first = it->path().filename().string();
      break;
    }
  throw ConfigError("output folder '" + dir.string() + "' holds other files (" + first +
                    ", ...) and is not an sfsreport folder" + foreign_record_text(dir) +
                    ": choose another folder, or add --force to write into it");
}

void check_output_apart_from_inputs(const fs::path& out, const std::vector<fs::path>& inputs, const std::string& command) {
  // Compared as absolute, normalised paths with links resolved as far as they exist.
  const auto norm = [](const fs::path& p) {
    std::error_code ec;
    fs::path c = fs::weakly_canonical(fs::absolute(p), ec);
    c = (ec ? fs::absolute(p) : c).lexically_normal();
    return c.has_filename() ? c : c.parent_path();  // "runs/a/" is "runs/a"
  };
  const auto within = [](const fs::path& inner, const fs::path& outer) {
    const auto rel = inner.lexically_relative(outer);
    return !rel.empty() && *rel.begin() != "..";
  };
  const fs::path o = norm(out);
  for (const auto& in : inputs) {
    const fs::path i = norm(in);
    if (within(o, i) || within(i, o))
      throw ConfigError(command + ": the output folder '" + out.string() + "' " +
                        (o == i ? "is" : within(o, i) ? "lies inside" : "holds") + " the input folder '" + in.string() +
                        "': give an output folder apart from the inputs (-o)");
  }
}

}  // namespace sfs
