# sfs::sim — the DEM engine. Never includes VTK (DESIGN.md, data flow).
add_library(sfs_sim
  cell_geometry.cpp
  preset_checks.cpp)
add_library(sfs::sim ALIAS sfs_sim)
target_link_libraries(sfs_sim PUBLIC sfs::core OpenMP::OpenMP_CXX PRIVATE sfs::warnings)
