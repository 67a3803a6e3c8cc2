#pragma once
// The machine's spare CPU time, as the kernel counts it (/proc/stat): what a second thread of a
// run could have had. The team governor (sim/team_governor.hpp) reads it while its run is on one
// thread, to see whether the other cores are taken by other processes or free again, without
// timing a probe of the full team for it.
#include <string_view>

namespace sfs::sim {

/// CPU-seconds since boot, summed over the machine's cores, and this process's own; negative
/// where not known.
struct CpuReading {
  /// Idle, waiting on I/O, or running niced processes (which a run at the default priority
  /// mostly takes the core from; not one in another session's autogroup or cgroup, whose
  /// niced time then only makes the governor probe). Every core counts, not only the ones this
  /// process may run on.
  double spare = -1.0;
  double total = -1.0;  ///< all the kernel's time classes (user to steal)
  double own = -1.0;    ///< this process's threads together

  /// Whether every count is known.
  [[nodiscard]] bool known() const { return spare >= 0.0 && total >= 0.0 && own >= 0.0; }
};

/// The machine's count now (/proc/stat and this process's CPU clock).
[[nodiscard]] CpuReading read_cpu();

/// The first line of /proc/stat ("cpu  user nice system idle iowait irq softirq steal ..."),
/// in seconds at the kernel's clock ticks per second; own is left unknown.
[[nodiscard]] CpuReading parse_proc_stat(std::string_view proc_stat, long ticks_per_second);

/// The spare cores between two readings `span` wall seconds apart on one thread of this
/// process, or a negative number when the readings do not tell:
/// - either is unknown, or a count went back;
/// - the machine's total grew by less than half the span, when this run's own thread alone adds
///   a whole core (a sandbox whose /proc/stat is all zeros, or does not move);
/// - this process's time beyond the one running thread counts as spare: those are its own idle
///   workers, which spin (OMP_WAIT_POLICY=active, or another runtime's block time) and would be
///   the team's other threads.
[[nodiscard]] double spare_cores_between(const CpuReading& before, const CpuReading& after, double span);

}  // namespace sfs::sim
