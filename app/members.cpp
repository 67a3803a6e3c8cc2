#include "app/members.hpp"

#include <algorithm>
#include <cerrno>
#include <deque>
#include <map>
#include <sys/wait.h>
#include <thread>

#include "app/signal_forwarding.hpp"
#include "core/atomic_file.hpp"
#include "core/child_process.hpp"
#include "core/errors.hpp"
#include "core/folder_kind.hpp"
#include "core/folder_links.hpp"
#include "core/log.hpp"
#include "core/output_set.hpp"
#include "core/run_folder.hpp"

namespace sfs::app {

namespace fs = std::filesystem;

namespace {

/// Takes a member folder for this build: a real folder (not a link), new or a run folder,
/// locked, what a killed writer left recovered (core/output_set.hpp). Its log is begun with the member's
/// line, which marks it a member of this build before its own build starts.
RunLock open_member(const fs::path& dir, const Member& m, int index, int count) {
  const fs::path folder = dir / m.folder;
  std::error_code ec;
  if (fs::is_symlink(folder, ec))
    throw ConfigError("member folder '" + folder.string() + "' is a symbolic link: a member is a folder of its own");
  check_output_folder(folder, FolderKind::run, false);
  RunLock lock(folder);
  check_output_folder(folder, FolderKind::run, false);  // again, now that nobody else may change it
  refuse_links_in(folder);
  recover_folder(folder);
  const RunFolder run(folder);
  if (!fs::exists(run.log()))
    write_text_atomic(run.log(), "member " + std::to_string(index + 1) + " of " + std::to_string(count) + " of " + dir.string() +
                                     ": " + m.label + "\n");
  return lock;
}

}  // namespace

std::vector<RunLock> build_members(const fs::path& dir, const Preset& parent, const std::vector<Member>& members,
                                   const StageOptions& stage, const MemberOptions& o, const fs::path& staging) {
  const int n = static_cast<int>(members.size());
  std::vector<RunLock> locks;
  if (n == 0) return locks;
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const int jobs = std::clamp(o.jobs > 0 ? o.jobs : cores, 1, n);
  const int threads = o.threads > 0 ? o.threads : std::max(1, cores / jobs);
  log::info(std::to_string(n) + " run folders, " + std::to_string(jobs) + " side by side with " + std::to_string(threads) +
            " thread(s) each");
  std::deque<int> todo;
  const fs::path presets = staging / ".member-presets";
  for (int i = 0; i < n; ++i) locks.push_back(open_member(dir, members[static_cast<std::size_t>(i)], i, n));
  write_text_atomic(staging / "preset.json", parent.to_json().dump(2) + "\n");
  for (int i = 0; i < n; ++i) {
    const auto& m = members[static_cast<std::size_t>(i)];
    write_text_atomic(presets / (m.folder.filename().string() + ".json"), m.preset.to_json().dump(2) + "\n");
    todo.push_back(i);
  }
  const std::string self = self_executable();
  std::map<pid_t, int> running;
  std::vector<std::string> failed;
  bool all_bad_input = true;  // every failure a member's refusal of its input (exit 2)
  int done = 0, succeeded = 0;
  SignalForwarding signals;
  while (!todo.empty() || !running.empty()) {
    while (!todo.empty() && static_cast<int>(running.size()) < jobs && signals.received() == 0) {
      const int i = todo.front();
      todo.pop_front();
      const auto& m = members[static_cast<std::size_t>(i)];
      const fs::path folder = dir / m.folder;
      std::vector<std::string> argv = {self, "--quiet", "--threads", std::to_string(threads), "build",
                                       "-p", (presets / (m.folder.filename().string() + ".json")).string(), "-o", folder.string()};
      if (stage.force) argv.push_back("--force");
      if (stage.resume) argv.push_back("--resume");
      if (stage.reuse_fields) argv.push_back("--reuse-fields");
      const RunLock& lock = locks[static_cast<std::size_t>(i)];
      const SpawnOptions child{.env = {lock.child_environment()}, .keep_fds = lock.descriptors(), .die_with_parent = true};
      running[signals.start([&] { return spawn(argv, child).pid; })] = i;
      log::info(m.folder.string() + " (" + m.label + "): started");
    }
    if (running.empty()) break;  // stopped by a signal before the rest started
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;  // a signal: passed on to the members, which now end
      break;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    signals.remove(pid);
    const auto& m = members[static_cast<std::size_t>(it->second)];
    running.erase(it);
    ++done;
    const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    if (rc != 0) {
      all_bad_input = all_bad_input && rc == 2;
      failed.push_back(m.folder.string() + " (" + m.label + ", exit " + std::to_string(rc) + ", see " +
                       (dir / m.folder / "run.log").string() + ")");
      log::warn(m.folder.string() + ": failed with exit code " + std::to_string(rc));
    } else {
      ++succeeded;
      log::info(m.folder.string() + ": done [" + std::to_string(done) + " of " + std::to_string(n) + "]");
    }
  }
  if (signals.received() != 0) {
    log::warn("stopped by signal " + std::to_string(signals.received()) + " with " + std::to_string(succeeded) + " of " +
              std::to_string(n) + " members finished; the running ones were stopped too (continue with --resume)");
    signals.finish();
  }
  if (!failed.empty()) {
    std::string list;
    for (const auto& f : failed) list += (list.empty() ? "" : "; ") + f;
    // The first failure's own message, so the cause is on the terminal too. When every failed
    // member refused its input (exit 2: a --reuse-fields of other settings), so does the parent
    // (the eighth review's 2.16: it exited 1).
    const std::string what = std::to_string(failed.size()) + " of " + std::to_string(n) + " run folders failed: " + list;
    if (all_bad_input) throw ConfigError(what);
    throw RuntimeError(what);
  }
  return locks;
}

}  // namespace sfs::app
