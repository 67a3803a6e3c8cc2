# Benchmarks: ratios against LAMMPS run by the same program on the same system.
add_executable(bench_vs_lammps bench_vs_lammps.cpp)
target_link_libraries(bench_vs_lammps PRIVATE sfs::lammps sfs::sim sfs::core sfs::exact_fp sfs::warnings)
