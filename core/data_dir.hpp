#pragma once
// Where sfsreport's bundled data lie (presets/, schema/, templates/, docs/): at a path
// relative to the running executable, the same in the build tree (build/app/sfsreport,
// data staged in build/share/sfsreport by cmake/DataFiles.cmake) as in an installed or
// unpacked tree (P/bin/sfsreport, data in P/share/sfsreport). No source or build path is
// compiled in, so a tree moved elsewhere keeps working (docs/design.md §16).
#include <filesystem>

namespace sfs {

/// The data folder of an executable at `executable`: its folder joined with the relative
/// path from the install's bin folder to its share/sfsreport folder, normalised.
[[nodiscard]] std::filesystem::path data_dir_beside(const std::filesystem::path& executable);

/// The data folder of this executable (/proc/self/exe).
[[nodiscard]] std::filesystem::path data_dir();

}  // namespace sfs
