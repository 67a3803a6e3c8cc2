# sfs::sim — the DEM engine, its cells, the sampler (engine -> coarse-graining) and the
# simulate stage. Never includes VTK (docs/design.md §1).
add_library(sfs_sim
  cell_builder.cpp
  cell_geometry.cpp
  full_cell.cpp
  neighbor_list.cpp
  particles.cpp
  preset_checks.cpp
  sampler.cpp
  seam_pairs.cpp
  sector.cpp
  simulate_stage.cpp
  simulation.cpp
  spare_cores.cpp
  system.cpp
  team_governor.cpp
  walls.cpp)
add_library(sfs::sim ALIAS sfs_sim)
target_link_libraries(sfs_sim PUBLIC sfs::core sfs::cg OpenMP::OpenMP_CXX PRIVATE sfs::exact_fp sfs::warnings)
