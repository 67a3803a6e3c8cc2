#include "report/run_index.hpp"

#include <algorithm>
#include <cctype>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/folder_kind.hpp"
#include "core/json_text.hpp"
#include "core/log.hpp"
#include "core/output_set.hpp"
#include "core/provenance.hpp"
#include "core/run_lock.hpp"
#include "core/sha256.hpp"
#include "report/format.hpp"
#include "report/html.hpp"
#include "report/report_currency.hpp"
#include "report/schema_check.hpp"
#include "report/run_report.hpp"

namespace sfs::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// Files an index reads are sfsreport's, of a few MiB at most; a larger one, or one that is
/// not a regular file (a FIFO, a device), is not read.
constexpr std::uintmax_t max_read_bytes = 64u << 20;

json read_json_file(const fs::path& path, const std::string& format) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw RuntimeError(path.filename().string() + " is missing or not a file");
  if (fs::file_size(path, ec) > max_read_bytes) throw RuntimeError(path.filename().string() + " is larger than 64 MiB");
  json j = parse_tool_json(read_text(path), path.filename().string(), /*allow_exceptions=*/false);
  if (j.is_discarded()) throw RuntimeError(path.filename().string() + " is not valid JSON");
  if (!j.is_object() || string_value(j, "format") != format)
    throw RuntimeError(path.filename().string() + " is not an sfsreport " + format.substr(format.find('-') + 1) + " file");
  const std::string schema = format.substr(format.find('-') + 1) + ".schema.json";
  if (const std::string departure = schema_departure(j, schema); !departure.empty())
    throw RuntimeError(path.filename().string() + " does not have the shape sfsreport writes, at " + departure);
  return j;
}

/// j at a JSON pointer when it is there, else null.
json at(const json& j, const char* pointer) {
  const json::json_pointer p(pointer);
  return j.contains(p) ? j.at(p) : json(nullptr);
}

json string_or_null(const json& v) { return v.is_string() ? v : json(nullptr); }

/// {value, err, sys} of obj[key], obj[key_err], obj[key_sys] (nulls where missing).
json triple(const json& obj, const std::string& key) {
  const auto num = [&](const std::string& k) { return number_at(obj, k) ? json(*number_at(obj, k)) : json(nullptr); };
  return {{"value", num(key)}, {"err", num(key + "_err")}, {"sys", num(key + "_sys")}};
}

json empty_row(const std::string& path, FolderKind kind) {
  return {{"path", path},          {"kind", to_string(kind)}, {"link", nullptr},          {"state", "reported"},
          {"reason", nullptr},     {"preset", nullptr},       {"cell", nullptr},          {"date", nullptr},
          {"revision", nullptr},   {"simulated_by", nullptr}, {"members", nullptr},       {"kappa", triple({}, "")},
          {"alpha", triple({}, "")}, {"alpha_W", triple({}, "")}, {"checks_passed", nullptr}, {"checks_run", nullptr}};
}

/// Why a sweep's or an ensemble's summary no longer describes its members (a member re-run or
/// re-reported since); empty when it does. Each member is read under its own shared lock.
std::string members_out_of_date(const fs::path& dir, const json& members) {
  if (!members.is_array()) return {};
  for (const auto& m : members) {
    const std::string folder = string_value(m, "folder"), hash = string_value(m, "report_sha256");
    const fs::path rel(folder);
    if (folder.empty() || rel.is_absolute() || rel.has_parent_path() || folder == "." || folder == "..")
      return "a member's folder is not a folder inside it";
    if (hash.empty()) return "it records no hash of member " + folder + "'s report.json (made by an older sfsreport)";
    const fs::path member = dir / rel, file = member / "report.json";
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) return "member " + folder + " has no report.json";
    const RunLock reading(member, RunLock::Mode::shared);
    if (sha256_file(file) != hash) return "member " + folder + "'s report.json has changed since";
    if (const std::string why = report_out_of_date(member, read_run_report(file, "index", "")); !why.empty())
      return "member " + folder + ": " + why;
  }
  return {};
}

