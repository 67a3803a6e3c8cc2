#include "core/data_dir.hpp"

#include "core/child_process.hpp"

// The one configured path, and a relative one (cmake/DataFiles.cmake): from the install's
// bin folder to its share/sfsreport folder, "../share/sfsreport" with GNU install dirs.
#ifndef SFS_DATA_RELATIVE
#error "SFS_DATA_RELATIVE (the data folder relative to the executable's) is set by core/CMakeLists.txt"
#endif

namespace sfs {

std::filesystem::path data_dir_beside(const std::filesystem::path& executable) {
  return (executable.parent_path() / SFS_DATA_RELATIVE).lexically_normal();
}

std::filesystem::path data_dir() { return data_dir_beside(self_executable()); }

}  // namespace sfs
