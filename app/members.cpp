#include "app/members.hpp"

#include <algorithm>
#include <deque>
#include <map>
#include <sys/wait.h>
#include <thread>

#include "core/atomic_file.hpp"
#include "core/child_process.hpp"
#include "core/errors.hpp"
#include "core/log.hpp"
#include "core/run_folder.hpp"

namespace sfs::app {

namespace fs = std::filesystem;

void build_members(const fs::path& dir, const std::vector<Member>& members, const StageOptions& stage, const MemberOptions& o) {
  const int n = static_cast<int>(members.size());
  if (n == 0) return;
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const int jobs = std::clamp(o.jobs > 0 ? o.jobs : cores, 1, n);
  const int threads = o.threads > 0 ? o.threads : std::max(1, cores / jobs);
  log::info(std::to_string(n) + " run folders, " + std::to_string(jobs) + " side by side with " + std::to_string(threads) +
            " thread(s) each");
  std::deque<int> todo;
  for (int i = 0; i < n; ++i) {
    const auto& m = members[static_cast<std::size_t>(i)];
    RunFolder run(dir / m.folder);
    run.create();
    write_text_atomic(run.preset(), m.preset.to_json().dump(2) + "\n");
    if (!fs::exists(run.log()))  // marks it a run folder of this build before its own build starts
      write_text_atomic(run.log(), "member " + std::to_string(i + 1) + " of " + std::to_string(n) + " of " + dir.string() +
                                       ": " + m.label + "\n");
    todo.push_back(i);
  }
  const std::string self = self_executable();
  std::map<pid_t, int> running;
  std::vector<std::string> failed;
  int done = 0;
  while (!todo.empty() || !running.empty()) {
    while (!todo.empty() && static_cast<int>(running.size()) < jobs) {
      const int i = todo.front();
      todo.pop_front();
      const auto& m = members[static_cast<std::size_t>(i)];
      const fs::path folder = dir / m.folder;
      std::vector<std::string> argv = {self, "--quiet", "--threads", std::to_string(threads), "build",
                                       "-p", (folder / "preset.json").string(), "-o", folder.string()};
      if (stage.force) argv.push_back("--force");
      if (stage.resume) argv.push_back("--resume");
      if (stage.reuse_fields) argv.push_back("--reuse-fields");
      running[spawn(argv).pid] = i;
      log::info(m.folder.string() + " (" + m.label + "): started");
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) break;
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const auto& m = members[static_cast<std::size_t>(it->second)];
    running.erase(it);
    ++done;
    const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    if (rc != 0) {
      failed.push_back(m.folder.string() + " (" + m.label + ", exit " + std::to_string(rc) + ", see " +
                       (dir / m.folder / "run.log").string() + ")");
      log::warn(m.folder.string() + ": failed with exit code " + std::to_string(rc));
    } else {
      log::info(m.folder.string() + ": done [" + std::to_string(done) + " of " + std::to_string(n) + "]");
    }
  }
  if (!failed.empty()) {
    std::string list;
    for (const auto& f : failed) list += (list.empty() ? "" : "; ") + f;
    // The first failure's own message, so the cause is on the terminal too.
    throw RuntimeError(std::to_string(failed.size()) + " of " + std::to_string(n) + " run folders failed: " + list);
  }
}

}  // namespace sfs::app
