# Benchmarks: ratios against LAMMPS run by the same program on the same system.
add_executable(bench_vs_lammps bench_vs_lammps.cpp)
target_link_libraries(bench_vs_lammps PRIVATE sfs::lammps sfs::sim sfs::core sfs::exact_fp sfs::warnings)

add_executable(bench_preset bench_preset.cpp)
target_link_libraries(bench_preset PRIVATE sfs::lammps sfs::sim sfs::cg sfs::core sfs::exact_fp sfs::warnings)

add_executable(bench_sampler bench_sampler.cpp)
target_link_libraries(bench_sampler PRIVATE sfs::sim sfs::cg sfs::core sfs::exact_fp sfs::warnings)
