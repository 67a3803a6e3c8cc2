#pragma once
// The environment that VTK and Mesa read behind the tool's back. A value they do not know must
// not crash the process without a word (Mesa's OSMesa dies with SIGSEGV on GALLIUM_DRIVER=bogus)
// nor print past --quiet and the log (VTK's SMP layer writes its own warning to stderr on a
// VTK_SMP_BACKEND_IN_USE it lacks). Every command that draws checks it first, before any work,
// so that a build refuses before a long simulation rather than after it.
#include <string>

namespace sfs::render {

/// The variables Mesa reads that are set here ("GALLIUM_DRIVER=bogus, LIBGL_ALWAYS_SOFTWARE=1"),
/// for a message; empty when none is set.
[[nodiscard]] std::string mesa_environment();

/// Refuses (ConfigError, exit 2) a VTK_SMP_BACKEND_IN_USE that names no SMP backend of this VTK,
/// a Mesa whose context creation crashes (OffscreenWindow::osmesa_available), and one that makes
/// no context while Mesa's settings are given. Without them, a Mesa that cannot make a context
/// passes: the render stage then falls back to Xvfb.
void check_render_environment();

}  // namespace sfs::render