/// Why a sweep's or an ensemble's summary file (or its page) is not the one its command wrote,
/// or its members no longer what it summarised; empty when both are.
std::string summary_or_members_out_of_date(const fs::path& dir, const std::string& summary_file, const json& members) {
  // A summary that records its members' report hashes was made by a revision that stamps it.
  const bool made_here = members.is_array() && std::any_of(members.begin(), members.end(), [](const json& m) {
                           return !string_value(m, "report_sha256").empty();
                         });
  if (std::string why = summary_out_of_date(dir, summary_file, made_here); !why.empty()) return why;
  return members_out_of_date(dir, members);
}

/// Marks the row out of date, its numbers withdrawn, when `why` says so.
void mark_out_of_date(json& row, const std::string& why, const std::string& remedy) {
  if (why.empty()) return;
  row["state"] = "out of date";
  row["reason"] = utf8_text(why + "; " + remedy);
  for (const char* k : {"kappa", "alpha", "alpha_W"}) row[k] = triple({}, "");
  row["checks_passed"] = nullptr, row["checks_run"] = nullptr;
}

/// A run folder's row from its report.json.
void fill_run(json& row, const fs::path& dir) {
  const fs::path file = dir / "report.json";
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    row["state"] = "not reported";
    row["reason"] = "no report.json: the build has not reached the report stage (running, interrupted or failed)";
    // The preset's name, where the run has written its preset.
    try {
      row["preset"] = string_or_null(at(parse_tool_json(read_text(dir / "preset.json"), "preset.json"), "/name"));
    } catch (const std::exception&) {
    }
    return;
  }
  const json r = read_run_report(file, "index", "");
  // A report that no longer describes the folder's files is not shown as its numbers.
  if (const std::string why = report_out_of_date(dir, r); !why.empty()) {
    row["preset"] = string_or_null(at(r, "/preset_name"));
    const std::string remedy = remedy_for_out_of_date(why);  // the stage the folder needs again
    mark_out_of_date(row, why, remedy + " on the folder to make it current");
    return;
  }
  for (const auto& [key, type] : {std::pair<const char*, json::value_t>{"preset_name", json::value_t::string},
                                  {"width_exponent", json::value_t::object}, {"checks", json::value_t::array}})
    if (!r.contains(key) || r.at(key).type() != type)
      throw RuntimeError("its report.json does not have the shape sfsreport writes (" + std::string(key) + ")");
  row["preset"] = string_or_null(at(r, "/preset_name"));
  row["cell"] = string_or_null(at(r, "/geometry"));
  row["date"] = string_or_null(at(r, "/provenance/finished"));
  row["revision"] = string_or_null(at(r, "/provenance/git_revision"));
  row["simulated_by"] = string_or_null(at(r, "/provenance/stages/simulate/git_revision"));
  const json we = at(r, "/width_exponent");
  for (const char* k : {"kappa", "alpha", "alpha_W"}) row[k] = triple(we, k);
  const CheckTally t = tally_checks(r.at("checks"));
  row["checks_passed"] = t.passed, row["checks_run"] = t.applicable;
}

/// An ensemble's row: the ensemble's means with their standard errors, the realisations' checks
/// together.
void fill_ensemble(json& row, const fs::path& dir) {
  const json e = read_json_file(dir / "ensemble.json", "sfsreport-ensemble");
  row["preset"] = string_or_null(at(e, "/preset_name"));
  row["cell"] = string_or_null(at(e, "/geometry"));
  row["date"] = string_or_null(at(e, "/provenance/time"));
  row["revision"] = string_or_null(at(e, "/provenance/git_revision"));
  const json members = at(e, "/realisations");
  if (members.is_array()) row["members"] = members.size();
  for (const char* k : {"kappa", "alpha", "alpha_W"}) {
    const json s = at(e, (std::string("/ensemble/") + k).c_str());
    row[k] = {{"value", number_at(s, "mean") ? json(*number_at(s, "mean")) : json(nullptr)},
              {"err", number_at(s, "sem") ? json(*number_at(s, "sem")) : json(nullptr)}, {"sys", nullptr}};
  }
  if (members.is_array()) {
    int passed = 0, run = 0;
    for (const auto& m : members) {
      const auto p = number_at(m, "checks_passed"), a = number_at(m, "checks_applicable");
      if (p && a) passed += static_cast<int>(*p), run += static_cast<int>(*a);
    }
    row["checks_passed"] = passed, row["checks_run"] = run;
  }
  mark_out_of_date(row, summary_or_members_out_of_date(dir, "ensemble.json", members), "build the ensemble again to make it current");
}

