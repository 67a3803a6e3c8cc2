#pragma once
// A crash (SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT) in the tool or in a library it calls
// (Mesa, VTK, HDF5) says so on stderr in one line that names the command, instead of a bare
// "Segmentation fault" from the shell or nothing at all under CI. The process then ends by
// the same signal, so its exit status (128 + N) and any core dump are what they would have
// been. A CPU time limit reached (SIGXCPU) is said the same way. What a crashed command
// leaves in a folder is what a killed one leaves: outputs
// already committed are kept, and the next command there finishes or drops a half-done
// commit (core/output_set.hpp).
#include <string>

namespace sfs {

/// Installs the handlers for this process; `command` is named in the message ("render").
/// Call once, early; the message is made here, so the handler only writes it.
void install_crash_report(const std::string& command);

/// An alternate signal stack for the calling thread (install_crash_report gives the main
/// thread one): a stack overflow in it is reported too. Idempotent per thread.
void give_this_thread_a_crash_stack();

/// Back to the default actions: for a forked child whose crash is its parent's to report.
void drop_crash_report();

}  // namespace sfs
