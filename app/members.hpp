#pragma once
// Several run folders built at once (realisations, sweeps): each member's preset is written
// into the parent folder (DIR/.member-presets/, never into the member: a member's preset.json
// is written only by its own build, with its fields.h5), then `sfsreport build` runs in the
// member as a child process (so stage caching and --resume work per member), `jobs` of them
// side by side with `threads` threads each. On this project's 2-core machines two
// single-thread runs side by side finish sooner than the same two one after another on two
// threads (bench/README.md), hence the default: as many side by side as there are cores, one
// thread each.
//
// The parent holds every member's lock from before it touches the member until it has read
// the member's results (docs/design.md §13), and hands it to the member's build (an inherited
// descriptor, core/run_lock.hpp). Killing the parent stops the members (signal forwarding,
// PR_SET_PDEATHSIG).
#include <filesystem>
#include <string>
#include <vector>

#include "app/stages.hpp"
#include "core/preset.hpp"
#include "core/run_lock.hpp"

namespace sfs::app {

struct Member {
  std::filesystem::path folder;  ///< relative to the parent folder
  Preset preset;
  std::string label;             ///< for the log ("seed 8", "driving.velocity = 0.15")
};

struct MemberOptions {
  int jobs = 0;     ///< side by side (0: one per core, at most the number of members)
  int threads = 0;  ///< per member (0: cores / jobs)
};

/// Builds every member under dir; throws RuntimeError naming the members that failed. The
/// parent's preset.json (`parent`: the base preset the members were made from) and the members'
/// presets (.member-presets/, which the members are built from) are written into `staging`, the
/// parent's output set (core/output_set.hpp), once every member is locked: they become the
/// parent's with its report, and a refused or failed build changes neither. Returns the
/// members' locks, for the caller to hold while it reads their results.
[[nodiscard]] std::vector<RunLock> build_members(const std::filesystem::path& dir, const Preset& parent,
                                                 const std::vector<Member>& members, const StageOptions& stage,
                                                 const MemberOptions& o, const std::filesystem::path& staging);

}  // namespace sfs::app
