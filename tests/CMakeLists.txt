include(GoogleTest)

add_executable(sfs_tests
  test_preset.cpp
  test_fields.cpp
  test_atomic.cpp
  test_hertz.cpp
  test_lammps.cpp
  test_collision.cpp
  test_system.cpp)
target_link_libraries(sfs_tests PRIVATE sfs::core sfs::sim GTest::gtest_main sfs::warnings)
target_include_directories(sfs_tests SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(sfs_tests PRIVATE ${HDF5_CXX_LIBRARIES} ${HDF5_C_LIBRARIES})
target_compile_definitions(sfs_tests PRIVATE
  SFS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SFS_BINARY="$<TARGET_FILE:sfsreport>")
add_dependencies(sfs_tests sfsreport)
gtest_discover_tests(sfs_tests DISCOVERY_TIMEOUT 60)
