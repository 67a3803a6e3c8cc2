# sfs::cg — coarse-graining: kernels, the cross-section's bin geometry, the CoarseGrainer
# (grains and contacts in, fields.h5's block sums out). Knows nothing of the engine; the
# engine's sampler (sim/sampler.hpp) feeds it (docs/design.md §7). Exact floating point
# (cmake/ExactFloatingPoint.cmake), so that fields.h5 has the same bits in any build.
add_library(sfs_cg
  coarse_grainer.cpp
  geometry.cpp
  kernel.cpp
  row_balance.cpp)
add_library(sfs::cg ALIAS sfs_cg)
target_link_libraries(sfs_cg PUBLIC sfs::core OpenMP::OpenMP_CXX PRIVATE sfs::exact_fp sfs::warnings)
