#include "report/report_currency.hpp"

#include <system_error>

#include "core/errors.hpp"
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

}  // namespace

std::string report_out_of_date(const fs::path& dir, const json& report) {
  // report.json itself as `report` wrote it (its stamp records its hash; a folder without
  // stamps, copied from elsewhere, cannot say).
  const RunFolder run(dir);
  if (const auto changed = changed_outputs(run, "report", {run.report_json(), run.index_html()}); !changed.empty())
    return changed.front() + " has been changed since `sfsreport report` wrote it";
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

json read_current_run_report(const fs::path& dir, const std::string& who, const std::string& missing_hint) {
  const fs::path file = dir / "report.json";
  json r = read_run_report(file, who, missing_hint);
  if (const std::string why = report_out_of_date(dir, r); !why.empty())
    throw RuntimeError(who + ": " + file.string() + " is out of date: " + why + "; run `sfsreport report " + dir.string() +
                       "` to make it current");
  return r;
}

}  // namespace sfs::report
