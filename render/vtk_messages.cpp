#include "render/vtk_messages.hpp"

#include <string>

#include <vtkLogger.h>
#include <vtkObjectFactory.h>
#include <vtkOutputWindow.h>
#include <vtkSmartPointer.h>

#include "core/log.hpp"

namespace sfs::render {

namespace {

/// text without ANSI escape sequences (ESC [ … final byte) and trailing newlines, on one line.
std::string plain(const char* text) {
  std::string out;
  for (const char* c = text ? text : ""; *c; ++c) {
    if (*c == '\x1b' && c[1] == '[') {
      c += 2;
      while (*c && !(*c >= '@' && *c <= '~')) ++c;
      if (!*c) break;
      continue;
    }
    out += *c;
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r' || out.back() == ' ')) out.pop_back();
  // One log line: VTK puts "ERROR: In FILE, line N" and the message on lines of their own.
  for (char& c : out)
    if (c == '\n' || c == '\r') c = ' ';
  return out;
}

/// VTK's output window, written to the tool's log (warnings: off the terminal when quiet).
class LoggedOutputWindow : public vtkOutputWindow {
public:
  static LoggedOutputWindow* New();
  vtkTypeMacro(LoggedOutputWindow, vtkOutputWindow)
  void DisplayText(const char* text) override { log::warn("VTK: " + plain(text)); }

protected:
  LoggedOutputWindow() = default;
};
vtkStandardNewMacro(LoggedOutputWindow);

}  // namespace

void route_vtk_messages_to_log() {
  static const bool installed = [] {
    vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
    const vtkSmartPointer<LoggedOutputWindow> window = vtkSmartPointer<LoggedOutputWindow>::New();
    vtkOutputWindow::SetInstance(window);
    return true;
  }();
  (void)installed;
}

}  // namespace sfs::render
