# Validation tools: programs that take a run folder apart for docs/validation.md (not installed).
add_executable(kappa_budget kappa_budget.cpp)
target_link_libraries(kappa_budget PRIVATE sfs::analysis sfs::sim sfs::core sfs::warnings)

add_executable(engine_pair engine_pair.cpp)
target_link_libraries(engine_pair PRIVATE sfs::analysis sfs::sim sfs::core sfs::warnings)
