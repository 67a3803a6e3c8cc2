#pragma once
// What a library prints by itself would pass --quiet and the log: Mesa prints "Warning:
// extension ... cannot be disabled" on stdout for a MESA_EXTENSION_OVERRIDE it cannot honour,
// from its context creation. While a CapturedLibraryOutput lives, file descriptors 1 and 2
// (stdio flushed first) go to an anonymous file; when it ends they are restored and what was
// captured goes through the tool's log, one warning per line, prefixed with the library's
// name. A crash meanwhile still reaches the terminal: core/crash_report.cpp writes to its own
// copy of the original stderr.
#include <string>

namespace sfs {

class CapturedLibraryOutput {
public:
  /// `source`: the library named in the log ("Mesa").
  explicit CapturedLibraryOutput(std::string source);
  ~CapturedLibraryOutput();
  CapturedLibraryOutput(const CapturedLibraryOutput&) = delete;
  CapturedLibraryOutput& operator=(const CapturedLibraryOutput&) = delete;

private:
  std::string source_;
  int saved_out_ = -1, saved_err_ = -1;  ///< the original stdout and stderr
  int capture_ = -1;                     ///< the anonymous file
};

}  // namespace sfs
