# The sfsreport executable: command line only; the stages live in the libraries.
add_library(sfs_app_stages STATIC ensemble.cpp folder_session.cpp lammps_export_command.cpp members.cpp openmp_environment.cpp signal_forwarding.cpp stages.cpp sweep.cpp)
target_link_libraries(sfs_app_stages PUBLIC sfs::core sfs::sim sfs::analysis sfs::render sfs::report sfs::lammps PRIVATE sfs::warnings)

# The executable answers VTK's GLX lookups from OSMesa (render/glx_shim.cpp): it must
# export them, and link libOSMesa ahead of libGL.
add_executable(sfsreport main.cpp $<TARGET_OBJECTS:sfs_glx_shim>)
# build/app/sfsreport whatever CMAKE_RUNTIME_OUTPUT_DIRECTORY says: its data are staged at the
# same path relative to it as in an install (cmake/DataFiles.cmake).
set_target_properties(sfsreport PROPERTIES ENABLE_EXPORTS ON RUNTIME_OUTPUT_DIRECTORY "${SFS_APP_BINARY_DIR}")
add_dependencies(sfsreport sfs_data)
target_link_libraries(sfsreport PRIVATE ${OSMESA_LIBRARY} sfs_app_stages sfs::lammps sfs::sim sfs::core CLI11::CLI11
                      OpenMP::OpenMP_CXX ${VTK_LIBRARIES} sfs::warnings)
vtk_module_autoinit(TARGETS sfsreport MODULES ${VTK_LIBRARIES})
