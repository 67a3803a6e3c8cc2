#include "app/openmp_environment.hpp"

#include <sys/mman.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "core/child_process.hpp"
#include "core/errors.hpp"

extern char** environ;

namespace sfs::app {

bool is_openmp_probe(int argc, char** argv) {
  const char* token = std::getenv(openmp_probe_variable);
  return token && *token && argc == 2 && std::string(argv[1]) == std::string(openmp_probe_argument) + token;
}

void check_openmp_environment() {
  std::vector<std::string> set;
  for (char** e = environ; e && *e; ++e)
    if (std::strncmp(*e, "OMP_", 4) == 0 || std::strncmp(*e, "GOMP_", 5) == 0) set.emplace_back(*e);
  if (set.empty()) return;
  // The probe's standard error, in memory: libgomp writes there before the probe's main.
  const int fd = ::memfd_create("sfsreport-openmp-probe", MFD_CLOEXEC);
  if (fd < 0) return;  // nothing to ask with: libgomp's own line above is all there is
  SpawnOptions o;
  const std::string token = std::to_string(::getpid()) + "-" + std::to_string(std::random_device{}());
  o.env = {std::string(openmp_probe_variable) + "=" + token};
  o.stderr_fd = fd;
  (void)wait_within(spawn({self_executable(), openmp_probe_argument + token}, o), 60.0);
  std::string said;
  char buf[4096];
  ::lseek(fd, 0, SEEK_SET);
  for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;) said.append(buf, static_cast<std::size_t>(n));
  ::close(fd);
  for (const std::string& kv : set) {
    const std::string name = kv.substr(0, kv.find('='));
    if (said.find("environment variable " + name + "\n") == std::string::npos &&
        said.find("environment variable " + name + " ") == std::string::npos)
      continue;
    throw ConfigError("the OpenMP setting " + kv + " is not one libgomp reads (it said so above, and would run on with its " +
                      "default instead of what was asked); unset " + name + " or give it a valid value");
  }
}

}  // namespace sfs::app
