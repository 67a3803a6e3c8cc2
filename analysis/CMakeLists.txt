# sfs::analysis — strain rate, SFS basis, ratios, fits, errors and time axis (design document, "Analysis").
add_library(sfs_analysis
  analyze.cpp
  block_memory.cpp
  checks.cpp
  erf_fit.cpp
  estimate.cpp
  fits.cpp
  flow_sheets.cpp
  grid_field.cpp
  mu_of_i.cpp
  resampling.cpp
  sfs_basis.cpp
  systematics.cpp
  time_axis.cpp)
add_library(sfs::analysis ALIAS sfs_analysis)
target_link_libraries(sfs_analysis PUBLIC sfs::core PRIVATE Eigen3::Eigen sfs::warnings)
