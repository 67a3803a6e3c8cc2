include(GoogleTest)

add_executable(sfs_tests
  test_preset.cpp
  test_fields.cpp
  test_atomic.cpp
  test_hertz.cpp
  test_lammps.cpp
  test_collision.cpp
  test_system.cpp
  test_coarse_grain.cpp
  test_analysis.cpp
  test_analyze.cpp)
target_link_libraries(sfs_tests PRIVATE sfs::core sfs::sim sfs::analysis GTest::gtest_main sfs::warnings)
target_include_directories(sfs_tests SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(sfs_tests PRIVATE ${HDF5_CXX_LIBRARIES} ${HDF5_C_LIBRARIES})
target_compile_definitions(sfs_tests PRIVATE
  SFS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SFS_BINARY="$<TARGET_FILE:sfsreport>")
add_dependencies(sfs_tests sfsreport)
# ctest runs tests side by side (-j2 on 2 cores): one OpenMP thread each, and threads
# that sleep instead of spinning, or two spinning teams starve each other. Tests that
# need two threads ask for them explicitly.
gtest_discover_tests(sfs_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
