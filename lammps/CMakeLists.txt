# sfs::lammps — the bridge to LAMMPS: pair_style and data files of a System, input decks,
# dump reading, `lammps export` and `lammps import` (docs/design.md §4, §15).
add_library(sfs_lammps
  deck.cpp
  dump.cpp
  dump_bytes.cpp
  export.cpp
  import.cpp
  io.cpp
  start_frame.cpp
  touching_pairs.cpp)
add_library(sfs::lammps ALIAS sfs_lammps)
target_link_libraries(sfs_lammps PUBLIC sfs::core sfs::sim PRIVATE sfs::exact_fp ZLIB::ZLIB sfs::warnings)
