#include "sim/spare_cores.hpp"

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <fstream>
#include <string>

namespace sfs::sim {

CpuReading parse_proc_stat(std::string_view proc_stat, long ticks_per_second) {
  // The first line sums every core: "cpu  user nice system idle iowait irq softirq steal ...".
  constexpr std::string_view total_line = "cpu ";
  if (ticks_per_second <= 0 || proc_stat.substr(0, total_line.size()) != total_line) return {};
  const std::string_view line = proc_stat.substr(total_line.size(), proc_stat.find('\n') - total_line.size());
  // user nice system idle iowait irq softirq steal (guest and guest_nice are inside user and nice)
  unsigned long long field[8] = {};
  const char* at = line.data();
  const char* const end = line.data() + line.size();
  int read = 0;
  for (auto& f : field) {
    while (at < end && *at == ' ') ++at;
    const auto [next, error] = std::from_chars(at, end, f);
    if (error != std::errc{} || next == at) break;
    at = next, ++read;
  }
  if (read < 5) return {};  // every kernel since 2.6 gives at least eight
  unsigned long long all = 0;
  for (int k = 0; k < read; ++k) all += field[k];
  const auto seconds = [&](unsigned long long ticks) {
    return static_cast<double>(ticks) / static_cast<double>(ticks_per_second);
  };
  CpuReading r;
  r.spare = seconds(field[1] + field[3] + field[4]);
  r.total = seconds(all);
  return r;
}

CpuReading read_cpu() {
  CpuReading r;
  std::ifstream in("/proc/stat");
  std::string first;
  if (in && std::getline(in, first)) r = parse_proc_stat(first, ::sysconf(_SC_CLK_TCK));
  timespec own{};
  if (::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &own) == 0)
    r.own = static_cast<double>(own.tv_sec) + 1e-9 * static_cast<double>(own.tv_nsec);
  return r;
}

double spare_cores_between(const CpuReading& before, const CpuReading& after, double span) {
  if (!(span > 0.0) || !before.known() || after.spare < before.spare || after.total < before.total ||
      after.own < before.own)
    return -1.0;
  if (after.total - before.total < 0.5 * span) return -1.0;
  const double own_idle_workers = std::max(0.0, (after.own - before.own) - span);
  return (after.spare - before.spare + own_idle_workers) / span;
}

}  // namespace sfs::sim
