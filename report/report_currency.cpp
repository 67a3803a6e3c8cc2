#include "report/report_currency.hpp"

#include <system_error>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/json_text.hpp"
#include "core/preset.hpp"
#include "core/run_folder.hpp"
#include "core/sha256.hpp"
#include "report/run_report.hpp"

namespace sfs::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// The string at `pointer` in `j`, or empty when it is absent or not a string.
std::string recorded(const json& j, const char* pointer) {
  const json::json_pointer p(pointer);
  return j.contains(p) && j.at(p).is_string() ? j.at(p).get<std::string>() : std::string();
}

/// Why `file` is not the one whose hash was recorded; empty when it is.
std::string differs(const fs::path& file, const std::string& shown, const std::string& hash) {
  if (hash.empty()) return "report.json records no hash of " + shown;
  std::error_code ec;
  if (fs::is_symlink(file, ec) || !fs::is_regular_file(file, ec)) return shown + " is missing";
  if (sha256_file(file) != hash) return shown + " has changed since report.json was made";
  return {};
}

/// Why `outputs` are not the files `stage`'s stamp in dir recorded (named by the first that
/// changed or went); empty when they are. Without a readable stamp: out of date when
/// `required` (the writer is a revision that stamps), else nothing can be said (a folder
/// copied from an older revision).
std::string stamped_outputs_changed(const fs::path& dir, const std::string& stage, const std::vector<fs::path>& outputs,
                                    bool required, const std::string& writer) {
  if (!stamp_outputs(RunFolder(dir), stage))
    return required ? "its stamp .stamps/" + stage + ".json, which records the hash of " + outputs.front().filename().string() +
                          ", is missing or unreadable (a command killed after its commit, or the stamp removed)"
                    : std::string();
  if (const auto changed = changed_outputs(RunFolder(dir), stage, outputs); !changed.empty())
    return changed.front() + " has been changed since " + writer + " wrote it";
  return {};
}

}  // namespace

std::string report_out_of_date(const fs::path& dir, const json& report) {
  // report.json itself as `report` wrote it (its stamp records its hash; a folder without
  // stamps, copied from elsewhere, cannot say).
  // A report that records the render stage's hashes was made by a revision that stamps it, so
  // without a readable stamp it cannot be shown current.
  const RunFolder run(dir);
  const bool stamped = !recorded(report, "/provenance/stages/render/fields_sha256").empty();
  if (auto why = stamped_outputs_changed(dir, "report", {run.report_json(), run.index_html()}, stamped, "`sfsreport report`");
      !why.empty())
    return why;
  // preset.json readable as a preset: the folder's settings, which every stage refuses
  // unreadable (the seventeenth review's 66: a run of an unreadable preset.json compared).
  try {
    (void)parse_preset(run.read_preset());
  } catch (const std::exception& e) {
    return "preset.json cannot be read as a preset (" + std::string(e.what()) + ")";
  }
  // The analysis set as analyze made it (first: an edit by hand needs analyze again, not render), analysis.json too, which report.json does not hash
  // (render and report refuse it so: check_analysis_as_made in app/stages.cpp).
  if (auto why = stamped_outputs_changed(dir, "analyze", {run.analysis(), dir / "analysis.json"}, false, "`sfsreport analyze`"); !why.empty())
    return why;
  // The render stage recorded both hashes, and the report refused to be made unless they
  // were the files' (check_inputs_belong in run_report.cpp).
  for (const auto& [name, pointer] : {std::pair{"fields.h5", "/provenance/stages/render/fields_sha256"},
                                      std::pair{"analysis.h5", "/provenance/stages/render/analysis_sha256"}})
    if (auto why = differs(dir / name, name, recorded(report, pointer)); !why.empty()) return why;
  if (!report.contains("figures") || !report.at("figures").is_array()) return "report.json lists no figures";
  json shown = report.at("figures");
  if (report.contains("data_files") && report.at("data_files").is_array())
    for (const auto& f : report.at("data_files")) shown.push_back(f);
  for (const auto& f : shown) {
    const std::string path = f.is_object() ? recorded(f, "/path") : std::string();
    // Only a file inside figures/ is looked at (the report wrote "figures/NAME").
    const fs::path rel(path);
    if (path.empty() || rel.is_absolute() || rel.begin() == rel.end() || *rel.begin() != "figures" ||
        path.find("..") != std::string::npos)
      return "report.json lists a figure that is not a file inside figures/";
    if (auto why = differs(dir / rel, path, recorded(f, "/sha256")); !why.empty()) return why;
  }
  return {};
}

std::string summary_stage(const std::string& summary_file) { return fs::path(summary_file).stem().string(); }

namespace {

StageInputs summary_inputs(const fs::path& dir, const std::string& summary_file) {
  // The page's figures too (a sweep's sweep_width.png): the page shows them.
  return {summary_stage(summary_file), json::object(), {}, {dir / summary_file, dir / "index.html", dir / "figures"}};
}

}  // namespace

std::string summary_out_of_date(const fs::path& dir, const std::string& summary_file, bool made_here) {
  return stamped_outputs_changed(dir, summary_stage(summary_file), summary_inputs(dir, summary_file).outputs, made_here,
                                 "sfsreport");
}

void record_summary(const fs::path& dir, const std::string& summary_file) {
  record_stage(RunFolder(dir), summary_inputs(dir, summary_file));
}

std::string remedy_for_out_of_date(const std::string& why) {
  // Report refuses figures changed since render drew them, figures drawn from other fields or
  // analysis (the tenth review's F13), an analysis set edited since analyze made it, and an
  // unreadable preset.json: each needs the stage before it again.
  if (why.starts_with("preset.json")) return "restore preset.json, or run `sfsreport build DIR --force`";
  if (why.find("since `sfsreport analyze` wrote it") != std::string::npos)
    return "run `sfsreport analyze DIR --force`, `sfsreport render DIR`, then `sfsreport report DIR`";
  if (why.starts_with("figures/")) return "run `sfsreport render DIR --force`, then `sfsreport report DIR`";
  if (why.starts_with("fields.h5")) return "run `sfsreport analyze DIR`, `sfsreport render DIR`, then `sfsreport report DIR`";
  if (why.starts_with("analysis.h5")) return "run `sfsreport render DIR`, then `sfsreport report DIR`";
  return "run `sfsreport report DIR`";
}

json read_current_run_report(const fs::path& dir, const std::string& who, const std::string& missing_hint) {
  const fs::path file = dir / "report.json";
  json r = read_run_report(file, who, missing_hint);
  if (const std::string why = report_out_of_date(dir, r); !why.empty()) {
    std::string remedy = remedy_for_out_of_date(why);
    for (std::size_t at = remedy.find("DIR"); at != std::string::npos; at = remedy.find("DIR", at + dir.string().size()))
      remedy.replace(at, 3, dir.string());
    throw RuntimeError(who + ": " + file.string() + " is out of date: " + why + "; " + remedy + " to make it current");
  }
  return r;
}

}  // namespace sfs::report
