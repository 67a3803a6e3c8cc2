#pragma once
// VTK's own messages (an error macro's "vtkPNGWriter (0x…): Ran out of disk space", a
// warning) go through the tool's log like every other line: under --quiet or CI they stay off
// the terminal, and always reach run.log, without VTK's colours and escape sequences. By
// default VTK writes them to stderr itself, coloured, before the tool's own message about the
// same failure. The stage that failed still says so in the tool's words.
namespace sfs::render {

/// Installs the log as VTK's output window and silences VTK's logger on stderr. Idempotent;
/// every entry into VTK (the off-screen window, the ParaView files) calls it first.
void route_vtk_messages_to_log();

}  // namespace sfs::render
