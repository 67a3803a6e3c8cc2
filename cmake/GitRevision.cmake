# The git revision is captured at configure time for provenance (STYLE.md).
# A dirty work tree is marked with "-dirty" so an output never claims a clean revision it lacks.
find_package(Git QUIET)
set(SFS_GIT_REVISION "unknown")
if(GIT_FOUND AND EXISTS "${CMAKE_SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" rev-parse --short=12 HEAD
    WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}" OUTPUT_VARIABLE _rev
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _rc)
  if(_rc EQUAL 0 AND _rev)
    set(SFS_GIT_REVISION "${_rev}")
    execute_process(COMMAND "${GIT_EXECUTABLE}" status --porcelain --untracked-files=no
      WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}" OUTPUT_VARIABLE _dirty
      OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(_dirty)
      set(SFS_GIT_REVISION "${SFS_GIT_REVISION}-dirty")
    endif()
  endif()
endif()
message(STATUS "sfsreport git revision: ${SFS_GIT_REVISION}")
