include(GoogleTest)

# Test executables by part, each with a CTest label (README, "Tests"): `ctest -L unit` is the
# fast subset; `-LE slow` leaves out the long validation runs. A GoogleTest GTEST_SKIP (a
# tool missing) reads as "Skipped" in CTest (gtest_discover_tests' skip expression).
#
# ctest runs tests side by side (-j2 on 2 cores): one OpenMP thread each, and threads that
# sleep instead of spinning, or two spinning teams starve each other. Tests that need two
# threads ask for them explicitly.
#
# The labels and the environment are set by test_properties.cmake, which ctest reads after
# the discovered tests: CMake 3.25's gtest_discover_tests splits a list-valued property
# (the two environment entries) into separate arguments, and the labels after it are lost.
set(SFS_TEST_LABELS "")

function(sfs_discover name label)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_LIST ${name}_TESTS ${ARGN})
  set(SFS_TEST_LABELS "${SFS_TEST_LABELS};${name}=${label}" PARENT_SCOPE)
endfunction()

function(sfs_test_executable name label)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main sfs::warnings)
  target_compile_definitions(${name} PRIVATE SFS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SFS_BINARY="$<TARGET_FILE:sfsreport>")
  add_dependencies(${name} sfsreport)
  sfs_discover(${name} ${label})
  set(SFS_TEST_LABELS "${SFS_TEST_LABELS}" PARENT_SCOPE)
endfunction()

# Pure functions and file formats: seconds.
sfs_test_executable(sfs_unit_tests unit
  SOURCES test_preset.cpp test_fields.cpp test_atomic.cpp test_hertz.cpp test_pair_kernels.cpp test_fits_and_basis.cpp
          test_analyze.cpp test_block_memory.cpp test_prose_numbers.cpp test_preset_notes.cpp
  LIBS sfs::core sfs::sim sfs::exact_fp sfs::analysis)
target_include_directories(sfs_unit_tests SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})

# The same kernel tests built without AVX-512: the portable (scalar) distance test must
# give the same results as the vectorised one. A separate program, since the two builds
# of the inline kernels must not meet in one binary.
add_executable(sfs_scalar_kernel_tests test_pair_kernels.cpp)
target_link_libraries(sfs_scalar_kernel_tests PRIVATE sfs::sim sfs::exact_fp GTest::gtest_main sfs::warnings)
target_compile_options(sfs_scalar_kernel_tests PRIVATE -mno-avx512f)
target_compile_definitions(sfs_scalar_kernel_tests PRIVATE SFS_SCALAR_KERNEL_TESTS=1)
sfs_discover(sfs_scalar_kernel_tests unit TEST_PREFIX "Scalar.")

# The engine on real piles: collisions, whole systems, coarse-graining of settled cells.
sfs_test_executable(sfs_engine_tests engine
  SOURCES test_collision.cpp test_system.cpp test_coarse_grain.cpp test_sector.cpp test_team_governor.cpp
  LIBS sfs::core sfs::sim sfs::exact_fp sfs::analysis)

# Against Debian's lmp (skipped where it is missing).
sfs_test_executable(sfs_lammps_tests lammps
  SOURCES test_lammps.cpp test_lammps_scaleout.cpp
  LIBS sfs::core sfs::sim sfs::lammps sfs::exact_fp sfs::analysis)

# The command line end to end: realisations, reliability.
sfs_test_executable(sfs_cli_tests cli
  SOURCES test_ensemble.cpp test_index.cpp test_reliability.cpp test_reliability_folders.cpp test_reliability_outputs.cpp test_reliability_currency.cpp test_reliability_inputs.cpp test_reliability_lammps.cpp test_reliability_environment.cpp
  LIBS sfs::core sfs::sim sfs::exact_fp sfs::analysis)
target_include_directories(sfs_cli_tests SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})

# Rendering tests link VTK, so they get their own executable; it exports the GLX shim.
add_executable(sfs_render_tests test_render.cpp $<TARGET_OBJECTS:sfs_glx_shim>)
target_compile_definitions(sfs_render_tests PRIVATE SFS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SFS_BINARY="$<TARGET_FILE:sfsreport>")
set_target_properties(sfs_render_tests PROPERTIES ENABLE_EXPORTS ON)
# libOSMesa ahead of VTK's libGL, so direct GL calls bind to OSMesa.
target_link_libraries(sfs_render_tests PRIVATE ${OSMESA_LIBRARY} sfs::render sfs::analysis ${VTK_LIBRARIES} GTest::gtest_main sfs::warnings)
add_dependencies(sfs_render_tests sfsreport)
vtk_module_autoinit(TARGETS sfs_render_tests MODULES ${VTK_LIBRARIES})
# Rendering tests run alone: two xvfb-run -a starting at once race for a display.
sfs_discover(sfs_render_tests render)

