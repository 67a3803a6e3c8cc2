#include "core/run_folder.hpp"

#include <optional>
#include <set>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/json_text.hpp"
#include "core/preset.hpp"
#include "core/provenance.hpp"
#include "core/sha256.hpp"

#include <algorithm>

namespace sfs {

namespace fs = std::filesystem;
using nlohmann::json;

RunFolder::RunFolder(fs::path dir) : dir_(std::move(dir)) {}

void RunFolder::create() const {
  std::error_code ec;
  fs::create_directories(figures(), ec);
  if (ec) throw RuntimeError("cannot create run folder '" + dir_.string() + "': " + ec.message());
}

json RunFolder::read_preset() const {
  // A run's preset.json is a preset like any other: one of a bad shape is bad input (exit 2,
  // the key named), as `-p FILE` would be.
  if (!fs::exists(preset()))
    throw ConfigError("'" + dir_.string() + "' is not a run folder: it has no preset.json");
  json j = parse_json_text(read_preset_text(preset(), "run preset"), "run preset '" + preset().string() + "'");
  if (!j.is_object())
    throw ConfigError("run preset '" + preset().string() + "' is not a preset: it holds a JSON " + std::string(j.type_name()) +
                      ", not an object of keys");
  return j;
}

namespace {

fs::path stamp_path(const RunFolder& run, const std::string& stage) {
  return run.dir() / ".stamps" / (stage + ".json");
}

std::string input_key(const RunFolder& run, const StageInputs& s) {
  std::string text = version_string() + "\n" + s.stage + "\n" + s.preset_part.dump() + "\n";
  for (const auto& f : s.files) {
    text += f.lexically_relative(run.dir()).string() + " ";  // figures/map_theta.png, not map_theta.png
    text += fs::exists(f) ? sha256_file(f) : std::string("missing");
    text += "\n";
  }
  return sha256_hex(text);
}

std::vector<fs::path> output_files(const fs::path& p) {
  std::vector<fs::path> out;
  if (fs::is_directory(p)) {
    // A killed writer's temporaries are never outputs.
    for (const auto& e : fs::recursive_directory_iterator(p))
      if (e.is_regular_file() && !is_temporary_name(e.path())) out.push_back(e.path());
    std::sort(out.begin(), out.end());
  } else {
    out.push_back(p);
  }
  return out;
}

}  // namespace

bool stage_up_to_date(const RunFolder& run, const StageInputs& s) {
  const auto path = stamp_path(run, s.stage);
  if (!fs::exists(path)) return false;
  json stamp;
  try {
    stamp = parse_tool_json(read_text(path), path.string());
  } catch (const std::exception&) {
    return false;
  }
  // Any other shape (a hand-edited or foreign stamp) is a stamp of nothing.
  if (!stamp.is_object() || !stamp.contains("outputs") || !stamp.at("outputs").is_object()) return false;
  if (stamp.value("inputs", json()) != input_key(run, s)) return false;
  const auto& outs = stamp.at("outputs");
  std::size_t found = 0;
  for (const auto& o : s.outputs) {
    if (!fs::exists(o)) return false;
    for (const auto& f : output_files(o)) {
      const auto rel = fs::relative(f, run.dir()).string();
      if (!outs.contains(rel) || outs[rel] != sha256_file(f)) return false;
      ++found;
    }
  }
  // And none of the files it made is gone (a figure deleted from figures/).
  return found == outs.size();
}

std::optional<json> stamp_outputs(const RunFolder& run, const std::string& stage) {
  const fs::path path = stamp_path(run, stage);
  std::error_code ec;
  if (fs::is_symlink(path, ec) || !fs::is_regular_file(path, ec)) return std::nullopt;
  try {
    const json stamp = parse_tool_json(read_text(path), path.string());
    if (stamp.is_object() && stamp.contains("outputs") && stamp.at("outputs").is_object()) return stamp.at("outputs");
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

std::vector<std::string> changed_outputs(const RunFolder& run, const std::string& stage, const std::vector<fs::path>& outputs) {
  std::vector<std::string> changed;
  const auto recorded = stamp_outputs(run, stage);
  if (!recorded) return changed;
  const auto& outs = *recorded;
  std::set<std::string> seen;
  for (const auto& o : outputs)
    if (fs::exists(o))
      for (const auto& f : output_files(o)) {
        const auto rel = fs::relative(f, run.dir()).string();
        seen.insert(rel);
        if (!outs.contains(rel) || outs.at(rel) != sha256_file(f)) changed.push_back(rel);
      }
  for (const auto& [rel, hash] : outs.items())
    if (!seen.contains(rel)) changed.push_back(rel + " (gone)");
  return changed;
}

std::vector<std::string> files_not_made_by(const RunFolder& run, const std::string& stage, const fs::path& folder) {
  std::vector<std::string> foreign;
  const auto recorded = stamp_outputs(run, stage);
  std::error_code ec;
  if (!recorded || !fs::is_directory(fs::symlink_status(folder, ec))) return foreign;
  for (const auto& f : output_files(folder)) {
    const auto rel = fs::relative(f, run.dir()).string();
    if (!recorded->contains(rel)) foreign.push_back(rel);
  }
  return foreign;
}

void refuse_files_not_made_by(const RunFolder& run, const std::string& stage, const fs::path& folder) {
  if (const auto foreign = files_not_made_by(run, stage, folder); !foreign.empty())
    throw ConfigError("'" + (run.dir() / foreign.front()).string() + "' is not a file sfsreport made (the " + stage +
                      " stamp does not list it), inside " + folder.filename().string() +
                      "/, which sfsreport replaces as a whole with its own files: move it out of " + folder.string() + " first");
}

void record_stage(const RunFolder& run, const StageInputs& s) {
  json outs = json::object();
  for (const auto& o : s.outputs)
    if (fs::exists(o))
      for (const auto& f : output_files(o)) outs[fs::relative(f, run.dir()).string()] = sha256_file(f);
  const json stamp = {{"stage", s.stage}, {"inputs", input_key(run, s)}, {"outputs", outs},
                      {"time", utc_now()}};
  write_text_atomic(stamp_path(run, s.stage), stamp.dump(2) + "\n");
}

}  // namespace sfs
