# sfs::core — what every stage shares: presets and their validation, the fields.h5
# schema, atomic outputs, provenance, hashing and the log.
configure_file(version.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/generated/core/version.hpp" @ONLY)

add_library(sfs_core
  atomic_file.cpp
  child_process.cpp
  crash_report.cpp
  library_output.cpp
  data_dir.cpp
  run_lock.cpp
  fields.cpp
  folder_kind.cpp
  folder_links.cpp
  h5_util.cpp
  json_text.cpp
  log.cpp
  output_set.cpp
  preset.cpp
  preset_notes.cpp
  prose_numbers.cpp
  provenance.cpp
  run_folder.cpp
  sha256.cpp
  strict_json.cpp)
add_library(sfs::core ALIAS sfs_core)
target_include_directories(sfs_core
  PUBLIC "${PROJECT_SOURCE_DIR}"
  PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/generated" "${CMAKE_BINARY_DIR}/generated")
add_dependencies(sfs_core sfs_git_revision)
# The data folder relative to the executable (cmake/DataFiles.cmake); no absolute path.
set_source_files_properties(data_dir.cpp PROPERTIES COMPILE_DEFINITIONS "SFS_DATA_RELATIVE=\"${SFS_DATA_RELATIVE}\"")
target_include_directories(sfs_core SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(sfs_core
  PUBLIC nlohmann_json::nlohmann_json
  PUBLIC ${HDF5_CXX_LIBRARIES} ${HDF5_C_LIBRARIES}
  PRIVATE sfs::warnings OpenSSL::Crypto)
