#include "core/library_output.hpp"

#include <algorithm>
#include <cstdio>
#include <sys/mman.h>
#include <unistd.h>

#include "core/log.hpp"

namespace sfs {

CapturedLibraryOutput::CapturedLibraryOutput(std::string source) : source_(std::move(source)) {
  std::fflush(stdout), std::fflush(stderr);
  capture_ = ::memfd_create("sfsreport-library-output", MFD_CLOEXEC);
  if (capture_ < 0) return;  // nothing captured: the library's lines reach the terminal as before
  saved_out_ = ::dup(STDOUT_FILENO), saved_err_ = ::dup(STDERR_FILENO);
  if (saved_out_ < 0 || saved_err_ < 0 || ::dup2(capture_, STDOUT_FILENO) < 0 || ::dup2(capture_, STDERR_FILENO) < 0) {
    if (saved_out_ >= 0) ::dup2(saved_out_, STDOUT_FILENO), ::close(saved_out_);
    if (saved_err_ >= 0) ::dup2(saved_err_, STDERR_FILENO), ::close(saved_err_);
    ::close(capture_);
    saved_out_ = saved_err_ = capture_ = -1;
  }
}

CapturedLibraryOutput::~CapturedLibraryOutput() {
  if (capture_ < 0) return;
  std::fflush(stdout), std::fflush(stderr);
  ::dup2(saved_out_, STDOUT_FILENO), ::close(saved_out_);
  ::dup2(saved_err_, STDERR_FILENO), ::close(saved_err_);
  std::string text;
  char buffer[4096];
  ::lseek(capture_, 0, SEEK_SET);
  for (ssize_t n; text.size() < (1u << 20) && (n = ::read(capture_, buffer, sizeof buffer)) > 0;)
    text.append(buffer, static_cast<std::size_t>(n));
  ::close(capture_);
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const std::string line = text.substr(at, end - at);
    if (line.find_first_not_of(" \t\r") != std::string::npos) log::warn(source_ + ": " + line);
    at = end + 1;
  }
}

}  // namespace sfs
