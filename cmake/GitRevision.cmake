# The git revision for provenance (STYLE.md), found at every build, not only at configure
# time: a tree rebuilt after a commit or a pull must not record the revision it was first
# configured at. The header is rewritten only when the revision changes, so an unchanged
# revision recompiles nothing.
# A dirty work tree is marked with "-dirty" so an output never claims a clean revision it lacks.
#
# Used two ways: included by the top CMakeLists.txt (defines sfs_git_revision_header), and
# run as a script at build time: cmake -DSOURCE_DIR=... -DOUTPUT=... -P GitRevision.cmake
if(CMAKE_SCRIPT_MODE_FILE)
  find_package(Git QUIET)
  set(_revision "unknown")
  if(GIT_FOUND AND EXISTS "${SOURCE_DIR}/.git")
    execute_process(COMMAND "${GIT_EXECUTABLE}" rev-parse --short=12 HEAD
      WORKING_DIRECTORY "${SOURCE_DIR}" OUTPUT_VARIABLE _rev
      OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _rc)
    if(_rc EQUAL 0 AND _rev)
      set(_revision "${_rev}")
      execute_process(COMMAND "${GIT_EXECUTABLE}" status --porcelain --untracked-files=no
        WORKING_DIRECTORY "${SOURCE_DIR}" OUTPUT_VARIABLE _dirty
        OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
      if(_dirty)
        set(_revision "${_revision}-dirty")
      endif()
    endif()
  endif()
  set(_text "#pragma once\n// Generated at build time by cmake/GitRevision.cmake. Do not edit.\nnamespace sfs::build_info {\ninline constexpr const char* git_revision = \"${_revision}\";\n}  // namespace sfs::build_info\n")
  set(_old "")
  if(EXISTS "${OUTPUT}")
    file(READ "${OUTPUT}" _old)
  endif()
  if(NOT _old STREQUAL _text)
    file(WRITE "${OUTPUT}" "${_text}")
  endif()
  return()
endif()

# Defines the target that keeps ${SFS_GIT_REVISION_HEADER} current; a library that includes
# the header adds a dependency on it.
set(SFS_GIT_REVISION_HEADER "${CMAKE_BINARY_DIR}/generated/core/git_revision.hpp")
add_custom_target(sfs_git_revision
  COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${SFS_GIT_REVISION_HEADER}
          -P "${CMAKE_CURRENT_LIST_DIR}/GitRevision.cmake"
  BYPRODUCTS "${SFS_GIT_REVISION_HEADER}"
  COMMENT "git revision for provenance"
  VERBATIM)
