#pragma once
// The machine's spare CPU time, as the kernel counts it (/proc/stat): what a second thread of a
// run could have had. The team governor (sim/team_governor.hpp) reads it while its run is on one
// thread, to see whether the other cores are taken by other processes or free again, without
// timing a probe of the full team for it.
#include <string_view>

namespace sfs::sim {

/// CPU-seconds, summed over the machine's cores since boot, that the cores spent idle, waiting
/// on I/O, or running niced processes (which a run at the default priority takes the core
/// from); negative when /proc/stat cannot be read or parsed. Every core counts, not only the
/// ones this process may run on: counting more cores can only show more spare time, and more
/// spare time only makes the governor probe as it would without this signal.
[[nodiscard]] double spare_core_seconds();

/// The same, from the text of /proc/stat and the kernel's clock ticks per second.
[[nodiscard]] double spare_core_seconds_in(std::string_view proc_stat, long ticks_per_second);

}  // namespace sfs::sim
