#include "app/openmp_environment.hpp"

#include <omp.h>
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
  return token && *token && (argc == 2 || argc == 3) &&
         std::string(argv[1]) == std::string(openmp_probe_argument) + token;
}

int run_openmp_probe(int argc, char** argv) {
  if (argc == 3) omp_set_num_threads(std::atoi(argv[2]));
  int team = 0;
#pragma omp parallel
  {
#pragma omp single
    team = omp_get_num_threads();
  }
  return team > 0 ? 0 : 1;
}

void check_openmp_environment(int threads) {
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
  std::vector<std::string> argv{self_executable(), openmp_probe_argument + token};
  if (threads > 0) argv.push_back(std::to_string(threads));
  const std::optional<int> status = wait_within(spawn(argv, o), 60.0);
  std::string said;
  char buf[4096];
  ::lseek(fd, 0, SEEK_SET);
  for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;) said.append(buf, static_cast<std::size_t>(n));
  ::close(fd);
  for (const std::string& kv : set) {
    const std::string name = kv.substr(0, kv.find('='));
    // (libgomp spells it "enviroment" in its GOMP_CPU_AFFINITY line: both are its words.)
    bool named = false;
    for (const char* words : {"environment variable ", "enviroment variable "})
      named = named || said.find(words + name + "\n") != std::string::npos || said.find(words + name + " ") != std::string::npos;
    if (!named) continue;
    throw ConfigError("the OpenMP setting " + kv + " is not one libgomp reads (it said so above, and would run on with its " +
                      "default instead of what was asked); unset " + name + " or give it a valid value");
  }
  if (status && *status == 0) return;
  // libgomp took every value but could not start a team with them (a thread count beyond
  // memory, a stack size no thread can have): the command would end the same way at its first
  // parallel region, with libgomp's line alone. Its last line says why.
  std::string why = said.substr(0, said.find_last_not_of(" \n") + 1);
  why = why.substr(why.rfind('\n') + 1);
  std::string names;
  for (const std::string& kv : set) names += (names.empty() ? "" : ", ") + kv;
  throw ConfigError("the OpenMP setting" + std::string(set.size() > 1 ? "s " : " ") + names +
                    " cannot run a team of threads" + (why.empty() ? std::string{} : " (" + why + ")") +
                    (status ? "" : " within 60 s") + (threads > 0 ? " at -j " + std::to_string(threads) : std::string{}) +
                    "; unset " + (set.size() > 1 ? "them" : "it") + " or give values this machine can run");
}

}  // namespace sfs::app
