# sfsreport's data: the bundled presets, the JSON Schemas, the HTML templates, the docs and
# the schema validator. An install puts them in share/sfsreport beside bin/ (cmake/Install.cmake);
# the build tree holds the same layout, staged here at build time, so the binary finds its
# data at one path relative to itself in both, with no source path compiled in
# (core/data_dir.hpp, docs/design.md §16).
include(GNUInstallDirs)

set(SFS_DATA_INSTALL_DIR "${CMAKE_INSTALL_DATADIR}/sfsreport")
# From the installed binary's folder to the data's: "../share/sfsreport" with GNU dirs.
file(RELATIVE_PATH SFS_DATA_RELATIVE "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_DATADIR}/sfsreport")

# In the build tree the binary is build/app/sfsreport (app/CMakeLists.txt), so the data go
# to build/app/${SFS_DATA_RELATIVE}, build/share/sfsreport with GNU dirs.
set(SFS_APP_BINARY_DIR "${CMAKE_BINARY_DIR}/app")
cmake_path(ABSOLUTE_PATH SFS_DATA_RELATIVE BASE_DIRECTORY "${SFS_APP_BINARY_DIR}" NORMALIZE OUTPUT_VARIABLE SFS_DATA_BUILD_DIR)
cmake_path(IS_PREFIX CMAKE_BINARY_DIR "${SFS_DATA_BUILD_DIR}" NORMALIZE _sfs_data_inside)
if(NOT _sfs_data_inside)
  message(FATAL_ERROR "CMAKE_INSTALL_BINDIR (${CMAKE_INSTALL_BINDIR}) and CMAKE_INSTALL_DATADIR (${CMAKE_INSTALL_DATADIR}) "
                      "put the data at ${SFS_DATA_RELATIVE} from the binary, which leaves the build tree from build/app: "
                      "use install dirs of the same depth, e.g. the defaults bin and share")
endif()

# Each data file: its source and its folder under share/sfsreport (one list for staging,
# installing and packaging).
file(GLOB _sfs_presets CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/presets/*.json")
file(GLOB _sfs_schemas CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/report/schema/*.schema.json")
file(GLOB _sfs_templates CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/templates/*")
file(GLOB _sfs_docs CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/docs/*.md")
set(SFS_DATA_GROUPS presets schema templates docs . bench scripts)
set(SFS_DATA_presets ${_sfs_presets})
set(SFS_DATA_schema ${_sfs_schemas})
set(SFS_DATA_templates ${_sfs_templates})
set(SFS_DATA_docs ${_sfs_docs})
set(SFS_DATA_. "${PROJECT_SOURCE_DIR}/README.md")
set(SFS_DATA_bench "${PROJECT_SOURCE_DIR}/bench/README.md")
set(SFS_DATA_scripts "${PROJECT_SOURCE_DIR}/scripts/validate_json.py")

set(_sfs_staged "")
foreach(group IN LISTS SFS_DATA_GROUPS)
  foreach(src IN LISTS SFS_DATA_${group})
    cmake_path(GET src FILENAME name)
    cmake_path(APPEND SFS_DATA_BUILD_DIR "${group}" "${name}" OUTPUT_VARIABLE dst)
    cmake_path(NORMAL_PATH dst)
    add_custom_command(OUTPUT "${dst}" COMMAND "${CMAKE_COMMAND}" -E copy_if_different "${src}" "${dst}"
                       DEPENDS "${src}" VERBATIM)
    list(APPEND _sfs_staged "${dst}")
  endforeach()
endforeach()
add_custom_target(sfs_data ALL DEPENDS ${_sfs_staged} COMMENT "sfsreport's data in ${SFS_DATA_BUILD_DIR}")
