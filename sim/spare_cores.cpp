#include "sim/spare_cores.hpp"

#include <unistd.h>

#include <charconv>
#include <fstream>
#include <string>

namespace sfs::sim {

double spare_core_seconds_in(std::string_view proc_stat, long ticks_per_second) {
  // The first line sums every core: "cpu  user nice system idle iowait irq softirq steal ...".
  constexpr std::string_view total = "cpu ";
  if (ticks_per_second <= 0 || proc_stat.substr(0, total.size()) != total) return -1.0;
  const std::string_view line = proc_stat.substr(total.size(), proc_stat.find('\n') - total.size());
  unsigned long long field[5] = {};
  const char* at = line.data();
  const char* const end = line.data() + line.size();
  for (auto& f : field) {
    while (at < end && *at == ' ') ++at;
    const auto [next, error] = std::from_chars(at, end, f);
    if (error != std::errc{} || next == at) return -1.0;
    at = next;
  }
  const unsigned long long nice = field[1], idle = field[3], iowait = field[4];
  return static_cast<double>(nice + idle + iowait) / static_cast<double>(ticks_per_second);
}

double spare_core_seconds() {
  std::ifstream in("/proc/stat");
  if (!in) return -1.0;
  std::string first;
  if (!std::getline(in, first)) return -1.0;
  return spare_core_seconds_in(first, ::sysconf(_SC_CLK_TCK));
}

}  // namespace sfs::sim
