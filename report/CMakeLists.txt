# sfs::report — report.json, index.html from templates/ (kainjow-mustache), run comparison.
set(SFS_TEMPLATE_FILES report.html.mustache compare.html.mustache ensemble.html.mustache sweep.html.mustache index.html.mustache style.css)
set(_embedded "${CMAKE_CURRENT_BINARY_DIR}/generated/report/embedded_templates.cpp")
set(_template_paths "")
foreach(f IN LISTS SFS_TEMPLATE_FILES)
  list(APPEND _template_paths "${PROJECT_SOURCE_DIR}/templates/${f}")
endforeach()
string(REPLACE ";" "," _files_arg "${SFS_TEMPLATE_FILES}")
add_custom_command(OUTPUT "${_embedded}"
  COMMAND ${CMAKE_COMMAND} "-DOUT=${_embedded}" "-DDIR=${PROJECT_SOURCE_DIR}/templates" "-DFILES=${_files_arg}"
          -P "${CMAKE_CURRENT_SOURCE_DIR}/embed_templates.cmake"
  DEPENDS ${_template_paths} "${CMAKE_CURRENT_SOURCE_DIR}/embed_templates.cmake"
  COMMENT "Embedding templates/ into the binary"
  VERBATIM)

# The schemas of report/schema/, embedded the same way: what the tool reads back (report.json,
# sweep.json, ensemble.json) is checked against them (report/schema_check.hpp).
file(GLOB _schema_paths CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/schema/*.schema.json")
set(_schema_names "")
foreach(f IN LISTS _schema_paths)
  get_filename_component(_name "${f}" NAME)
  list(APPEND _schema_names "${_name}")
endforeach()
string(REPLACE ";" "," _schema_arg "${_schema_names}")
set(_embedded_schemas "${CMAKE_CURRENT_BINARY_DIR}/generated/report/embedded_schemas.cpp")
add_custom_command(OUTPUT "${_embedded_schemas}"
  COMMAND ${CMAKE_COMMAND} "-DOUT=${_embedded_schemas}" "-DDIR=${CMAKE_CURRENT_SOURCE_DIR}/schema" "-DFILES=${_schema_arg}"
          -DFUNCTION=embedded_schema -DHEADER=report/schema_check.hpp -P "${CMAKE_CURRENT_SOURCE_DIR}/embed_templates.cmake"
  DEPENDS ${_schema_paths} "${CMAKE_CURRENT_SOURCE_DIR}/embed_templates.cmake"
  COMMENT "Embedding report/schema/ into the binary"
  VERBATIM)

find_path(KAINJOW_MUSTACHE_INCLUDE_DIR kainjow/mustache.hpp REQUIRED)
find_path(VALIJSON_INCLUDE_DIR valijson/validator.hpp REQUIRED)

add_library(sfs_report compare_report.cpp departures.cpp ensemble_report.cpp sweep_report.cpp format.cpp html.cpp paper_comparison.cpp
            report_currency.cpp report_view.cpp run_index.cpp run_report.cpp schema_check.cpp "${_embedded}"
            "${_embedded_schemas}")
add_library(sfs::report ALIAS sfs_report)
target_include_directories(sfs_report SYSTEM PRIVATE "${KAINJOW_MUSTACHE_INCLUDE_DIR}" "${VALIJSON_INCLUDE_DIR}")
target_link_libraries(sfs_report PUBLIC sfs::core PRIVATE sfs::analysis sfs::warnings)
