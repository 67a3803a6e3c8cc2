#pragma once
// One log for the whole program: lines go to the terminal (stderr) unless quiet,
// and always to the run folder's run.log once one is opened. Progress lines
// (steps, simulated time, ETA) are shown only on an interactive terminal.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>

namespace sfs::log {

/// Quiet: nothing on the terminal except errors. Set by --quiet and by CI=true.
void set_quiet(bool quiet);
[[nodiscard]] bool quiet();
/// Appends every later line to this file (run.log).
void open_file(const std::filesystem::path& path);
void close_file();

void info(const std::string& line);
void warn(const std::string& line);
/// Errors always reach the terminal.
void error(const std::string& line);

/// A progress line rewritten in place on a terminal; silent when quiet or not a TTY.
class Progress {
public:
  Progress(std::string label, std::int64_t total);
  /// done: units finished; extra: free text appended (e.g. "t = 12.3 t0").
  void update(std::int64_t done, const std::string& extra = "");
  void finish();

private:
  std::string label_;
  std::int64_t total_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace sfs::log
