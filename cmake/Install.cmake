# `cmake --install build [--prefix P]`: the binary into P/bin, its data into P/share/sfsreport
# (the groups of cmake/DataFiles.cmake), the man page into P/share/man/man1. The binary
# finds the data relative to itself (core/data_dir.hpp), so P may be moved as a whole.
install(TARGETS sfsreport RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
foreach(group IN LISTS SFS_DATA_GROUPS)
  cmake_path(APPEND SFS_DATA_INSTALL_DIR "${group}" OUTPUT_VARIABLE dest)
  cmake_path(NORMAL_PATH dest)
  if(group STREQUAL "scripts")
    install(PROGRAMS ${SFS_DATA_${group}} DESTINATION "${dest}")
  else()
    install(FILES ${SFS_DATA_${group}} DESTINATION "${dest}")
  endif()
endforeach()

# sfsreport.1 from the command line's own help (help2man over --help-all), with the
# sections the help cannot give (docs/sfsreport.h2m); gzipped as Debian installs man pages.
option(SFS_MAN_PAGE "Make and install the man page sfsreport.1 (needs help2man)" ON)
if(SFS_MAN_PAGE)
  find_program(HELP2MAN_EXECUTABLE help2man)
  find_program(GZIP_EXECUTABLE gzip)
  if(NOT HELP2MAN_EXECUTABLE OR NOT GZIP_EXECUTABLE)
    message(FATAL_ERROR "help2man and gzip make the man page: install them with `bash scripts/install-deps.sh` "
                        "(Debian packages help2man, gzip), or configure with -DSFS_MAN_PAGE=OFF")
  endif()
  set(_man "${CMAKE_BINARY_DIR}/man/sfsreport.1")
  set(_include "${PROJECT_SOURCE_DIR}/docs/sfsreport.h2m")
  add_custom_command(OUTPUT "${_man}" "${_man}.gz"
    COMMAND "${CMAKE_COMMAND}" -E make_directory "${CMAKE_BINARY_DIR}/man"
    COMMAND "${CMAKE_COMMAND}" -E env CI=true "${HELP2MAN_EXECUTABLE}" --no-info --no-discard-stderr
            --help-option=--help-all --version-option=--version --section=1
            "--name=simulate split-bottom granular flows and test the shear-free-sheet picture"
            "--include=${_include}" "--output=${_man}" "$<TARGET_FILE:sfsreport>"
    COMMAND "${GZIP_EXECUTABLE}" -9nkf "${_man}"
    DEPENDS sfsreport "${_include}"
    COMMENT "sfsreport.1 from sfsreport --help-all (help2man)"
    VERBATIM)
  add_custom_target(sfs_man_page ALL DEPENDS "${_man}.gz")
  install(FILES "${_man}.gz" DESTINATION "${CMAKE_INSTALL_MANDIR}/man1")
endif()
