# Validation tools: programs that take a run folder apart for docs/validation.md (not installed).
add_executable(kappa_budget kappa_budget.cpp)
target_link_libraries(kappa_budget PRIVATE sfs::analysis sfs::sim sfs::core sfs::warnings)