/// A sweep's row: its members' numbers differ by design, so they stay on its own page.
void fill_sweep(json& row, const fs::path& dir) {
  const json s = read_json_file(dir / "sweep.json", "sfsreport-sweep");
  row["preset"] = string_or_null(at(s, "/preset_name"));
  row["date"] = string_or_null(at(s, "/provenance/time"));
  row["revision"] = string_or_null(at(s, "/provenance/git_revision"));
  const json members = at(s, "/members");
  if (members.is_array()) row["members"] = members.size();
  // The cell from the base preset the sweep recorded (preset.json beside sweep.json).
  try {
    row["cell"] = string_or_null(at(parse_tool_json(read_text(dir / "preset.json"), "preset.json"), "/geometry/type"));
  } catch (const std::exception&) {
  }
  mark_out_of_date(row, summary_or_members_out_of_date(dir, "sweep.json", members), "run the sweep again to make it current");
}

std::string raw_relative_path(const fs::path& p, const fs::path& root) { return p.lexically_relative(root).generic_string(); }

std::string href(const std::string& path);

struct Walk {
  fs::path root;
  json rows = json::array();
  json skipped = json::array();
};

/// A folder's path below the root as JSON text: a name that is not UTF-8 (a file system's names
/// are bytes) is shown with replacement characters; its link keeps the bytes (href).
std::string relative_path_of(const fs::path& p, const fs::path& root) { return utf8_text(raw_relative_path(p, root)); }

/// Walks dir's sub-folders; returns whether any folder at or below dir was indexed.
bool walk(Walk& w, const fs::path& dir) {
  std::vector<fs::path> subs;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const auto& e = *it;
    std::error_code e2;
    if (e.path().filename().string().starts_with(".")) continue;  // .git, .stamps, .member-presets
    if (e.is_symlink(e2)) {
      if (fs::is_directory(e.path(), e2)) w.skipped.push_back({{"path", relative_path_of(e.path(), w.root)}, {"kind", "link"}});
      continue;
    }
    if (e.is_directory(e2)) subs.push_back(e.path());
  }
  std::sort(subs.begin(), subs.end());
  bool found = false;
  for (const auto& sub : subs) {
    const FolderKind kind = read_folder_kind(sub);
    const std::string path = relative_path_of(sub, w.root);
    if (kind == FolderKind::run || kind == FolderKind::sweep || kind == FolderKind::ensemble) {
      json row = empty_row(path, kind);
      try {
        // Read under the folder's shared lock, as every reader of another folder: never while
        // a build replaces its files (an index over a running build shows that row unreadable).
        const RunLock reading(sub, RunLock::Mode::shared);
        if (kind == FolderKind::run) fill_run(row, sub);
        if (kind == FolderKind::sweep) fill_sweep(row, sub);
        if (kind == FolderKind::ensemble) fill_ensemble(row, sub);
      } catch (const nlohmann::json::exception& e) {  // well-formed JSON of the wrong shape
        row = empty_row(path, kind);
        row["state"] = "unreadable";
        row["reason"] = utf8_text(std::string("its ") + (kind == FolderKind::run ? "report.json" : kind == FolderKind::sweep ? "sweep.json" : "ensemble.json") +
                                  " does not have the shape sfsreport writes (" + e.what() + ")");
      } catch (const std::exception& e) {
        row = empty_row(path, kind);
        row["state"] = "unreadable";
        row["reason"] = utf8_text(e.what());  // it may quote the folder's name, of any bytes
      }
      // Said on the terminal too (the twelfth review's RJ: only index.json said it).
      if (row.value("state", "") == "unreadable") log::warn("index: " + path + ": unreadable: " + row.at("reason").get<std::string>());
      std::error_code e2;
      if (fs::is_regular_file(sub / "index.html", e2)) row["link"] = href(raw_relative_path(sub, w.root) + "/index.html");
      w.rows.push_back(row);
      found = true;
    } else if (kind == FolderKind::comparison) {
      w.skipped.push_back({{"path", path}, {"kind", to_string(kind)}});
    } else {
      // A folder that groups indexed folders is no skipped one; one that holds none is skipped
      // as a whole (what its walk found to skip is within it).
      const std::size_t before = w.skipped.size();
      if (walk(w, sub)) {
        found = true;
      } else {
        w.skipped.erase(w.skipped.begin() + static_cast<std::ptrdiff_t>(before), w.skipped.end());
        w.skipped.push_back({{"path", path}, {"kind", kind == FolderKind::absent ? std::string("empty") : to_string(kind)}});
      }
    }
  }
  return found;
}

