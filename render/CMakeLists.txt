# sfs::render — off-screen figures with VTK 9.1 through OSMesa (docs/design.md §10).
# VTK is linked here only; the engine never sees it.

add_library(sfs_render sweep_figures.cpp figure_io.cpp map_figure.cpp offscreen_window.cpp paraview_export.cpp ratio_chart.cpp render_environment.cpp render_stage.cpp snapshot_figure.cpp vtk_messages.cpp xy_chart.cpp)
add_library(sfs::render ALIAS sfs_render)
target_link_libraries(sfs_render PUBLIC sfs::core ${OSMESA_LIBRARY} PRIVATE sfs::analysis ${VTK_LIBRARIES} sfs::warnings)
vtk_module_autoinit(TARGETS sfs_render MODULES ${VTK_LIBRARIES})

# The GLX answers must live in each executable (see glx_shim.cpp).
add_library(sfs_glx_shim OBJECT glx_shim.cpp)
add_library(sfs::glx_shim ALIAS sfs_glx_shim)
