# sfs::exact_fp — the floating-point mode of the engine and the coarse-graining, an
# INTERFACE target linked PRIVATE by sfs::sim, sfs::cg, sfs::lammps and every test or
# benchmark whose sources include headers of sim/ or cg/ with inline floating-point code
# (the law, the force loop, the domain, the kernels' axes) (docs/design.md §6). Linked PRIVATE, so it reaches no further: the analysis,
# the rendering, the reports and the command line compile with the compiler's defaults.
#
# Bits must match across thread counts, restarts, LAMMPS and builds with or without
# SFS_NATIVE: no contraction into FMA (IEEE +, -, *, /, sqrt are then exact-rounded alike
# in scalar and vector code). -fno-math-errno and -fno-trapping-math let sqrt and selects
# vectorise; they change no value. Every translation unit that compiles the engine's inline
# law and force loop must compile them alike, hence one target rather than flags per
# library.
add_library(sfs_exact_fp INTERFACE)
add_library(sfs::exact_fp ALIAS sfs_exact_fp)
# SFS_EXACT_FP: core/exact_fp_guard.hpp stops a build that includes those headers without it.
target_compile_definitions(sfs_exact_fp INTERFACE SFS_EXACT_FP=1)
target_compile_options(sfs_exact_fp INTERFACE -ffp-contract=off -fno-math-errno -fno-trapping-math
                       $<$<BOOL:${SFS_NATIVE}>:-march=native>)
