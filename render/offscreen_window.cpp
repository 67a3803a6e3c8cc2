#include "render/offscreen_window.hpp"

#include <GL/osmesa.h>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkNew.h>
#include <vtkSmartPointer.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <string>
#include <vector>
#include <vtkRenderWindow.h>

#include "core/child_process.hpp"
#include "core/crash_report.hpp"
#include "core/errors.hpp"
#include "core/library_output.hpp"
#include "render/render_environment.hpp"
#include "render/vtk_messages.hpp"

namespace sfs::render {

bool OffscreenWindow::glx_backend() {
  const char* b = std::getenv("SFS_GL_BACKEND");
  return b && std::string(b) == "glx";
}

namespace {

/// Whether an OSMesa OpenGL 3.2 core context can be made (in this process).
bool osmesa_context_can_be_made() {
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 2, 0};
  OSMesaContext c = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!c) return false;
  OSMesaDestroyContext(c);
  return true;
}

/// osmesa_context_can_be_made, asked in a child process (below).
bool osmesa_probe();

}  // namespace

bool OffscreenWindow::osmesa_available() {
  const char* off = std::getenv("SFS_OSMESA_DISABLE");
  if (off && std::string(off) == "1") return false;
  // Asked once per process (a command's settings check, then its render stage).
  static std::optional<bool> answer;
  if (!answer) answer = osmesa_probe();
  return *answer;
}

namespace {

bool osmesa_probe() {
  // Asked in a child process: Mesa crashes on some settings (GALLIUM_DRIVER=bogus dies with
  // SIGSEGV inside OSMesaCreateContextAttribs), and a crash there must become a message here.
  // The child only makes and drops a context, then leaves with _exit (no atexit handler, no
  // stdio flush of the parent's buffers).
  const pid_t child = ::fork();
  if (child < 0) throw RuntimeError(std::string("render: cannot start the OSMesa probe: ") + std::strerror(errno));
  if (child == 0) {
    drop_crash_report();  // a crash here is the parent's to report, in its words
    // What Mesa prints here it prints again for the parent's own context, which logs it.
    if (const int null = ::open("/dev/null", O_WRONLY); null >= 0) ::dup2(null, STDOUT_FILENO), ::dup2(null, STDERR_FILENO);
    ::_exit(osmesa_context_can_be_made() ? 0 : 1);
  }
  int status = 0;
  for (int waited_ms = 0;; waited_ms += 10) {
    const pid_t done = ::waitpid(child, &status, WNOHANG);
    if (done == child) break;
    if (done < 0 && errno != EINTR) throw RuntimeError(std::string("render: the OSMesa probe was lost: ") + std::strerror(errno));
    if (waited_ms > 60000) {
      ::kill(child, SIGKILL), ::waitpid(child, &status, 0);
      throw RuntimeError("render: Mesa made no OpenGL context in 60 s" + OffscreenWindow::mesa_settings_note());
    }
    ::usleep(10000);
  }
  if (WIFSIGNALED(status)) {
    const std::string what = "render: Mesa crashed (" + signal_name(WTERMSIG(status)) + ") while making an OpenGL context";
    // Mesa's own settings are then the likely cause, and the user's to change.
    if (!mesa_environment().empty()) throw ConfigError(what + OffscreenWindow::mesa_settings_note());
    throw RuntimeError(what + " (the Mesa of libosmesa6 may be broken here)");
  }
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

}  // namespace

std::string OffscreenWindow::mesa_settings_note() {
  const std::string set = mesa_environment();
  return set.empty() ? std::string() : "; Mesa's settings here: " + set + " (unset them, or name a driver this Mesa has, such as GALLIUM_DRIVER=llvmpipe or softpipe)";
}

struct OffscreenWindow::Impl {
  bool glx = false;
  OSMesaContext context = nullptr;
  std::vector<unsigned char> buffer;
  int width = 0, height = 0;
  vtkSmartPointer<vtkRenderWindow> x_window;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window;
  vtkNew<vtkCallbackCommand> make_current, is_current, frame;

  void current() {
    if (!OSMesaMakeCurrent(context, buffer.data(), GL_UNSIGNED_BYTE, width, height))
      throw RuntimeError("OSMesaMakeCurrent failed");
  }
};

OffscreenWindow::OffscreenWindow(int width, int height) : impl_(std::make_unique<Impl>()) {
  route_vtk_messages_to_log();
  auto& m = *impl_;
  m.width = width, m.height = height;
  if (glx_backend()) {
    if (!std::getenv("DISPLAY")) throw RuntimeError("SFS_GL_BACKEND=glx needs a DISPLAY (run under xvfb-run)");
    m.glx = true;
    m.x_window = vtkSmartPointer<vtkRenderWindow>::New();
    m.x_window->SetOffScreenRendering(1);
    m.x_window->SetSize(width, height);
    return;
  }
  if (std::getenv("SFS_OSMESA_DISABLE") && std::string(std::getenv("SFS_OSMESA_DISABLE")) == "1")
    throw RuntimeError("OSMesa disabled by SFS_OSMESA_DISABLE=1");
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 8,
                         OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                         OSMESA_CONTEXT_MINOR_VERSION, 2, 0};
  m.buffer.assign(static_cast<std::size_t>(width) * height * 4, 0);
  {
    // Mesa prints its own warnings here (a MESA_EXTENSION_OVERRIDE it cannot
    // honour): they go through the log, off the terminal under --quiet.
    const CapturedLibraryOutput mesa_lines("Mesa");
    m.context = OSMesaCreateContextAttribs(attribs, nullptr);
    if (m.context) m.current();
  }
  if (!m.context) throw RuntimeError("cannot create an OSMesa OpenGL 3.2 core context (libosmesa6)" + mesa_settings_note());

  m.window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  m.window->SetSize(width, height);
  m.window->SetOffScreenRendering(1);
  m.window->SetIsDirect(1);
  m.window->SetSupportsOpenGL(1);
  m.window->SetReadyForRendering(true);
  // VTK asks the window to make its context current before drawing: re-bind ours.
  m.make_current->SetClientData(&m);
  m.make_current->SetCallback([](vtkObject*, unsigned long, void* client, void*) {
    static_cast<Impl*>(client)->current();
  });
  m.window->AddObserver(vtkCommand::WindowMakeCurrentEvent, m.make_current);
  m.is_current->SetCallback([](vtkObject*, unsigned long, void*, void* call) {
    *static_cast<bool*>(call) = true;
  });
  m.window->AddObserver(vtkCommand::WindowIsCurrentEvent, m.is_current);
  m.frame->SetCallback([](vtkObject*, unsigned long, void*, void*) {});
  m.window->AddObserver(vtkCommand::WindowFrameEvent, m.frame);
  m.window->InitializeFromCurrentContext();
}

OffscreenWindow::~OffscreenWindow() {
  auto& m = *impl_;
  if (m.x_window) m.x_window->Finalize();
  m.x_window = nullptr;
  if (m.window) m.window->Finalize();
  m.window = nullptr;
  if (m.context) OSMesaDestroyContext(m.context);
}

std::string OffscreenWindow::backend() const { return impl_->glx ? "glx" : "osmesa"; }

vtkRenderWindow* OffscreenWindow::window() const {
  return impl_->glx ? impl_->x_window.Get() : static_cast<vtkRenderWindow*>(impl_->window.Get());
}

}  // namespace sfs::render
