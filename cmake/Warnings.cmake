# Warnings for our own code only: an INTERFACE target linked PRIVATE (STYLE.md).
add_library(sfs_warnings INTERFACE)
add_library(sfs::warnings ALIAS sfs_warnings)
target_compile_options(sfs_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)
