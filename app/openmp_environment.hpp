#pragma once
// The OpenMP settings libgomp reads behind the tool's back (OMP_NUM_THREADS, OMP_PROC_BIND, ...).
// libgomp parses them in its own constructor, before main: a value it does not know is
// printed to the terminal ("libgomp: Invalid value for environment variable ...") past
// --quiet and the log, and then ignored, so the run goes on with settings the user did not
// ask for. A value it takes but cannot run with (OMP_NUM_THREADS=99999999999) ends the process
// at its first parallel region ("libgomp: Out of memory allocating ..."), exit 1. Neither can
// be held back from inside the process; what the tool does is ask libgomp itself, in a child
// that opens one parallel region with the thread count the command will use and ends (so no
// parser of ours can differ from its), and refuse such a setting by name (exit 2) before any
// work.
namespace sfs::app {

/// What makes a process a probe of it, so that main returns at once: this variable set to a
/// token that is also its first argument ("--openmp-probe=TOKEN"; a second one is the thread
/// count the command was given, -j). Both, so that the variable
/// alone, left in a shell's environment, never turns a command into a probe (the twelfth
/// review's Z1: every command then exited 0 doing nothing).
inline constexpr const char* openmp_probe_variable = "SFS_OPENMP_PROBE";
inline constexpr const char* openmp_probe_argument = "--openmp-probe=";

/// Whether this process is such a probe.
[[nodiscard]] bool is_openmp_probe(int argc, char** argv);

/// What such a probe does: one parallel region at the given thread count, then exit 0.
[[nodiscard]] int run_openmp_probe(int argc, char** argv);

/// Refuses (ConfigError) an OMP_* or GOMP_* setting libgomp rejects or cannot run with,
/// naming it and its value. `threads`: the command's -j (0: none, libgomp's own choice).
/// Without any such variable set, nothing is started.
void check_openmp_environment(int threads);

}  // namespace sfs::app
