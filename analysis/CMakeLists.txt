# sfs::analysis — strain rate, SFS basis, ratios and fits (DESIGN.md "Analysis").
add_library(sfs_analysis
  analyze.cpp
  erf_fit.cpp
  fits.cpp
  grid_field.cpp
  sfs_basis.cpp)
add_library(sfs::analysis ALIAS sfs_analysis)
target_link_libraries(sfs_analysis PUBLIC sfs::core PRIVATE Eigen3::Eigen sfs::warnings)
