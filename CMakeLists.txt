cmake_minimum_required(VERSION 3.22)
# C is enabled because VTK's MPI target needs it (docs/design.md §10).
project(sfsreport VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SFS_BUILD_TESTS "Build the test suite" ON)
option(SFS_BUILD_BENCH "Build the benchmarks" ON)
option(SFS_NATIVE "Vectorise for this machine's CPU (-march=native); off for portable binaries" ON)

include(cmake/Warnings.cmake)
include(cmake/ExactFloatingPoint.cmake)
include(cmake/GitRevision.cmake)
include(cmake/DataFiles.cmake)

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)  # sfs::lammps: `lammps import` reads gzip dumps
# Rendering (sfs::render only): VTK 9.1 driven off-screen through OSMesa.
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel RenderingCore RenderingOpenGL2
             RenderingFreeType RenderingContextOpenGL2 RenderingAnnotation ChartsCore ViewsContext2D IOImage
             IOXML FiltersSources InteractionStyle)
find_library(OSMESA_LIBRARY OSMesa REQUIRED)

add_subdirectory(core)
add_subdirectory(cg)
add_subdirectory(sim)
add_subdirectory(lammps)
add_subdirectory(analysis)
add_subdirectory(render)
add_subdirectory(report)
add_subdirectory(app)
include(cmake/Install.cmake)
include(cmake/Package.cmake)
if(SFS_BUILD_BENCH)
  add_subdirectory(bench)
  add_subdirectory(validation)  # tools that take a run apart for docs/validation.md
endif()

if(SFS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
