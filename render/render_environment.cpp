#include "render/render_environment.hpp"

#include <algorithm>
#include <filesystem>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <string_view>
#include <vector>
#include <vtkSMP.h>

#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "core/errors.hpp"
#include "render/offscreen_window.hpp"

extern char** environ;

namespace sfs::render {

namespace {

/// Whether an X server answers at display number `number` of `host` ("" or "unix": the local
/// socket; else TCP port 6000 + number) within `seconds`: it takes the connection and replies
/// to the X11 connection setup (the protocol's first exchange). VTK aborts
/// the process on a display it cannot open, and Xlib waits for ever on a listener that never
/// answers (the fourteenth review's cases 77-80), so this is asked first.
bool x_server_answers(const std::string& host, int number, double seconds) {
  const int wait_ms = static_cast<int>(seconds * 1000);
  const auto answers = [&](int fd, const sockaddr* addr, socklen_t len) {
    if (fd < 0) return false;
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
    bool ok = ::connect(fd, addr, len) == 0;
    if (!ok && errno == EINPROGRESS) {
      pollfd p{fd, POLLOUT, 0};
      int err = 0;
      socklen_t el = sizeof err;
      ok = ::poll(&p, 1, wait_ms) == 1 && ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &el) == 0 && err == 0;
    }
    // The setup request: little-endian byte order, protocol 11.0, no authorisation.
    const unsigned char setup[12] = {'l', 0, 11, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    ok = ok && ::send(fd, setup, sizeof setup, MSG_NOSIGNAL) == static_cast<ssize_t>(sizeof setup);
    // The reply's first byte: 1 success, 0 failed, 2 authenticate. Any of them is an X server
    // answering: one that wants the user's cookie (XAUTHORITY, which Xlib sends) said 0 to this
    // request without one, and is still there.
    unsigned char reply = 255;
    if (ok) {
      pollfd p{fd, POLLIN, 0};
      ok = ::poll(&p, 1, wait_ms) == 1 && ::recv(fd, &reply, 1, 0) == 1 && reply <= 2;
    }
    ::close(fd);
    return ok;
  };
  if (host.empty() || host == "unix") {
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    const std::string path = "/tmp/.X11-unix/X" + std::to_string(number);
    if (path.size() >= sizeof a.sun_path) return false;
    std::copy(path.begin(), path.end(), a.sun_path);
    return answers(::socket(AF_UNIX, SOCK_STREAM, 0), reinterpret_cast<const sockaddr*>(&a), sizeof a);
  }
  addrinfo hints{}, *found = nullptr;
  hints.ai_socktype = SOCK_STREAM;
  if (::getaddrinfo(host.c_str(), std::to_string(6000 + number).c_str(), &hints, &found) != 0) return false;
  bool ok = false;
  for (const addrinfo* a = found; a && !ok; a = a->ai_next) ok = answers(::socket(a->ai_family, a->ai_socktype, a->ai_protocol), a->ai_addr, a->ai_addrlen);
  ::freeaddrinfo(found);
  return ok;
}

}  // namespace

std::string mesa_environment() {
  // Mesa's own prefixes (its loader, gallium and llvmpipe/softpipe drivers, libGL).
  static constexpr std::string_view prefixes[] = {"GALLIUM_", "MESA_", "LIBGL_", "LP_", "GALLIVM_", "SOFTPIPE_", "OSMESA_"};
  std::string out;
  for (char** e = environ; e && *e; ++e) {
    const std::string_view entry(*e);
    if (std::any_of(std::begin(prefixes), std::end(prefixes), [&](std::string_view p) { return entry.starts_with(p); }))
      out += (out.empty() ? "" : ", ") + std::string(entry);
  }
  return out;
}

namespace {

/// The SMP backends this VTK was built with (vtkSMP.h), in VTK's spelling.
std::vector<std::string> vtk_smp_backends() {
  std::vector<std::string> b;
  if (VTK_SMP_ENABLE_SEQUENTIAL) b.push_back("Sequential");
  if (VTK_SMP_ENABLE_STDTHREAD) b.push_back("STDThread");
  if (VTK_SMP_ENABLE_TBB) b.push_back("TBB");
  if (VTK_SMP_ENABLE_OPENMP) b.push_back("OpenMP");
  return b;
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

void check_render_environment() {
  if (const char* smp = std::getenv("VTK_SMP_BACKEND_IN_USE")) {
    const auto backends = vtk_smp_backends();
    // VTK compares without case; an empty value names none.
    const bool known = std::any_of(backends.begin(), backends.end(), [&](const std::string& b) { return upper(b) == upper(smp); });
    if (!known) {
      std::string list;
      for (const auto& b : backends) list += (list.empty() ? "" : ", ") + b;
      throw ConfigError("VTK_SMP_BACKEND_IN_USE='" + std::string(smp) + "' names no SMP backend of this VTK (" + list +
                        "): unset it, or name one of them");
    }
  }
  // SFS_GL_BACKEND=glx (the Xvfb fallback's own setting, which a user may give too) renders
  // through the X server DISPLAY names: VTK aborts the process (SIGABRT) on one it cannot open
  // (the twelfth review's XV3), so a display that is not there is refused first. A local one
  // (":N", ":N.S", "unix:N") is there when its socket is; another host's cannot be checked here.
  // Any other value is no backend: it was ignored, and OSMesa drew what the user may have
  // asked GLX for (the twelfth review's XV4).
  if (const char* b = std::getenv("SFS_GL_BACKEND"); b && *b && std::string(b) != "glx")
    throw ConfigError("SFS_GL_BACKEND='" + std::string(b) + "' names no backend: it takes 'glx' (VTK's X window, on DISPLAY); " +
                      "unset it to render with OSMesa");
  if (OffscreenWindow::glx_backend()) {
    const char* display = std::getenv("DISPLAY");
    const std::string d = display ? display : "";
    const auto colon = d.rfind(':');
    if (d.empty() || colon == std::string::npos)
      throw ConfigError("SFS_GL_BACKEND=glx renders through an X server, and DISPLAY='" + d +
                        "' names none (a display is [host]:N); unset SFS_GL_BACKEND to render with OSMesa");
    const std::string host = d.substr(0, colon), number = d.substr(colon + 1, d.find('.', colon) - colon - 1);
    if (number.empty() || number.size() > 6 || !std::all_of(number.begin(), number.end(), [](char c) { return c >= '0' && c <= '9'; }))
      throw ConfigError("SFS_GL_BACKEND=glx renders through an X server, and DISPLAY='" + d +
                        "' names none (a display is [host]:N); unset SFS_GL_BACKEND to render with OSMesa");
    // A local display is there when its socket answers, another host's when its port does (the
    // thirteenth review's F6: DISPLAY=localhost:99 aborted the process in VTK).
    if (!x_server_answers(host, std::stoi(number), 5.0))
      throw ConfigError("SFS_GL_BACKEND=glx renders through the X server of DISPLAY='" + d + "', and none answers there within 5 s (" +
                        (host.empty() || host == "unix" ? "/tmp/.X11-unix/X" + number : host + " port " + std::to_string(6000 + std::stoi(number))) +
                        "); start one, or unset SFS_GL_BACKEND to render with OSMesa");
  }
  // With Mesa's own settings given, no context is their doing: named before any work (the
  // Xvfb fallback's GLX would be the same Mesa under them).
  if (!OffscreenWindow::glx_backend() && !OffscreenWindow::osmesa_available() && !mesa_environment().empty())
    throw ConfigError("render: Mesa made no OpenGL 3.2 context (OSMesa)" + OffscreenWindow::mesa_settings_note());
}

}  // namespace sfs::render