/// "a/b c/index.html" as an href: each byte outside the unreserved set and "/" percent-encoded,
/// so that no folder name can make the link an absolute URL, a script or a fragment.
std::string href(const std::string& path) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (const unsigned char c : path) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~' || c == '/') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

std::string text(const json& v) { return v.is_string() ? v.get<std::string>() : v.is_null() ? std::string("—") : v.dump(); }

std::string value_text(const json& t) {
  return format_stat_sys(number_at(t, "value"), number_at(t, "err"), number_at(t, "sys"));
}

/// Empty when DIR/index.json is an index this tool wrote (of its schema); else why not.
std::string not_written_by_index(const fs::path& dir) {
  try {
    (void)read_json_file(dir / "index.json", "sfsreport-index");
    return {};
  } catch (const std::exception& e) {
    return e.what();
  }
}

}  // namespace

json build_index(const fs::path& dir) {
  Walk w;
  w.root = dir;
  (void)walk(w, dir);
  json counts = {{"run", 0}, {"sweep", 0}, {"ensemble", 0}};
  for (const auto& r : w.rows) counts[r.at("kind").get<std::string>()] = counts[r.at("kind").get<std::string>()].get<int>() + 1;
  fs::path named = fs::absolute(dir).lexically_normal();
  if (named.filename().empty()) named = named.parent_path();  // "runs/"
  const std::string name = named.filename().string();
  return {{"format", "sfsreport-index"},
          {"schema_version", index_schema_version},
          {"title", utf8_text("sfsreport index: " + (name.empty() ? dir.string() : name))},
          {"rows", w.rows},
          {"counts", counts},
          {"skipped", {{"count", w.skipped.size()}, {"folders", w.skipped}}},
          {"provenance", provenance()}};
}

