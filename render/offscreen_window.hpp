#pragma once
// The one window factory (DESIGN.md "Rendering"): an OSMesa context on our own buffer,
// handed to a vtkGenericOpenGLRenderWindow. No X server is needed and an unset DISPLAY
// never reaches VTK's X window (which would abort the process).
//
// Debian's VTK 9.1 is built for GLX; its GLEW resolves GL through glXGetProcAddressARB
// and asks for a current display. glx_shim.cpp, linked into every executable that
// renders, answers those calls from OSMesa (see there).
#include <memory>
#include <string>

class vtkGenericOpenGLRenderWindow;

namespace sfs::render {

class OffscreenWindow {
public:
  OffscreenWindow(int width, int height);
  ~OffscreenWindow();
  OffscreenWindow(const OffscreenWindow&) = delete;
  OffscreenWindow& operator=(const OffscreenWindow&) = delete;

  [[nodiscard]] vtkGenericOpenGLRenderWindow* window() const;
  /// "osmesa" (the only backend so far), for the log.
  [[nodiscard]] std::string backend() const { return "osmesa"; }

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sfs::render
