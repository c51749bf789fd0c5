# The HTML report (`cellsched report`, docs/model.md §8 "Report"): the page's template, CSS and
# JavaScript (src/report/) and three.js with its OrbitControls (Debian's libjs-three, which
# scripts/setup.sh installs) are embedded into the cellsched binary at build time as string
# constants (cmake/embed_files.cmake), so the installed program needs none of them at run time.
find_file(CELLSCHED_THREE_JS three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH
          DOC "three.js (Debian's libjs-three), inlined into the HTML report")
find_file(CELLSCHED_THREE_ORBIT OrbitControls.js
          PATHS /usr/share/javascript/three/examples/js/controls NO_DEFAULT_PATH
          DOC "three.js OrbitControls (non-module build, Debian's libjs-three)")
if(NOT CELLSCHED_THREE_JS OR NOT CELLSCHED_THREE_ORBIT)
  message(FATAL_ERROR "three.js not found: the HTML report inlines Debian's libjs-three "
                      "(/usr/share/javascript/three/three.min.js and "
                      "examples/js/controls/OrbitControls.js). Install it with scripts/setup.sh "
                      "or `apt-get install libjs-three`, or point CELLSCHED_THREE_JS and "
                      "CELLSCHED_THREE_ORBIT at those two files.")
endif()

set(report_dir ${PROJECT_SOURCE_DIR}/src/report)
# The page's own scripts, concatenated in this order (each a file under 600 lines).
set(CELLSCHED_REPORT_JS ${report_dir}/fk.js ${report_dir}/scene.js ${report_dir}/gantt.js
                        ${report_dir}/charts.js ${report_dir}/main.js)
string(REPLACE ";" "|" report_js_joined "${CELLSCHED_REPORT_JS}")
set(report_names kReportTemplate kReportCss kReportJs kThreeJs kThreeOrbitControls)
set(report_entries ${report_dir}/template.html ${report_dir}/report.css ${report_js_joined}
                   ${CELLSCHED_THREE_JS} ${CELLSCHED_THREE_ORBIT})
set(report_files ${report_dir}/template.html ${report_dir}/report.css ${CELLSCHED_REPORT_JS}
                 ${CELLSCHED_THREE_JS} ${CELLSCHED_THREE_ORBIT})
set(report_header ${CMAKE_BINARY_DIR}/generated/report_assets.hpp)
string(REPLACE ";" "," report_names_arg "${report_names}")
string(REPLACE ";" "," report_files_arg "${report_entries}")
add_custom_command(
  OUTPUT ${report_header}
  COMMAND ${CMAKE_COMMAND} -DOUT=${report_header} -DNAMES=${report_names_arg}
          -DFILES=${report_files_arg} -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${report_files} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the HTML report's files" VERBATIM)
target_sources(cellsched PRIVATE ${report_header})
target_include_directories(cellsched PRIVATE ${CMAKE_BINARY_DIR}/generated)
