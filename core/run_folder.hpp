#pragma once
// A run folder (README, "Outputs"):
//   DIR/preset.json  the effective preset
//   DIR/fields.h5    coarse-grained fields (simulate, or lammps import)
//   DIR/analysis.h5  SFS analysis (analyze)
//   DIR/figures/     PNG figures and .vti/.vtp files (render)
//   DIR/report.json, DIR/index.html (report)
//   DIR/run.log      every log line of every stage
//   DIR/.stamps/     one stamp per stage: the hash of its inputs and of its outputs
// A stage is up to date when its stamp's input hash matches the current inputs (the
// relevant preset part, the input files' contents, the tool version) and every
// recorded output still exists with the recorded hash.
#include <filesystem>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace sfs {

class RunFolder {
public:
  explicit RunFolder(std::filesystem::path dir);
  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }
  [[nodiscard]] std::filesystem::path preset() const { return dir_ / "preset.json"; }
  [[nodiscard]] std::filesystem::path fields() const { return dir_ / "fields.h5"; }
  [[nodiscard]] std::filesystem::path analysis() const { return dir_ / "analysis.h5"; }
  [[nodiscard]] std::filesystem::path figures() const { return dir_ / "figures"; }
  [[nodiscard]] std::filesystem::path report_json() const { return dir_ / "report.json"; }
  [[nodiscard]] std::filesystem::path index_html() const { return dir_ / "index.html"; }
  [[nodiscard]] std::filesystem::path log() const { return dir_ / "run.log"; }
  /// The finished simulation's checkpoints (settled.ckpt, drive.ckpt, final.ckpt), one set
  /// with the fields.h5 they made.
  [[nodiscard]] std::filesystem::path checkpoints() const { return dir_ / "checkpoints"; }
  /// The checkpoints of a simulation not yet finished, which --resume continues: apart from
  /// checkpoints/, so that a simulation killed half-way leaves the finished one's whole.
  [[nodiscard]] std::filesystem::path unfinished_checkpoints() const { return dir_ / "checkpoints-unfinished"; }
  /// The engine's checkpoints, the only files of checkpoints/ (and its unfinished copy): the
  /// settled packing, the drive's latest state, the finished run's.
  static constexpr const char* settled_checkpoint = "settled.ckpt";
  static constexpr const char* drive_checkpoint = "drive.ckpt";
  static constexpr const char* final_checkpoint = "final.ckpt";
  [[nodiscard]] static bool is_checkpoint_name(const std::string& name) {
    return name == settled_checkpoint || name == drive_checkpoint || name == final_checkpoint;
  }

  /// Creates the folder (and figures/) if needed.
  void create() const;
  /// Reads DIR/preset.json strictly; throws ConfigError (bad input) naming the file, and the
  /// key where one is at fault, when it is missing or of a bad shape.
  [[nodiscard]] nlohmann::json read_preset() const;

private:
  std::filesystem::path dir_;
};

/// What a stage reads and writes, for deciding whether it must run again.
struct StageInputs {
  std::string stage;                          ///< "simulate", "analyze", ...
  nlohmann::json preset_part;                 ///< the preset keys the stage depends on
  std::vector<std::filesystem::path> files;   ///< input files, hashed by content
  std::vector<std::filesystem::path> outputs; ///< what it writes
};

/// True when the stage's stamp matches its inputs and outputs are intact.
[[nodiscard]] bool stage_up_to_date(const RunFolder& run, const StageInputs& s);
/// The files of `outputs` (relative to the run folder) that differ from what the stage's stamp
/// recorded it made, or that it made and are gone; empty without a readable stamp (a folder
/// from elsewhere). Unlike stage_up_to_date it ignores the tool's version: an output edited
/// by hand since its stage wrote it is named, whichever revision wrote it.
[[nodiscard]] std::vector<std::string> changed_outputs(const RunFolder& run, const std::string& stage,
                                                       const std::vector<std::filesystem::path>& outputs);
/// The outputs (relative path -> SHA-256) the stage's stamp in run records; none when the
/// stamp is missing, a link, or unreadable (a stamp of nothing).
[[nodiscard]] std::optional<nlohmann::json> stamp_outputs(const RunFolder& run, const std::string& stage);
/// The files under `folder` (a folder the stage replaces whole, figures/) that the stage's
/// stamp does not list as its outputs: a user's, put there since. Empty without a readable
/// stamp (a folder copied from elsewhere cannot say).
[[nodiscard]] std::vector<std::string> files_not_made_by(const RunFolder& run, const std::string& stage,
                                                         const std::filesystem::path& folder);
/// Refuses (ConfigError, naming the first) files under `folder` that files_not_made_by finds:
/// a folder the stage replaces whole would take a user's file with it.
void refuse_files_not_made_by(const RunFolder& run, const std::string& stage, const std::filesystem::path& folder);
/// Records the stamp after a successful stage (atomic).
void record_stage(const RunFolder& run, const StageInputs& s);

}  // namespace sfs
