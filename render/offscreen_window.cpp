#include "render/offscreen_window.hpp"

#include <GL/osmesa.h>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkNew.h>
#include <vtkSmartPointer.h>

#include <vector>

#include "core/errors.hpp"

namespace sfs::render {

struct OffscreenWindow::Impl {
  OSMesaContext context = nullptr;
  std::vector<unsigned char> buffer;
  int width = 0, height = 0;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window;
  vtkNew<vtkCallbackCommand> make_current, is_current, frame;

  void current() {
    if (!OSMesaMakeCurrent(context, buffer.data(), GL_UNSIGNED_BYTE, width, height))
      throw RuntimeError("OSMesaMakeCurrent failed");
  }
};

OffscreenWindow::OffscreenWindow(int width, int height) : impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  m.width = width, m.height = height;
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 8,
                         OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                         OSMESA_CONTEXT_MINOR_VERSION, 2, 0};
  m.context = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!m.context) throw RuntimeError("cannot create an OSMesa OpenGL 3.2 core context (libosmesa6)");
  m.buffer.assign(static_cast<std::size_t>(width) * height * 4, 0);
  m.current();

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
  if (m.window) m.window->Finalize();
  m.window = nullptr;
  if (m.context) OSMesaDestroyContext(m.context);
}

vtkGenericOpenGLRenderWindow* OffscreenWindow::window() const { return impl_->window; }

}  // namespace sfs::render