std::string render_index_html(const json& index) {
  json rows = json::array();
  for (const auto& r : index.at("rows")) {
    const std::string kind = r.at("kind");
    std::string what = kind;
    if (r.at("members").is_number()) what += " of " + r.at("members").dump() + (kind == "sweep" ? " members" : " realisations");
    const bool has_checks = r.at("checks_passed").is_number() && r.at("checks_run").is_number();
    std::string revision = text(r.at("revision"));
    if (r.at("simulated_by").is_string() && r.at("simulated_by") != r.at("revision"))
      revision += " (simulated by " + r.at("simulated_by").get<std::string>() + ")";
    rows.push_back({{"path", r.at("path")},
                    {"has_link", r.at("link").is_string()},
                    {"link", r.at("link").is_string() ? r.at("link").get<std::string>() : std::string()},  // href'd by walk
                    {"what", what},
                    {"preset", text(r.at("preset"))},
                    {"cell", text(r.at("cell"))},
                    {"date", text(r.at("date"))},
                    {"revision", revision},
                    {"kappa", kind == "sweep" ? std::string("per member") : value_text(r.at("kappa"))},
                    {"alpha", kind == "sweep" ? std::string("per member") : value_text(r.at("alpha"))},
                    {"alpha_W", kind == "sweep" ? std::string("per member") : value_text(r.at("alpha_W"))},
                    {"checks", has_checks ? r.at("checks_passed").dump() + " of " + r.at("checks_run").dump() : std::string("—")},
                    {"state", r.at("state")},
                    {"reason", text(r.at("reason"))},
                    {"has_reason", r.at("reason").is_string()},
                    {"state_class", r.at("state") == "reported" ? "pass" : "fail"}});
  }
  json skipped = json::array();
  for (const auto& s : index.at("skipped").at("folders")) skipped.push_back({{"path", s.at("path")}, {"kind", s.at("kind")}});
  const auto& c = index.at("counts");
  const std::string summary = c.at("run").dump() + " run folders, " + c.at("sweep").dump() + " sweeps and " +
                              c.at("ensemble").dump() + " ensembles; " + index.at("skipped").at("count").dump() +
                              " other folders skipped.";
  const json view = {{"title", index.at("title")},
                     {"version", index.at("provenance").at("version")},
                     {"git_revision", index.at("provenance").at("git_revision")},
                     {"finished", index.at("provenance").at("time")},
                     {"summary", summary},
                     {"has_rows", !rows.empty()},
                     {"rows", rows},
                     {"has_skipped", !skipped.empty()},
                     {"skipped", skipped}};
  return render_html("index.html.mustache", view);
}

void index_stage(const fs::path& dir, bool force) {
  std::error_code ec;
  if (dir.empty()) throw ConfigError("index: give the folder to index");
  if (!fs::is_directory(dir, ec)) throw ConfigError("index: " + dir.string() + " is not a folder");
  refuse_inside_tool_subfolder(dir);  // (a run's figures/: its stages replace it whole)
  const FolderKind kind = read_folder_kind(dir);
  if (kind != FolderKind::absent && kind != FolderKind::foreign)
    throw ConfigError("index: " + dir.string() + " is itself a " + to_string(kind) +
                      " folder, whose index.html is its own page; index the folder that holds it");
  // One index writer at a time, as for any folder the tool writes; what a killed one left (a
  // pair half committed, its staging folder) is finished or removed first.
  const RunLock writing(dir);
  recover_folder(dir);
  // A link at either name is refused, --force or not: --force replaces a page the tool did not
  // write, and a link is no page (nothing is written through, nor over, a link in a folder).
  for (const char* f : {"index.html", "index.json"})
    if (fs::is_symlink(dir / f, ec))
      throw ConfigError("index: " + (dir / f).string() + " is a symbolic link; the tool writes no output at a link (remove it, " +
                        "or index another folder)");
  if (const std::string why = force ? std::string() : not_written_by_index(dir); !why.empty())
    for (const char* f : {"index.html", "index.json"})
      if (fs::exists(dir / f, ec))
        throw ConfigError("index: " + (dir / f).string() + " was not written by `sfsreport index` (" + why +
                          "); --force replaces it");
  const json index = build_index(dir);
  // The pair is one output set (core/output_set.hpp): both written in full, then committed,
  // so a full disk leaves the old pair, and a kill between the two renames is finished by the
  // next command in the folder (the seventh review's 1.17: a new index.json stayed beside the
  // old index.html until the next index).
  const std::string html = render_index_html(index), text = index.dump(2) + "\n";
  OutputSet set(dir, "index");
  write_text_atomic(set.staging() / "index.json", text);
  write_text_atomic(set.staging() / "index.html", html);
  set.commit();
  const auto& c = index.at("counts");
  int unreadable = 0;
  for (const auto& r : index.at("rows")) unreadable += r.value("state", "") == "unreadable" ? 1 : 0;
  log::info("index: " + c.at("run").dump() + " runs, " + c.at("sweep").dump() + " sweeps, " + c.at("ensemble").dump() +
            " ensembles (" + std::to_string(unreadable) + " unreadable), " + index.at("skipped").at("count").dump() +
            " folders skipped -> " + (dir / "index.html").string());
}

}  // namespace sfs::report
