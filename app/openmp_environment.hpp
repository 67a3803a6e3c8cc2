#pragma once
// The OpenMP settings libgomp reads behind the tool's back (OMP_NUM_THREADS, OMP_PROC_BIND, ...).
// libgomp parses them in its own constructor, before main: a value it does not know is
// printed to the terminal ("libgomp: Invalid value for environment variable ...") past
// --quiet and the log, and then ignored, so the run goes on with settings the user did not
// ask for. That line cannot be held back from inside the process; what the tool does is ask
// libgomp itself, in a child that ends at once (so no parser of ours can differ from its),
// and refuse such a setting by name (exit 2) before any work.
namespace sfs::app {

/// What makes a process a probe of it, so that main returns at once: this variable set to a
/// token that is also its one argument ("--openmp-probe=TOKEN"). Both, so that the variable
/// alone, left in a shell's environment, never turns a command into a probe (the twelfth
/// review's Z1: every command then exited 0 doing nothing).
inline constexpr const char* openmp_probe_variable = "SFS_OPENMP_PROBE";
inline constexpr const char* openmp_probe_argument = "--openmp-probe=";

/// Whether this process is such a probe.
[[nodiscard]] bool is_openmp_probe(int argc, char** argv);

/// Refuses (ConfigError) an OMP_* or GOMP_* setting libgomp rejects, naming it and its value.
/// Without any such variable set, nothing is started.
void check_openmp_environment();

}  // namespace sfs::app
