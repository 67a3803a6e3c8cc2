# The sfsreport executable: command line only; the stages live in the libraries.
add_library(sfs_app_stages STATIC stages.cpp)
target_link_libraries(sfs_app_stages PUBLIC sfs::core sfs::sim sfs::analysis PRIVATE sfs::warnings)

add_executable(sfsreport main.cpp)
target_link_libraries(sfsreport PRIVATE sfs_app_stages sfs::sim sfs::core CLI11::CLI11
                      OpenMP::OpenMP_CXX sfs::warnings)