# The same rendering tests on the Xvfb fallback (VTK's GLX window on a virtual X server).
# Xvfb gets -noreset: without it the server resets whenever its last client leaves, and a
# figure opening the next connection during the reset fails under load.
add_test(NAME render_tests_on_xvfb
  COMMAND sh -c "command -v xvfb-run >/dev/null || { echo 'xvfb-run missing: skipped'; exit 77; }; xvfb-run -a -n 950 -s '-screen 0 1280x1024x24 -noreset' env SFS_GL_BACKEND=glx $<TARGET_FILE:sfs_render_tests> --gtest_filter=Render.Offscreen*:Render.Map*:Render.Ratio*")
set_tests_properties(render_tests_on_xvfb PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1" RUN_SERIAL ON SKIP_RETURN_CODE 77 LABELS render)

# bench_preset refuses, before any work, to hand a sector's packing to LAMMPS (which has no
# angular periodic boundary), naming the key and the option that runs it without LAMMPS.
if(TARGET bench_preset)  # the benchmarks are built (SFS_BUILD_BENCH)
  add_test(NAME BenchPreset.RefusesLammpsOnASectorNamingTheKey
    COMMAND sh -c "out=$($<TARGET_FILE:bench_preset> cylindrical 1 2 2>&1); rc=$?; echo \"$out\"; [ $rc = 2 ] && echo \"$out\" | grep -q 'geometry.cylindrical.sector' && echo \"$out\" | grep -q -- '--no-lammps'")
  set_tests_properties(BenchPreset.RefusesLammpsOnASectorNamingTheKey PROPERTIES
    ENVIRONMENT "SFS_PRESETS_DIR=${PROJECT_SOURCE_DIR}/presets" TIMEOUT 60 LABELS unit)
endif()

# Report tests: they render small run folders, so they link VTK and export the GLX shim
# like the rendering tests; they also drive headless Chromium and python3-jsonschema.
add_executable(sfs_report_tests test_report.cpp test_sweep.cpp $<TARGET_OBJECTS:sfs_glx_shim>)
target_compile_definitions(sfs_report_tests PRIVATE SFS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SFS_BINARY="$<TARGET_FILE:sfsreport>")
set_target_properties(sfs_report_tests PROPERTIES ENABLE_EXPORTS ON)
target_link_libraries(sfs_report_tests PRIVATE ${OSMESA_LIBRARY} sfs_app_stages sfs::report sfs::render sfs::analysis sfs::sim
                      sfs::exact_fp ${VTK_LIBRARIES} GTest::gtest_main sfs::warnings)
add_dependencies(sfs_report_tests sfsreport)
vtk_module_autoinit(TARGETS sfs_report_tests MODULES ${VTK_LIBRARIES})
sfs_discover(sfs_report_tests report)

# The installed tree and the Debian package: `cmake --install` and cpack of this build.
sfs_test_executable(sfs_install_tests install SOURCES test_install.cpp LIBS sfs::core)
target_compile_definitions(sfs_install_tests PRIVATE SFS_BUILD_DIR="${CMAKE_BINARY_DIR}" SFS_CMAKE="${CMAKE_COMMAND}"
                           SFS_MAN_PAGE_BUILT=$<BOOL:${SFS_MAN_PAGE}>)
add_dependencies(sfs_install_tests sfs_data)
if(TARGET sfs_man_page)
  add_dependencies(sfs_install_tests sfs_man_page)
endif()

# Slow validation runs (label slow; CI runs them, `ctest -LE slow` leaves them out).
sfs_test_executable(sfs_slow_tests slow SOURCES test_error_model.cpp test_engine_vs_lammps.cpp LIBS sfs::core)
# The engine against LAMMPS over realisations compares the pairs with validation/engine_pair.
if(TARGET engine_pair)
  target_compile_definitions(sfs_slow_tests PRIVATE SFS_ENGINE_PAIR="$<TARGET_FILE:engine_pair>")
  add_dependencies(sfs_slow_tests engine_pair)
endif()

# Labels, environment and serial runs of the discovered tests (see the top of this file).
set(_props "")
foreach(entry IN LISTS SFS_TEST_LABELS)
  if(entry STREQUAL "")
    continue()
  endif()
  string(REPLACE "=" ";" pair "${entry}")
  list(GET pair 0 exe)
  list(GET pair 1 label)
  set(extra "")
  if(label STREQUAL "render")
    set(extra " RUN_SERIAL ON")  # two xvfb-run -a starting at once race for a display
  endif()
  string(APPEND _props "foreach(t IN LISTS ${exe}_TESTS)\n"
         "  set_tests_properties(\"\${t}\" PROPERTIES ENVIRONMENT \"OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive\" LABELS ${label}${extra})\n"
         "endforeach()\n")
endforeach()
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/test_properties.cmake" "${_props}")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${CMAKE_CURRENT_BINARY_DIR}/test_properties.cmake")
