#pragma once
// Outputs are written under a temporary name beside the target and renamed into
// place only when complete, so a failed or interrupted stage never leaves a
// half-written file where a good one was (rename is atomic within a filesystem).
#include <cstdint>
#include <utility>
#include <vector>
#include <filesystem>
#include <string_view>

namespace sfs {

class AtomicFile {
public:
  explicit AtomicFile(std::filesystem::path target);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  /// Removes the temporary file unless commit() ran.
  ~AtomicFile();

  /// Where the writer must write.
  [[nodiscard]] const std::filesystem::path& temp_path() const { return temp_; }
  [[nodiscard]] const std::filesystem::path& target() const { return target_; }
  /// Renames the temporary file onto the target. Throws RuntimeError on failure.
  void commit();

private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

/// Whether a file name is one of AtomicFile's temporaries (".NAME.tmp.PID").
[[nodiscard]] bool is_temporary_name(const std::filesystem::path& p);

/// The file in every staging folder the tool makes (core/output_set.hpp): only a folder of a
/// temporary's name that holds it is the tool's to remove.
inline constexpr const char* staging_marker = ".sfsreport-staging.tmp.0";
/// The stages that stage their outputs (core/output_set.hpp): a staging folder is named
/// `.STAGE.tmp.PID` after one of them, and the cleanup takes a folder of a temporary's name
/// without the marker (a staging folder killed before its marker was in) only when its name is
/// one of these: `.empty.tmp.9` is a user's.
inline constexpr const char* staging_stages[] = {"simulate", "analyze", "render", "report", "sweep",
                                                 "ensemble", "compare", "export", "index"};
/// Whether p's name is that of a staging folder: `.STAGE.tmp.PID`, STAGE one of staging_stages.
[[nodiscard]] bool is_staging_name(const std::filesystem::path& p);
/// The record of a stage's outputs being committed (core/output_set.hpp): while it is there,
/// the folder holds half of one set beside half of another.
inline constexpr const char* commit_record_file = ".sfsreport-commit.json";

/// Removes the temporaries a killed writer left in dir and the tool's own sub-folders of it
/// (is_tool_subfolder; a user's sub-folder is left alone): files of a temporary's name, and
/// folders of one that hold the staging marker; never a nested folder of its own
/// (is_folder_of_its_own: a sweep's member has its own writer), whatever its name; the
/// caller must hold the folder's lock (run_lock.hpp), so that no live writer owns them.
void remove_stale_temporaries(const std::filesystem::path& dir);

/// Whether a folder is an sfsreport folder of its own (it has a lock or a kind: a run, sweep,
/// ensemble or comparison folder), and so has its own writer.
[[nodiscard]] bool is_folder_of_its_own(const std::filesystem::path& dir);

/// Writes text to path atomically.
void write_text_atomic(const std::filesystem::path& path, std::string_view text);

/// Writes files that belong together (index.json and its index.html): every one is written
/// in full under its temporary name before any replaces its target, so that a failed write
/// leaves all the earlier files.
void write_texts_atomic(const std::vector<std::pair<std::filesystem::path, std::string_view>>& files);

/// Reads a whole file; throws RuntimeError naming the file when it cannot, when it is not a
/// regular file (a FIFO or a device could never end: read through a link too), or when it is
/// longer than max_bytes (read no further).
[[nodiscard]] std::string read_text(const std::filesystem::path& path, std::size_t max_bytes = SIZE_MAX);

}  // namespace sfs
