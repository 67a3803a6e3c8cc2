#pragma once
// Another CPU-bound process on the machine, for the benchmarks' busy-machine rounds: a child
// that spins until it is stopped, as a second user's job would take a core of a workstation.
#include <csignal>
#include <stdexcept>
#include <sys/prctl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

namespace sfs::bench {

class BusyCore {
public:
  BusyCore() : parent_(::getpid()), pid_(::fork()) {
    if (pid_ < 0) throw std::runtime_error("cannot fork the busy-loop process");
    if (pid_ == 0) {
      // Gone with the bench, however it ends (a kill -9 runs no destructor).
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent_) ::_exit(0);
      // Only a loop on a volatile: nothing that is unsafe after fork in a threaded parent.
      volatile unsigned long spin = 0;
      for (;;) spin = spin + 1;
    }
  }
  ~BusyCore() {
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
  BusyCore(const BusyCore&) = delete;
  BusyCore& operator=(const BusyCore&) = delete;

private:
  pid_t parent_;
  pid_t pid_;
};

}  // namespace sfs::bench
