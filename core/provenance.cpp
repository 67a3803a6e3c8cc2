#include "core/provenance.hpp"

#include <H5public.h>
#include <array>
#include <chrono>
#include <ctime>
#include <unistd.h>

#include "core/git_revision.hpp"
#include "core/version.hpp"

namespace sfs {

std::string version_string() {
  return std::string(build_info::version) + " (git " + build_info::git_revision + ")";
}

std::string utc_now() {
  const auto t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::array<char, 32> buf{};
  std::strftime(buf.data(), buf.size(), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf.data();
}

nlohmann::json provenance() {
  std::array<char, 256> host{};
  if (::gethostname(host.data(), host.size() - 1) != 0) host[0] = '\0';
  unsigned maj = 0, min = 0, rel = 0;
  H5get_libversion(&maj, &min, &rel);
  return {{"tool", "sfsreport"},
          {"version", build_info::version},
          {"git_revision", build_info::git_revision},
          {"compiler", build_info::compiler},
          {"build_type", build_info::build_type},
          {"hdf5_version", std::to_string(maj) + "." + std::to_string(min) + "." + std::to_string(rel)},
          {"host", host.data()},
          {"time", utc_now()}};
}

}  // namespace sfs
