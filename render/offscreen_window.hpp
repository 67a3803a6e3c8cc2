#pragma once
// The one window factory (docs/design.md §10): an OSMesa context on our own buffer,
// handed to a vtkGenericOpenGLRenderWindow. No X server is needed and an unset DISPLAY
// never reaches VTK's X window (which would abort the process).
//
// Debian's VTK 9.1 is built for GLX; its GLEW resolves GL through glXGetProcAddressARB
// and asks for a current display. glx_shim.cpp, linked into every executable that
// renders, answers those calls from OSMesa (see there).
//
// Backends: SFS_GL_BACKEND=glx uses VTK's own X window (off-screen) on the DISPLAY --
// the Xvfb fallback, which the render stage picks by itself when no OSMesa context can be
// made (it re-runs itself on an Xvfb server of its own); anything else is OSMesa.
#include <memory>
#include <string>

class vtkRenderWindow;

namespace sfs::render {

class OffscreenWindow {
public:
  OffscreenWindow(int width, int height);
  ~OffscreenWindow();
  OffscreenWindow(const OffscreenWindow&) = delete;
  OffscreenWindow& operator=(const OffscreenWindow&) = delete;

  [[nodiscard]] vtkRenderWindow* window() const;
  /// "osmesa" or "glx", for the log.
  [[nodiscard]] std::string backend() const;

  /// True when SFS_GL_BACKEND=glx.
  [[nodiscard]] static bool glx_backend();
  /// Whether an OSMesa context can be made here (SFS_OSMESA_DISABLE=1 says no, for tests).
  /// Asked in a child process; a crash there (Mesa's, on settings it does not know) throws,
  /// naming Mesa's settings (ConfigError when any is set).
  [[nodiscard]] static bool osmesa_available();
  /// "; Mesa's settings here: ..." when any Mesa variable is set, else empty: for messages.
  [[nodiscard]] static std::string mesa_settings_note();

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sfs::render
