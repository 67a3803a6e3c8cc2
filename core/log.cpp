#include "core/log.hpp"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sys/stat.h>
#include <unistd.h>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/provenance.hpp"

namespace sfs::log {

namespace {
std::mutex mutex;
bool quiet_flag = false;
std::ofstream file;

void emit(const char* tag, const std::string& raw, bool to_terminal) {
  // A line may quote input (a folder's name, a key): its control characters are written out.
  const std::string line = message_text(raw);
  std::lock_guard lock(mutex);
  if (file.is_open()) file << utc_now() << ' ' << tag << ' ' << line << '\n' << std::flush;
  if (to_terminal) std::cerr << line << '\n';
}
}  // namespace

void set_quiet(bool q) { quiet_flag = q; }
bool quiet() { return quiet_flag; }

void open_file(const std::filesystem::path& path) {
  std::lock_guard lock(mutex);
  if (file.is_open()) file.close();
  // The log is the one file appended in place: a run.log with other hard links would have
  // the lines appended to a file outside the folder too. It becomes a file of its own first,
  // its lines copied (the folder's other files are replaced by renames, which a hard link
  // does not follow).
  struct stat st {};
  const bool there = ::lstat(path.c_str(), &st) == 0;
  if (there && !S_ISREG(st.st_mode))  // a FIFO would block every command, a folder lose the log
    throw ConfigError("'" + path.string() + "' is not a regular file (a folder, FIFO or device): sfsreport appends its log " +
                      "to a file of its own there; remove it");
  if (there && st.st_nlink > 1) {
    AtomicFile own(path);
    std::error_code ec;
    std::filesystem::copy_file(path, own.temp_path(), std::filesystem::copy_options::overwrite_existing, ec);
    if (ec) throw RuntimeError("cannot make '" + path.string() + "' (which has other hard links) a file of its own: " + ec.message());
    own.commit();
  }
  file.open(path, std::ios::app);
}

void close_file() {
  std::lock_guard lock(mutex);
  if (file.is_open()) file.close();
}

void info(const std::string& line) { emit("INFO ", line, !quiet_flag); }
void warn(const std::string& line) { emit("WARN ", "warning: " + line, !quiet_flag); }
void error(const std::string& line) { emit("ERROR", "error: " + line, true); }

Progress::Progress(std::string label, std::int64_t total)
    : label_(std::move(label)),
      total_(total),
      enabled_(!quiet_flag && ::isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

void Progress::update(std::int64_t done, const std::string& extra) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(250) && done < total_) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double frac = total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
  const double eta = frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0;
  std::fprintf(stderr, "\r%s step %lld/%lld (%5.1f%%)  %s  ETA %.0f s   ", label_.c_str(),
               static_cast<long long>(done), static_cast<long long>(total_), 100.0 * frac,
               extra.c_str(), eta);
  std::fflush(stderr);
}

void Progress::finish() {
  if (!enabled_) return;
  std::fprintf(stderr, "\n");
}

}  // namespace sfs::log
